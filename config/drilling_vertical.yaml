# A vertical well drilled with a PDC (drag) bit: the paper's string geometry (2,500 m of 5 in
# drill pipe, 428.9 m of drill collars; config/paper_geometry.yaml says where each value comes
# from) cut into 10 elements, with axial dynamics, hoisting and the Detournay bit law.
#   Bit law: a = 0.108 m (8 1/2 in bit); epsilon = 200 MPa, zeta = 0.6, sigma = 60 MPa,
#   l = 1.2 mm, mu = 0.6, gamma = 1: within the ranges of Detournay & Defourny (1992) and
#   Richard, Germay & Detournay (2007) (epsilon tens to hundreds of MPa, zeta 0.5-0.8,
#   mu*gamma 0.4-1). At 60 kN WOB it cuts 4.0 mm per revolution with 5.0 kN*m on the bit:
#   27.7 m/h at 115 rpm (12 rad/s).
#   Hoisting: drill line 1e7 N/m (a 10-line reeving of 1 1/4 in wire rope about 40 m long);
#   the string's own 2.9e5 N/m dominates the axial compliance, which sets the auto-driller's
#   loop gain (docs/controllers.md, "The auto-driller").
#   Mud 1,200 kg/m^3 (buoyancy factor 0.846). The hole is 2,929.9 m deep; the bit starts 1 m
#   off bottom, at rest.
# Drive it with the controller's auto-driller (docs/controllers.md), started with this file
#   for its `controller` section: `ros2 run drill_sim_ros controller --ros-args --params-file
#   config/drilling_vertical.yaml -p hoist_mode:=autodriller -p wob_setpoint:=60000.0`
#   (`drill-sim-controller` on the pip route).
rig:
  ros__parameters:
    rate_hz: 1000.0
    axial:
      enabled: true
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
    drive:
      mode: ideal_speed
      inertia: 2900.0
      speed_setpoint: 12.0
      max_speed: 40.0

# The controller beside this rig: it holds the rig's speed and commands nothing the rig's
# drive.max_speed refuses (the controller's own defaults are the paper case's 50 rad/s).
controller:
  ros__parameters:
    setpoint: 12.0          # rad/s, the rig's drive.speed_setpoint
    max_speed: 40.0         # rad/s, the rig's drive.max_speed
    profile:
      speeds: [0.0, 12.0]   # rad/s, the profile mode's ramp up to the setpoint
