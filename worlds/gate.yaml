# The herd through a gate in a fence line into a pen: the world where bodies meet fences, the
# test of the `slide` and `unblock` layers (docs/collision-aware.md).
#
#   python -m herdphys worlds/gate.yaml --headless
#   python -m herdphys worlds/gate.yaml --headless --set "controller.collision_aware=[slide]"
#
# Layout (metres, x east, y north):
# - A fence line runs north-south across the field at x = 150 with a 14 m gate (y 93 to 107).
#   East of it a pen, 115 m x 120 m, closed on its other three sides; B, the goal, is inside.
# - 30 cows start in a 15 m disc about (70, 100), west of the fence, on the gate's axis.
# - Five robots start 30 m ahead of the herd, in an 8 m ring about the leader: the rigid
#   formation is 17 m wide, wider than the gate, so the followers north and south of the leader
#   meet the fence beside the gate while the leader goes through it. A follower that pushes on
#   is stopped by the fence (its slot is beyond it); the herd, drawn to the robots, crowds the
#   gate and presses against the fence on either side of it.
# - The path runs straight from the herd through the gate to B; bound d = 40 m.
name: gate
seed: 0
map: {width: 300, height: 200}
time: {dt: 1.0, duration: 12000}
physics: {collisions: true}
herd:
  count: 30
  start: {center: [70, 100], radius: 15}
robots:
  count: 5
  start: {center: [100, 100], radius: 8}
  formation: rigid
  drive: {max_speed: 2.0, max_accel: 0.5}
path:
  waypoints: [[70, 100], [230, 100]]
  bound: 40
fences:
  - {polyline: [[150, 0], [150, 93]], thickness: 0.2}                          # south of the gate
  - {polyline: [[150, 107], [150, 200]], thickness: 0.2}                       # north of it
  - {polyline: [[150, 160], [265, 160], [265, 40], [150, 40]], thickness: 0.2}  # the pen
goal: {center: [215, 100], radius: 15}
controller: {method: fixed_gain, k_L: 3.0}
output: {record_every: 5}
