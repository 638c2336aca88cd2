# A yard: the herd brought from a paddock through a 6 m gate into a fenced pen, and the run
# ends when nine tenths of it is in (docs/collision-aware.md, "Yard worlds").
#
#   python -m herdphys worlds/yard-pen.yaml --headless
#
# Layout (metres, x east, y north):
# - The pen, 40 m x 40 m (x 150 to 190, y 90 to 130), is fenced on every side; its west side
#   has a 6 m gate (y 107 to 113). The goal is the pen's inside, `until: {cows: 0.9}`.
# - 30 cows start in a 12 m disc about (70, 60), in the paddock, 94 m from the gate (73 m
#   from the pen at the nearest).
# - The path runs from the herd up to the gate's axis 40 m before it, then along the axis
#   through the gate to the pen's far side: the herd walks the last stretch straight at it.
# - Five robots in a rigid ring 6 m wide, led by Method 3 with the three collision-aware
#   layers: of the shipped controllers, the quickest to fill the pen in contact mode (3 seeds,
#   examples/compare-yards.yaml). Method 3 aims at the pen's centre, (170, 110), the goal
#   polygon's centroid; its field's pull goes round the pen's fence to the gate.
name: yard-pen
seed: 0
map: {width: 220, height: 160}
time: {dt: 1.0, duration: 12000}
physics: {collisions: true}
herd:
  count: 30
  start: {center: [70, 60], radius: 12}
robots:
  count: 5
  start: {center: [90, 70], radius: 3}
  formation: rigid
  drive: {max_speed: 2.0, max_accel: 0.5}
path:
  waypoints: [[70, 60], [110, 110], [180, 110]]
  bound: 30
fences:
  - {polyline: [[150, 107], [150, 90], [190, 90], [190, 130], [150, 130], [150, 113]],
     thickness: 0.2}                                                # the pen, its gate west
goal:
  polygon: [[150, 90], [190, 90], [190, 130], [150, 130]]
  until: {cows: 0.9}
controller: {method: potential_field, k_L: 3.0, collision_aware: [unblock, slide, gentle]}
output: {record_every: 5}
