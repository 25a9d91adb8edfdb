# One simulated X4114-class motor on a simulated CAN-FD bus, holding a slow sine with a joint spring-damper.
robot: single
allow_non_rt: true          # development: run SCHED_OTHER with a warning when RT is not permitted

buses:
  - name: bus0
    type: sim

motors:
  - id: 1
    bus: bus0
    joint: joint0
    direction: 1
    gear_ratio: 1.0
    position_min_rad: -6.0
    position_max_rad: 6.0
    velocity_limit_rad_s: 40.0
    torque_limit_Nm: 0.5
    current_limit_A: 10.0
    sim_preset: x4114_class
    firmware:
      servo.max_current_A: 20.0
      servo.pid_position.kp: 10.0
      servo.pid_position.kd: 0.2
      servo.default_timeout_s: 0.1
      servo.derate_temperature: 50.0
      servo.fault_temperature: 75.0
      motor.invert: 0

controller:
  type: joint
  output: torque
  joint:
    kp_Nm_rad: 1.0
    kd_Nms_rad: 0.02
    targets:
      - joint: joint0
        position_rad: 0.0
        amplitude_rad: 0.5
        period_s: 2.0

simulation:
  load: inertia
  inertia:
    inertia_kgm2: 0.0005
    damping_Nms_rad: 0.0005
  bus_voltage_V: 24.0

telemetry:
  enabled: false

supervisor:
  safe_action: stop
  heartbeat_timeout_s: 0.01
  # 20 missed cycles (20 ms at 1 kHz) before the supervisor goes safe on a stale motor: rides through the
  # few-ms scheduling stalls of a shared VM, still well inside the firmware watchdog (50-100 ms).
  stale_cycles_limit: 20
  command_timeout_s: 0.05
