# The envelope Z-Torque opens: the paper map (from rest) with the controller in the loop,
# one panel with a constant speed command (ramped at max_acceleration from rest) and one
# with ztorque (Z = 409.4 N*m*s/rad, the paper case's sqrt(C J2)).
# Use: drill-sim sweep config/sweeps/ztorque_envelope.yaml --out ztorque_envelope
base: ../paper_wob.yaml
controller:
  mode: constant
  impedance: 409.4
duration: 120.0
window: 30.0
initial: rest
axes:
  drive.speed_setpoint: {start: 5.0, stop: 100.0, num: 50}   # rad/s
  friction.wob: {start: 100000.0, stop: 1000000.0, num: 50}  # N
  controller.mode: [constant, ztorque]
