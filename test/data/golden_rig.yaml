# The rig of the golden lockstep bag (test/data/golden_lockstep): the paper's case (Table 1 as
# the text states it) driven by cmd_speed, one 100 Hz publish period per command.
rig:
  ros__parameters:
    lockstep: true
    publish_clock: false
    rate_hz: 1000.0
    publish_rate_hz: 100.0
    string:
      model: lumped
      inertia: [2900.0, 388.0]
      stiffness: [432.0]
      damping: [0.0]
      ground_damping: [18.0, 18.0]
    friction:
      static_torque: 57950.0
      coulomb_torque: 37000.0
      stribeck_speed: 1.0
      stribeck_exponent: 1.0
    drive:
      mode: ideal_speed
      speed_setpoint: 0.0
