# Strömbom, Hoitt and Cloud 2026's mixed herd: 50 sheep of Strömbom's model, each a follower
# (the robot is a herd member to it) or an evader (the robot is a threat), in proportion
# followers = p; one robot that leads while a sheep follows and herds when none does
# (controller lead_herd, docs/shepherding.md). The field, start and goal are
# worlds/strombom-field.yaml's.
#
#   python -m herdphys worlds/strombom-mixed.yaml --headless
#   python -m herdphys worlds/strombom-mixed.yaml --headless --set herd.robots_as.mixed.followers=1.0
#   python tools/studies/bench_shepherding.py
name: strombom-mixed
seed: 0
map: {width: 150, height: 150}
time: {dt: 1.0, duration: 6000}
physics: {collisions: false}
herd:
  count: 50
  start: {center: [105, 105], radius: 20}
  model: {kind: strombom}
  robots_as: {mixed: {followers: 0.5}}
robots:
  count: 1
  start: {center: [10, 10], radius: 0}
goal: {center: [20, 20], radius: 15}
controller: {method: lead_herd}
output: {record_every: 10}
