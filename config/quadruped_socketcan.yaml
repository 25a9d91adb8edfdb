# A 12-joint quadruped on four kernel CAN-FD interfaces (SocketCAN), wired as a Raspberry Pi + mjbots pi3hat
# quadruped is: one leg per CAN-FD port, three controllers per leg (hip abduction, hip, knee), ids 1-3 on
# the first port (front left), 4-6 front right, 7-9 rear left, 10-12 rear right. Each joint is a 6:1
# planetary actuator (moteus-compatible controller, encoder on the rotor); the stack holds a standing pose
# with the controllers' own position loops (controller.output: position).
#
# How to adapt it to your robot:
#   - buses[].interface: the kernel names of your CAN-FD ports (`ip -details link`). The pi3hat itself is
#     reached through its SPI library, not SocketCAN; with SocketCAN use CAN-FD interfaces that the kernel
#     drives (MCP2518FD HATs, USB CAN-FD adapters, ...), wired the same way. Bring each one up first, e.g.
#       ip link set can0 up type can bitrate 1000000 dbitrate 5000000 fd on restart-ms 100
#       ip link set can0 txqueuelen 1000
#     with the bit rates below (moteus' defaults: 1 Mbit/s arbitration, 5 Mbit/s data, BRS on).
#   - motors[]: your ids (moteus_tool --info / `conf get id.id`), which port each is on, and for every
#     joint its gear_ratio (motor revolutions per joint revolution) and direction (+1 when a positive motor
#     turn moves the joint in its positive direction, else -1; the right legs' abduction joints are mirrored
#     here). Check each sign on the bench with the robot lifted before closing any loop.
#   - position_min_rad/position_max_rad: the joint's mechanical range minus a margin, measured from the
#     controller's zero (set that zero with the leg in the pose the targets below call 0 rad). The
#     supervisor faults (safe action) outside them.
#   - velocity/torque/current limits: the actuator's data sheet; torque_limit_Nm is at the joint (the
#     supervisor divides by the gear for the controller's max torque). Every limit must also be readable on
#     the wire: the transport's compact (int16) registers carry at most 3.2767 rev, 8.19 rev/s and
#     327.67 N.m at the rotor, so at 6:1 a joint reads at most 3.43 rad and 8.58 rad/s (8.0 rad/s here).
#     focrt-can-transport refuses a deployment whose limits lie beyond that (the supervisor could not see
#     a joint pass them); for faster joints run it with --wire float.
#   - controller.joint: the stance targets in the same zero, and the stiffness/damping at the joint. The
#     joint controller itself has no start-up ramp: the first command asks for the stance at once, and
#     only the firmware's trajectory limits below (default_velocity_limit/default_accel_limit) make the
#     joints slew there. Keep them, or stand the robot near the stance before you launch it.
#   - processes: 400 Hz for the command path is a conservative rate for a Raspberry Pi 4/5 with four
#     CAN-FD buses of three controllers; raise it only after `focrt status` and the transport's exit line
#     show no missed replies at the higher rate.
# Run it with: focrt launch config/quadruped_socketcan.yaml (needs SCHED_FIFO: root or CAP_SYS_NICE, and
# CAP_IPC_LOCK; see docs/host-runtime.md).
robot: quad_socketcan
allow_non_rt: false

buses:
  - name: leg_fl
    type: socketcan
    interface: can0
    arbitration_bitrate_bps: 1000000
    data_bitrate_bps: 5000000
  - name: leg_fr
    type: socketcan
    interface: can1
    arbitration_bitrate_bps: 1000000
    data_bitrate_bps: 5000000
  - name: leg_rl
    type: socketcan
    interface: can2
    arbitration_bitrate_bps: 1000000
    data_bitrate_bps: 5000000
  - name: leg_rr
    type: socketcan
    interface: can3
    arbitration_bitrate_bps: 1000000
    data_bitrate_bps: 5000000

