# Is `ease` (examples/plugins/my_layer.py) better than the bare method, and than the shipped
# `gentle`? On the two shipped worlds where robots meet the herd and three generated fenced
# fields, in contact mode, paired by seed (docs/compare.md reads its report).
#
#   python -m herdphys compare examples/compare-ease.yaml --out runs/ease
title: ease against gentle
worlds:
  - worlds/crossing.yaml
  - worlds/gate.yaml
  - {random: {count: 3, seed: 100, fences: true}}   # map random --seed 100..102 --fences
set: {physics: {collisions: true}}
seeds: 10
baseline: bare
variants:
  bare: {}
  gentle: {controller: {collision_aware: [gentle]}}
  ease: {plugins: [plugins/my_layer.py], controller: {collision_aware: [ease]}}
metrics: [reached_goal, time_to_goal, robot_cow_strikes, robot_cow_impulse_max,
          cow_fence_seconds, formation_error_mean, leader_blocked_seconds, mean_ease_capped]
