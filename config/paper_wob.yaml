# The paper's case (config/paper_table1.yaml) with the bit friction from weight on bit:
# Ma = mu_s R WOB, M0 = mu_c R WOB. R = 0.108 m (an 8.5 in bit), mu_s = 0.8 and
# mu_c = 0.5108 keep the paper's ratio M0/Ma = 37000/57950, so WOB = 670.7 kN gives the
# paper's Ma = 57950 N*m and M0 = 37000 N*m. For stability maps over speed and WOB.
# Use: drill-sim sweep config/sweeps/paper_map.yaml --out paper_map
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
      stribeck_speed: 1.0             # ws, rad/s
      stribeck_exponent: 1.0          # sigma
      bit_radius: 0.108               # R, m
      static_coefficient: 0.8         # mu_s
      coulomb_coefficient: 0.5108     # mu_c
      wob: 670718.0                   # N, the paper's Ma
    drive:
      mode: ideal_speed
      speed_setpoint: 50.0            # rad/s