# Per joint, every leg alike except the mirrored abduction of the right legs:
#   hip_abd: +-0.6 rad (about +-35 deg) of abduction
#   hip:     -1.6 .. 2.6 rad
#   knee:    -2.7 .. -0.3 rad (never straight, never folded onto the thigh)
# 6:1 planetary actuator: 20 rad/s at the joint (120 rad/s, 19 rev/s at the motor), 12 N m at the joint
# (2 N m at the motor), 40 A q current. The firmware keys are pushed to each controller at start-up and read
# back: servo.pid_position.kp/kd are the controller's full-scale position gains per motor revolution (the
# controller.joint gains are sent as kp_scale/kd_scale of these); default_timeout_s is the watchdog for a
# command that carries none (the supervisor sends command_timeout_s with every command); timeout_mode 12
# damps a joint whose commands stopped instead of letting it fall freely; default_velocity_limit and
# default_accel_limit (rev/s and rev/s^2 at the motor: 3.1 rad/s and 31 rad/s^2 at the joint) make the
# controller move to a commanded position along a limited trajectory, so a jump in the target (the first
# stance command at start-up) slews instead of snapping; raise them for a gait.
motors:
  - id: 1
    bus: leg_fl
    joint: fl_hip_abd
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -0.6
    position_max_rad: 0.6
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: &actuator_firmware
      servo.max_current_A: 40.0
      servo.pid_position.kp: 10.0
      servo.pid_position.kd: 0.2
      servo.default_timeout_s: 0.1
      servo.timeout_mode: 12
      servo.default_velocity_limit: 3.0
      servo.default_accel_limit: 30.0
      servo.fault_temperature: 75.0
  - id: 2
    bus: leg_fl
    joint: fl_hip
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -1.6
    position_max_rad: 2.6
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 3
    bus: leg_fl
    joint: fl_knee
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -2.7
    position_max_rad: -0.3
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 4
    bus: leg_fr
    joint: fr_hip_abd
    direction: -1
    gear_ratio: 6.0
    position_min_rad: -0.6
    position_max_rad: 0.6
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 5
    bus: leg_fr
    joint: fr_hip
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -1.6
    position_max_rad: 2.6
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 6
    bus: leg_fr
    joint: fr_knee
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -2.7
    position_max_rad: -0.3
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 7
    bus: leg_rl
    joint: rl_hip_abd
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -0.6
    position_max_rad: 0.6
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 8
    bus: leg_rl
    joint: rl_hip
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -1.6
    position_max_rad: 2.6
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 9
    bus: leg_rl
    joint: rl_knee
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -2.7
    position_max_rad: -0.3
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 10
    bus: leg_rr
    joint: rr_hip_abd
    direction: -1
    gear_ratio: 6.0
    position_min_rad: -0.6
    position_max_rad: 0.6
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 11
    bus: leg_rr
    joint: rr_hip
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -1.6
    position_max_rad: 2.6
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware
  - id: 12
    bus: leg_rr
    joint: rr_knee
    direction: 1
    gear_ratio: 6.0
    position_min_rad: -2.7
    position_max_rad: -0.3
    velocity_limit_rad_s: 8.0
    torque_limit_Nm: 12.0
    current_limit_A: 40.0
    firmware: *actuator_firmware

# The command path (transport -> impedance -> supervisor) at one rate; CPUs and priorities from the process
# table (docs/host-runtime.md). On a 4-core Pi, isolate CPU 1 for them (isolcpus=1 nohz_full=1).
processes:
  focrt-can-transport:
    rate_hz: 400.0
  focrt-supervisor:
    rate_hz: 400.0
  focrt-impedance:
    rate_hz: 400.0

# Standing pose: legs under the hips, knees bent. 40 N m/rad and 1 N m s/rad at each joint (kp_scale 0.70,
# kd_scale 0.87 of the firmware gains above at 6:1).
controller:
  type: joint
  output: position
  joint:
    kp_Nm_rad: 40.0
    kd_Nms_rad: 1.0
    targets:
      - joint: fl_hip_abd
        position_rad: 0.0
      - joint: fl_hip
        position_rad: 0.7
      - joint: fl_knee
        position_rad: -1.4
      - joint: fr_hip_abd
        position_rad: 0.0
      - joint: fr_hip
        position_rad: 0.7
      - joint: fr_knee
        position_rad: -1.4
      - joint: rl_hip_abd
        position_rad: 0.0
      - joint: rl_hip
        position_rad: 0.7
      - joint: rl_knee
        position_rad: -1.4
      - joint: rr_hip_abd
        position_rad: 0.0
      - joint: rr_hip
        position_rad: 0.7
      - joint: rr_knee
        position_rad: -1.4

# rt/joint_states and the other DDS topics for ROS 2 tools (loopback only in the shipped Cyclone file:
# point cyclonedds_config at one naming your network interface to see them from another machine).
telemetry:
  enabled: true
  domain_id: 0
  cyclonedds_config: config/cyclonedds.xml
  rates:
    motor_states_hz: 100.0
    supervisor_status_hz: 10.0
    loop_stats_hz: 1.0
  setpoints_enabled: false

# Safe action damp: a standing robot sinks slowly instead of dropping. 4 missed replies in a row (10 ms at
# 400 Hz) make a motor lost; the firmware watchdog (50 ms, sent with every command) stops a controller
# whose commands stop, whatever happened to the host.
supervisor:
  safe_action: damp
  heartbeat_timeout_s: 0.01
  stale_cycles_limit: 4
  command_timeout_s: 0.05
  max_winding_temp_C: 90.0
