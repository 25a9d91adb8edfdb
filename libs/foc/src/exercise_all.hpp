// The body shared by the instantiation checks (instantiate_float.cpp, instantiate_double.cpp): calls every
// function template of libs/foc with T. Included only by those two files; never by product code.
#pragma once

#include "focrt/foc/angle.hpp"
#include "focrt/foc/constants.hpp"
#include "focrt/foc/current_loop.hpp"
#include "focrt/foc/fast_trig.hpp"
#include "focrt/foc/field_weakening.hpp"
#include "focrt/foc/foc_step.hpp"
#include "focrt/foc/fortescue.hpp"
#include "focrt/foc/motor_constants.hpp"
#include "focrt/foc/pi.hpp"
#include "focrt/foc/pi_design.hpp"
#include "focrt/foc/power.hpp"
#include "focrt/foc/svpwm.hpp"
#include "focrt/foc/thermal.hpp"
#include "focrt/foc/transforms.hpp"

namespace focrt::foc::check {

template <typename T>
T exercise_all(T x) {
  const AlphaBeta<T> ab = clarke(x, T(0.5));
  const Abc<T> abc = inverse_clarke(clarke(Abc<T>{x, T(2), T(3)}));
  const Dq<T> dq = park(ab, x);
  const AlphaBeta<T> ab2 = inverse_park(dq, x);
  const SvpwmResult<T> s1 = svpwm_sector_times(ab2, T(24));
  const SvpwmResult<T> s2 = svpwm_min_max(ab2, T(24), Overmodulation::kClampCircle);
  const SpwmResult<T> s3 = spwm(ab2, T(24));
  const SixStepResult<T> s4 = six_step(x, T(0.5), SixStepMode::kConduction180);
  const auto g1 = current_pi_gains_from_bandwidth(T(1e-4), T(0.1), x);
  const auto g2 = current_pi_gains_seed_half_tau(T(1e-4), T(0.1), x);
  const auto g3 = speed_pi_gains_from_bandwidth(T(1e-4), T(0.1), x);
  const auto g4 = current_pi_gains_for_sampled_bandwidth(T(1e-4), T(0.1), x, T(25e-6), 1);
  const auto cfg = current_loop_config_from_bandwidth(T(0.1), T(1e-4), T(1e-4), T(0.01), T(25e-6), x);
  CurrentLoop<T> loop(cfg.value_or(CurrentLoopConfig<T>{}));
  const FocStepOutput<T> step = isr_foc_step(loop, FocStepInput<T>{x, T(2), T(0.5), T(100), T(24), Dq<T>{}});
  const SinCos<T> sc = fast_sin_cos(x);
  const SequenceComponents<T> seq = fortescue(Phasor<T>{x, T(0)}, phasor_from_polar(T(1), x), Phasor<T>{});
  const PhasePhasors<T> ph = inverse_fortescue(seq);
  const T pw = instantaneous_power(ab, ab2).p_W + instantaneous_power(dq, dq).q_var +
               instantaneous_power(clarke(abc), clarke(abc)).p_W + phase_power_W(abc, abc) +
               instantaneous_power_seed_unscaled(ab, ab2).p_W;
  FieldWeakening<T> fw(FieldWeakeningConfig<T>{});
  const FieldWeakeningOutput<T> fo = fw.isr_update(x, T(12));
  ThermalModel<T> th(ThermalConfig<T>{T(0.1), T(2), T(50), T(25), T(70), T(80), T(25e-6)});
  const T thermal = th.update(x, T(2)) + th.time_to_derate_s(x) + th.current_limit_A(T(10)) +
                    continuous_current_A(th.config(), x) + thermal_derate_scale(x, T(70), T(80));
  return abc.a + s1.duty.a + s2.duty.b + s3.duty.c + s4.duty.a + g1->kp + g2->ki + g3->kp +
         g4.value_or(PiGains<T>{}).kp + step.pwm.duty.a + sc.sin + fast_atan2(x, T(2)) + ph.b.re +
         magnitude(seq.zero) + pw + fo.id_ref_A +
         base_speed_rad_s(T(12), T(0.01), T(1e-4), T(0.1), x).value_or(T(0)) +
         required_id_for_speed_A(x, T(12), T(0.01), T(1e-4), T(0.1), T(5)).value_or(T(0)) +
         lambda_effective_Wb(T(0.01), T(1e-4), x) + thermal + torque_constant_Nm_A(11, x) +
         flux_linkage_from_kv(x, 11) + kv_from_flux_linkage(x, 11) + back_emf_constant_V_s_rad(11, x) +
         torque_constant_from_kv_Nm_A(x) + kt_from_kv_dc_equivalent(x) + electrical_angle_rad(x, 11) +
         electrical_speed_rad_s(x, 11) + mechanical_speed_rad_s(x, 11) +
         electromagnetic_torque_Nm(11, x, T(1e-4), T(2e-4), T(1), T(2)) + wrap_angle_pm_pi_rad(x) +
         wrap_angle_2pi_rad(x) + magnitude(ab) + magnitude(dq) + default_kaw(x, T(2)) +
         delay_compensated_angle_rad(x, T(2), T(3)) + current_loop_bandwidth_Hz(x, T(1e-4)) +
         copper_loss_W(x, T(1), T(2)) + T(svpwm_sector(ab)) + svpwm_linear_limit_V(x) + kTwoPi<T> + kSqrt3<T>;
}

}  // namespace focrt::foc::check
