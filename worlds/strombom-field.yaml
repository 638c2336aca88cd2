# Strömbom et al. 2014's shepherding problem: 50 sheep of their model in a 150 m x 150 m field,
# one robot they fear (a dog), driven into a goal disc by collect-and-drive (docs/shepherding.md).
#
#   python -m herdphys worlds/strombom-field.yaml --headless
#   python -m herdphys worlds/strombom-field.yaml --headless --set physics.collisions=true
#   python tools/studies/bench_shepherding.py            # the seed statistics
#
# Units follow the paper's: one step is 1 s and a sheep moves delta = 1 m a step, so r_a = 2 m
# and the robot's speed 1.5 m/s (delta_s = 1.5). The sheep start in a 20 m disc about (105, 105),
# the field's far corner as in the 2026 code's start (its upper third); the goal is a 15 m disc
# (the 2026 code's delivery radius) about (20, 20), and the robot starts beside it.
name: strombom-field
seed: 0
map: {width: 150, height: 150}
time: {dt: 1.0, duration: 6000}
physics: {collisions: false}
herd:
  count: 50
  start: {center: [105, 105], radius: 20}
  model: {kind: strombom}     # robots_as: threat is this model's default
robots:
  count: 1
  start: {center: [10, 10], radius: 0}
goal: {center: [20, 20], radius: 15}
controller: {method: collect_drive}
output: {record_every: 10}
