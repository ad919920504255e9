# A build-and-hold well drilled with a PDC (drag) bit: vertical to 1,500 m, a build at
# 3 deg/30 m to 60 deg (reached at 2,100 m), then a tangent held at 60 deg to a total depth of
# 3,000 m (the well.survey_* stations; the path between them by minimum curvature,
# docs/model.md "Well path from a survey"). The same survey is the build-and-hold case of
# public soft-string torque-and-drag code (md 0, 1500, 2100, 3000 m; 0, 0, 60, 60 deg).
#   String: 2,769 m of 5 in drill pipe (127/108 mm) and 230 m of drill collars (180/103 mm),
#   the paper's pipe and collar sections and steel (config/paper_geometry.yaml says where
#   each value comes from), cut into 10 elements; the bit 1 m off bottom at the start.
#   Wall friction 0.25: a typical cased/open-hole mix of soft-string torque and drag
#   (Johancsik, Friesen & Dawson, SPE 11380, 1984). The tension through the build presses
#   the pipe to the high side: pick-up and slack-off differ far more than the same string in
#   a straight 60 deg hole.
#   Bit law: a = 0.108 m (8 1/2 in bit); epsilon = 200 MPa, zeta = 0.6, sigma = 60 MPa,
#   l = 1.2 mm, mu = 0.6, gamma = 1: within the ranges of Detournay & Defourny (1992) and
#   Richard, Germay & Detournay (2007) (epsilon tens to hundreds of MPa, zeta 0.5-0.8,
#   mu*gamma 0.4-1).
#   Hoisting: drill line 1e7 N/m (a 10-line reeving of 1 1/4 in wire rope about 40 m long).
#   Mud 1,200 kg/m^3 (buoyancy factor 0.846).
# Drive it with the controller's auto-driller (docs/controllers.md), started with this file
#   for its `controller` section: `ros2 run drill_sim_ros controller --ros-args --params-file
#   config/drilling_build_hold.yaml -p hoist_mode:=autodriller -p wob_setpoint:=60000.0`
#   (`drill-sim-controller` on the pip route).
rig:
  ros__parameters:
    rate_hz: 1000.0
    axial:
      enabled: true
    string:
      model: geometry
      elements: 10
      length: 2769.0
      pipe_outer_diameter: 0.127
      pipe_inner_diameter: 0.108
      collar_length: 230.0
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
      survey_md: [0.0, 1500.0, 2100.0, 3000.0]
      survey_inclination: [0.0, 0.0, 60.0, 60.0]
      survey_azimuth: [0.0, 0.0, 0.0, 0.0]
      friction_coefficient: 0.25
      hole_depth: 3000.0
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
