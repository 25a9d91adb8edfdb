// How closely a Cartesian leg deployment should track its foot trajectory, derived from the physics of the
// impedance law rather than tuned: the spring K deflects by whatever force the law does not supply itself,
//   e ≈ (F_dyn + F_grav + F_fric) / K + v · t_delay
//   F_dyn  = λ_max · r ω²           no acceleration feed-forward: the foot's effective mass (largest
//                                   eigenvalue of Λ = (J M⁻¹ Jᵀ)⁻¹ along the circle) times its acceleration
//   F_grav = |J⁻ᵀ (G_sim − G_ctrl)|  the controller's gravity model against the simulated leg's (0 if equal)
//   F_fric = |J⁻ᵀ b q̇|, q̇ = J⁻¹ẋref  viscous joint friction of the simulated leg
//   v · t_delay                      the spring acts on a state two cycles old (sample → command applied)
// with K the smaller of the two Cartesian stiffnesses. The acceptance bands add margins for what the estimate
// leaves out (current-loop lag, Coriolis terms, the motor's own inertia and friction at the joint):
// RMS ≤ 1.5·e + 0.5 mm and max ≤ 2.5·e + 1 mm. Not RT (used by the launcher's demo summary).
#pragma once

#include "focrt/config/deployment.hpp"

namespace focrt::robot {

struct TrackingTolerance {
  double predicted_m = 0.0;  // e above
  double rms_m = 0.0;
  double max_m = 0.0;
};

TrackingTolerance leg_tracking_tolerance(const config::Deployment& d);

}  // namespace focrt::robot
