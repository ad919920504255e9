# The paper's case as its text states it (section 3.1): J2 = 388 kg*m^2, b = 18 N*m*s/rad on
# both inertias (eq. (6)), C = 432 N*m/rad, Ma = 57950 N*m, M0 = 37000 N*m, and the top drive
# an ideal speed source at 50 rad/s. The paper gives neither the top-drive inertia (it does
# not matter to an ideal speed source; it only enters the reported motor torque) nor the
# Stribeck speed: we take J1 = 2900 kg*m^2 (Aarsnes & Shor 2018) and ws = 1 rad/s.
# Use: ros2 run drill_sim_ros rig --ros-args --params-file config/paper_table1.yaml
#      drill-sim simulate config/paper_table1.yaml --duration 60 --out run1
rig:
  ros__parameters:
    rate_hz: 1000.0
    publish_rate_hz: 100.0
    string:
      model: lumped
      inertia: [2900.0, 388.0]        # kg*m^2, top drive first
      stiffness: [432.0]              # N*m/rad
      damping: [0.0]                  # N*m*s/rad, relative
      ground_damping: [18.0, 18.0]    # N*m*s/rad, b of eq. (6) on both inertias
    friction:
      static_torque: 57950.0          # Ma, N*m
      coulomb_torque: 37000.0         # M0, N*m
      stribeck_speed: 1.0             # ws, rad/s
      stribeck_exponent: 1.0          # sigma
    drive:
      mode: ideal_speed
      speed_setpoint: 50.0            # rad/s
