# A simulated two-joint leg (hip, knee) under gravity; the foot follows a circle under Cartesian impedance.
robot: leg
allow_non_rt: true

buses:
  - name: bus0
    type: sim

motors:
  - id: 1
    bus: bus0
    joint: hip
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -2.5
    position_max_rad: 2.5
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.5
    current_limit_A: 25.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 25.0
      servo.default_timeout_s: 0.1
      servo.fault_temperature: 75.0
  - id: 2
    bus: bus0
    joint: knee
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -2.8
    position_max_rad: 2.8
    velocity_limit_rad_s: 30.0
    torque_limit_Nm: 1.5
    current_limit_A: 25.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 25.0
      servo.default_timeout_s: 0.1
      servo.fault_temperature: 75.0

controller:
  type: cartesian
  output: torque
  cartesian:
    link_lengths_m: [0.12, 0.12]
    link_masses_kg: [0.3, 0.2]
    stiffness_N_m: [300.0, 300.0]
    damping_Ns_m: [8.0, 8.0]
    gravity_compensation: true
    trajectory:
      type: circle
      center_m: [0.0, -0.18]
      radius_m: 0.03
      period_s: 2.0

simulation:
  load: leg
  leg:
    link_lengths_m: [0.12, 0.12]
    link_masses_kg: [0.3, 0.2]
    gravity_m_s2: 9.81
    joint_damping_Nms_rad: 0.01
  bus_voltage_V: 24.0

telemetry:
  enabled: true
  domain_id: 0
  cyclonedds_config: config/cyclonedds.xml
  rates:
    motor_states_hz: 100.0
    supervisor_status_hz: 10.0
    loop_stats_hz: 1.0
  setpoints_enabled: false

supervisor:
  safe_action: damp
  damping_kd_scale: 1.0
  heartbeat_timeout_s: 0.01
  # 20 missed cycles (20 ms at 1 kHz) before the supervisor goes safe on a stale motor: rides through the
  # few-ms scheduling stalls of a shared VM, still well inside the firmware watchdog (50-100 ms).
  stale_cycles_limit: 20
  command_timeout_s: 0.05
