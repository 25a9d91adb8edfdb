// Motor ↔ joint mapping of one actuator: the deployment's direction (±1) and gear ratio (controller output
// revolutions per joint revolution). MotorStates/MotorCommands are at the controller's output shaft in the
// controller's sign; JointCommands and every controller are in joint space. An ideal, lossless gear:
//   joint angle  = direction · motor angle / gear      motor angle  = direction · gear · joint angle
//   joint torque = direction · gear · motor torque     motor torque = direction · joint torque / gear
// RT-safe (plain arithmetic). Never build one with a zero gear ratio (the schema's minimum is 0.01).
#pragma once

namespace focrt::robot {

struct JointMap {
  double direction = 1.0;
  double gear_ratio = 1.0;

  double joint_position(double motor_rad) const { return direction * motor_rad / gear_ratio; }
  double joint_velocity(double motor_rad_s) const { return direction * motor_rad_s / gear_ratio; }
  double joint_torque(double motor_Nm) const { return direction * gear_ratio * motor_Nm; }
  double motor_position(double joint_rad) const { return direction * gear_ratio * joint_rad; }
  double motor_velocity(double joint_rad_s) const { return direction * gear_ratio * joint_rad_s; }
  double motor_torque(double joint_Nm) const { return direction * joint_Nm / gear_ratio; }
  // A joint-side stiffness or damping seen at the motor shaft (k_motor = k_joint / gear²).
  double motor_gain(double joint_gain) const { return joint_gain / (gear_ratio * gear_ratio); }
};

}  // namespace focrt::robot
