# A yard: the herd moved along a race, 4 m wide and 50 m long, into a pen at its end; the run
# ends when nine tenths of it is in (docs/collision-aware.md, "Yard worlds").
#
#   python -m herdphys worlds/yard-race.yaml --headless
#
# Layout (metres, x east, y north):
# - A funnel (two fences from 70 m apart to 4 m over 20 m) leads into the race, x 190 to
#   240, y 58 to 62: two cows abreast, not three.
# - The race opens into the pen, 40 m x 40 m (x 240 to 280, y 40 to 80), fenced on every
#   other side. The goal is the pen's inside, `until: {cows: 0.9}`.
# - 30 of Strömbom's sheep (they flee the robot) start in a 12 m disc about (50, 60), 120 m
#   before the funnel's mouth; the robot starts 30 m behind them, on the race's axis.
# - One robot drives them from behind (collect_drive), the path straight along the race's
#   axis to the pen's far side giving it the way. The paper's herd follows its robots and
#   holds together, and no shipped leader gets a cow of it along the race into the pen
#   (docs/collision-aware.md, "Yard worlds"); driven sheep go along it.
name: yard-race
seed: 0
map: {width: 310, height: 120}
time: {dt: 1.0, duration: 12000}
physics: {collisions: true}
herd:
  count: 30
  start: {center: [50, 60], radius: 12}
  model: {kind: strombom}     # robots_as: threat is this model's default
robots:
  count: 1
  start: {center: [20, 60], radius: 0}
  drive: {max_speed: 2.0, max_accel: 0.5}
path:
  waypoints: [[50, 60], [270, 60]]
  bound: 30
fences:
  - {polyline: [[170, 25], [190, 58], [240, 58], [240, 40], [280, 40], [280, 80], [240, 80],
                [240, 62], [190, 62], [170, 95]], thickness: 0.2}   # funnel, race and pen
goal:
  polygon: [[240, 40], [280, 40], [280, 80], [240, 80]]
  until: {cows: 0.9}
controller: {method: collect_drive}
output: {record_every: 5}
