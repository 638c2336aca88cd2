# The paper's map in contact mode, with the path fenced in: a 40 m wide lane (20 m either side
# of the path, inside the bound d = 48 m) built of solid fences, closed behind the start.
#
#   python -m herdphys worlds/paper-fenced-lane.yaml --headless
#
# Cows, robots and fences are rigid bodies here: at a high gain the herd still tries to cut the
# corners (compare worlds/paper-fixed-gain.yaml with controller.k_L=8), but the fence stops it.
# The fence corners are the miter points of the path offset by 20 m; the herd starts in a 15 m
# disc so that it begins inside the lane.
name: paper-fenced-lane
seed: 0
map: {width: 600, height: 400}
time: {dt: 1.0, duration: 40000, substeps: 8}
physics:
  collisions: true
  friction: 0.3
  collision_slop: 0.01
herd:
  count: 30
  start: {center: [55, 50], radius: 15}
robots:
  count: 5
  start: {center: [80, 50], radius: 3}
  formation: rigid
  drive: {max_speed: 2.0, max_accel: 0.5}
path:
  waypoints: [[50, 50], [240, 50], [240, 240], [430, 240], [550, 340]]
  bound: 48
danger:
  - {name: D1, circle: {center: [152, 138], radius: 30}}
  - {name: D2, circle: {center: [328, 152], radius: 30}}
  - {name: D3, circle: {center: [395, 330], radius: 32}}
  - {name: D4, circle: {center: [555, 200], radius: 35}}
fences:
  - polyline: [[30, 70], [220, 70], [220, 260], [422.7, 260], [537.2, 355.4]]   # left side
  - polyline: [[30, 30], [260, 30], [260, 220], [437.3, 220], [562.8, 324.6]]   # right side
  - polyline: [[30, 30], [30, 70]]                                              # behind A
goal: {center: [550, 340], radius: 20}
controller: {method: fixed_gain, k_L: 8.0}
output: {record_every: 10}
