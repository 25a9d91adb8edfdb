#include "focrt/robot/tracking.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "focrt/robot/impedance.hpp"
#include "focrt/robot/leg.hpp"

namespace focrt::robot {

TrackingTolerance leg_tracking_tolerance(const config::Deployment& d) {
  TrackingTolerance t;
  const auto& c = d.controller.cartesian;
  const LegModel ctrl = controller_leg_model(d);
  LegModel sim = ctrl;
  double b = 0.0;
  if (d.simulation.load == config::LoadType::kLeg) {
    sim.link_lengths_m = d.simulation.leg.link_lengths_m;
    sim.link_masses_kg = d.simulation.leg.link_masses_kg;
    sim.gravity_m_s2 = d.simulation.leg.gravity_m_s2;
    b = d.simulation.leg.joint_damping_Nms_rad;
  }
  const double k = std::max(1e-9, std::min(c.stiffness_N_m[0], c.stiffness_N_m[1]));
  const double period =
      d.processes.count("focrt-can-transport") && d.processes.at("focrt-can-transport").rate_hz
          ? 1.0 / *d.processes.at("focrt-can-transport").rate_hz
          : 1e-3;
  double worst = 0.0;
  for (int i = 0; i < 32; ++i) {
    const double tt = c.trajectory.period_s * i / 32.0;
    const FootReference ref = foot_reference(c.trajectory, tt);
    const auto q = leg_inverse_kinematics(ctrl, ref.position_m, true);
    if (!q) continue;
    const Mat2 j = leg_jacobian(sim, *q);
    if (std::abs(j.determinant()) < 1e-9) continue;
    const Mat2 jinv = j.inverse();
    const Mat2 lambda = (j * leg_mass_matrix(sim, *q).inverse() * j.transpose()).inverse();
    const Eigen::SelfAdjointEigenSolver<Mat2> es(lambda);
    const double lambda_max = es.eigenvalues().maxCoeff();
    const double f_dyn = lambda_max * ref.acceleration_m_s2.norm();
    const Vec2 dg =
        leg_gravity_torque(sim, *q) - (c.gravity_compensation ? leg_gravity_torque(ctrl, *q) : Vec2::Zero());
    const double f_grav = (jinv.transpose() * dg).norm();
    const Vec2 qd = jinv * ref.velocity_m_s;
    const double f_fric = (jinv.transpose() * (b * qd)).norm();
    const double e = (f_dyn + f_grav + f_fric) / k + ref.velocity_m_s.norm() * 2.0 * period;
    worst = std::max(worst, e);
  }
  t.predicted_m = worst;
  t.rms_m = 1.5 * worst + 0.5e-3;
  t.max_m = 2.5 * worst + 1.0e-3;
  return t;
}

}  // namespace focrt::robot
