# The paper's Table 1 through eqs (1)-(3), with the diameters un-swapped (Table 1 labels the
# 127 mm pipe diameter "inner" and 108 mm "outer"; likewise 180 mm / 103 mm for the collar).
# Eq. (3) then gives C = 387.9 N*m/rad (the text states 432), and eq. (2) with
# b_f = 0.0216 N*m*s/rad per metre gives b = 18 N*m*s/rad. What the paper leaves out, chosen:
#   collar length L2 = 428.9 m, so that eq. (1) with J_bit = 1 kg*m^2 gives the stated
#   J2 = 388 kg*m^2 (the pipe's L1/3 share is 79.2 kg*m^2); Stribeck speed ws = 1 rad/s;
#   top-drive inertia J1 = 2900 kg*m^2 (Aarsnes & Shor 2018).
# `drill-sim params config/paper_geometry.yaml` prints the lumped model this gives.
rig:
  ros__parameters:
    rate_hz: 1000.0
    string:
      model: geometry
      elements: 1
      length: 2500.0                  # L1, m
      pipe_outer_diameter: 0.127      # m
      pipe_inner_diameter: 0.108      # m
      collar_length: 428.9            # L2, m (chosen, see above)
      collar_outer_diameter: 0.180    # m
      collar_inner_diameter: 0.103    # m
      shear_modulus: 7.96e10          # G, Pa
      density: 7800.0                 # rho, kg/m^3
      bit_inertia: 1.0                # J_bit, kg*m^2 (chosen)
      damping_per_length: 0.0216      # b_f, N*m*s/rad per metre
    friction:
      static_torque: 57950.0
      coulomb_torque: 37000.0
      stribeck_speed: 1.0
      stribeck_exponent: 1.0
    drive:
      mode: ideal_speed
      inertia: 2900.0                 # J1, kg*m^2
      speed_setpoint: 50.0
