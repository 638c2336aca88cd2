# The robots start behind the herd and must pass it to lead it: the world where robots meet cows
# most, the test of the `gentle` layer (docs/collision-aware.md).
#
#   python -m herdphys worlds/crossing.yaml --headless
#   python -m herdphys worlds/crossing.yaml --headless --set "controller.collision_aware=[gentle]"
#
# Layout (metres, x east, y north):
# - A 320 m x 160 m field with no danger regions and no fences, so that what differs between
#   runs with and without a layer is what the robots do among the cows.
# - 30 cows start in a 15 m disc about (80, 80): denser than the paper's 25 m disc, so the herd
#   is a crowd the robots cannot pass without touching cows.
# - The five robots start 32 m west of the herd's centre (about 17 m behind its edge), in a 3 m
#   ring, with the path starting at the herd and running east to B at (280, 80): Method 1's
#   leader goes to the path's start and runs along it, straight through the herd; the followers
#   keep their places about it. Method 3's leader steers round the herd's centre toward B.
# - bound d = 40 m: room for the herd to spread while it turns to follow.
name: crossing
seed: 0
map: {width: 320, height: 160}
time: {dt: 1.0, duration: 12000}
physics: {collisions: true}
herd:
  count: 30
  start: {center: [80, 80], radius: 15}
robots:
  count: 5
  start: {center: [48, 80], radius: 3}
  formation: rigid
  drive: {max_speed: 2.0, max_accel: 0.5}
path:
  waypoints: [[80, 80], [290, 80]]
  bound: 40
goal: {center: [280, 80], radius: 15}
controller: {method: fixed_gain, k_L: 3.0}
output: {record_every: 5}
