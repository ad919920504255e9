# Motor drilling: config/drilling_vertical.yaml (the paper's string in 10 elements, the
# Detournay bit, hoisting) with mud pumps, the standpipe pressure and a 6 3/4 in mud motor
# above the 8 1/2 in bit (docs/model.md, "Hydraulics and mud motor").
#   Pumps: 0.0333 m^3/s (2,000 L/min, 528 gpm), accepted up to 0.06 m^3/s, ramping at
#   0.005 m^3/s^2 (0 to full flow in about 7 s).
#   Losses from the geometry (Blasius friction factor, plastic viscosity 30 mPa*s, 1,200
#   kg/m^3 mud): bore 6.3 MPa, annulus 4.8 MPa, nozzles 4.9 MPa (0.6 in^2 total flow area,
#   Cd 0.95): 160 bar off bottom (no surface lines). Mud bulk modulus 2.2 GPa (water-based
#   mud): a 1,350 m/s pressure wave, and the lumped column settles in about 10 s.
#   Motor: a 7:8-lobe power section of the size catalogues list for 6 3/4 in motors:
#   0.2 rev/gal (0.0189 m^3/rev: 106 rev/min at 2,000 L/min off bottom), 6.2 MPa (900 psi)
#   maximum differential pressure, 80 % torque efficiency (14.9 kN*m at the maximum), and a
#   leakage of 1.6e-9 m^3/s per Pa (the speed falls 30 % from no load to the maximum
#   differential pressure). Stalled, the whole flow leaks past the rotor: 20.8 MPa across it.
#   The top drive turns the string at 6 rad/s (57 rev/min); the bit at that plus the rotor.
# Drive it with the controller's auto-driller (docs/controllers.md), started with this file
#   for its `controller` section: `ros2 run drill_sim_ros controller --ros-args --params-file
#   config/drilling_motor.yaml -p hoist_mode:=autodriller` (`drill-sim-controller` on the pip route),
#   or with cmd_flow_rate and cmd_block_speed by hand.
rig:
  ros__parameters:
    rate_hz: 1000.0
    axial:
      enabled: true
    hydraulics:
      enabled: true
      losses: geometry
    pumps:
      flow_rate: 0.0333               # m^3/s (2,000 L/min)
      max_flow_rate: 0.06
      ramp: 0.005                     # m^3/s^2
    motor:
      enabled: true
      displacement: 0.0189            # m^3/rev (0.2 rev/gal)
      efficiency: 0.8
      leakage: 1.6e-9                 # m^3/s per Pa
      max_differential_pressure: 6.2e6  # Pa (900 psi)
      restart_fraction: 0.5
    string:
      model: geometry
      elements: 10
      length: 2500.0
      pipe_outer_diameter: 0.127
      pipe_inner_diameter: 0.108
      collar_length: 428.9
      collar_outer_diameter: 0.180
      collar_inner_diameter: 0.103
      shear_modulus: 7.96e10
      youngs_modulus: 2.1e11          # E, Pa
      density: 7800.0
      bit_inertia: 1.0
      bit_mass: 100.0                 # kg
      damping_per_length: 0.0216
      axial_damping_per_length: 1.5e7 # N*s/m for one metre of pipe (~2 % in the first mode)
    mud:
      density: 1200.0
      viscosity: 0.03                 # Pa*s, plastic viscosity
      bulk_modulus: 2.2e9             # Pa
    well:
      inclination: 0.0
      friction_coefficient: 0.0
      hole_depth: 2929.9
      bit_off_bottom: 1.0
    hoist:
      line_stiffness: 1.0e7
      block_speed: 0.0
      max_block_speed: 0.5
    bit:
      model: detournay
      radius: 0.108
      intrinsic_energy: 2.0e8
      cutting_ratio: 0.6
      contact_strength: 6.0e7
      wearflat_length: 0.0012
      friction_coefficient: 0.6
      geometry_factor: 1.0
      contact_stiffness: 1.0e8
      nozzle_area: 3.87e-4            # m^2 (0.6 in^2 total flow area)
    drive:
      mode: ideal_speed
      inertia: 2900.0
      speed_setpoint: 6.0
      max_speed: 40.0

# The controller beside this rig: it holds the rig's speed and commands nothing the rig's
# drive.max_speed refuses (the controller's own defaults are the paper case's 50 rad/s).
controller:
  ros__parameters:
    setpoint: 6.0          # rad/s, the rig's drive.speed_setpoint
    max_speed: 40.0         # rad/s, the rig's drive.max_speed
    profile:
      speeds: [0.0, 6.0]   # rad/s, the profile mode's ramp up to the setpoint
