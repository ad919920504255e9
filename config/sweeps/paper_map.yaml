# Stability map of the paper's two-inertia case: top-drive speed against weight on bit,
# each point from rest and from steady rotation (the hatched region of map.png is where the
# two differ: the string sticks from rest although steady rotation is stable).
# Use: drill-sim sweep config/sweeps/paper_map.yaml --out paper_map   (5000 cases)
base: ../paper_wob.yaml
duration: 120.0
window: 30.0
initial: both
axes:
  drive.speed_setpoint: {start: 5.0, stop: 100.0, num: 50}   # rad/s
  friction.wob: {start: 100000.0, stop: 1000000.0, num: 50}  # N
