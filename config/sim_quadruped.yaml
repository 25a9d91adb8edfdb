# A simulated 12-motor quadruped on two CAN-FD buses (front legs on bus0, rear legs on bus1), every joint
# holding a stance pose with a joint spring-damper. The 1 kHz benchmark deployment.
robot: quad
allow_non_rt: true

buses:
  - name: bus0
    type: sim
  - name: bus1
    type: sim

motors:
  - id: 1
    bus: bus0
    joint: fl_hip_abd
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 2
    bus: bus0
    joint: fl_hip
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 3
    bus: bus0
    joint: fl_knee
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 4
    bus: bus0
    joint: fr_hip_abd
    direction: -1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 5
    bus: bus0
    joint: fr_hip
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 6
    bus: bus0
    joint: fr_knee
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 7
    bus: bus1
    joint: rl_hip_abd
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 8
    bus: bus1
    joint: rl_hip
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 9
    bus: bus1
    joint: rl_knee
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 10
    bus: bus1
    joint: rr_hip_abd
    direction: -1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 11
    bus: bus1
    joint: rr_hip
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1
  - id: 12
    bus: bus1
    joint: rr_knee
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -3.0
    position_max_rad: 3.0
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.0
    current_limit_A: 20.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.default_timeout_s: 0.1

processes:
  focrt-can-transport:
    rate_hz: 1000.0

controller:
  type: joint
  output: position
  joint:
    kp_Nm_rad: 2.0
    kd_Nms_rad: 0.05
    targets:
      - joint: fl_hip_abd
        position_rad: 0.0
      - joint: fl_hip
        position_rad: 0.6
      - joint: fl_knee
        position_rad: -1.2
      - joint: fr_hip_abd
        position_rad: 0.0
      - joint: fr_hip
        position_rad: 0.6
      - joint: fr_knee
        position_rad: -1.2
      - joint: rl_hip_abd
        position_rad: 0.0
      - joint: rl_hip
        position_rad: 0.6
      - joint: rl_knee
        position_rad: -1.2
      - joint: rr_hip_abd
        position_rad: 0.0
      - joint: rr_hip
        position_rad: 0.6
      - joint: rr_knee
        position_rad: -1.2

simulation:
  load: inertia
  inertia:
    inertia_kgm2: 0.001
    damping_Nms_rad: 0.001
  bus_voltage_V: 24.0

telemetry:
  enabled: true
  domain_id: 0
  cyclonedds_config: config/cyclonedds.xml
  rates:
    motor_states_hz: 1000.0
    supervisor_status_hz: 10.0
    loop_stats_hz: 1.0
  setpoints_enabled: false

supervisor:
  safe_action: damp
  heartbeat_timeout_s: 0.01
  # 20 missed cycles (20 ms at 1 kHz) before the supervisor goes safe on a stale motor: rides through the
  # few-ms scheduling stalls of a shared VM, still well inside the firmware watchdog (50-100 ms).
  stale_cycles_limit: 20
  command_timeout_s: 0.05
