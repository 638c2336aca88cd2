# The collision-aware layer study as a variants file: every method with and without each
# shipped layer, on five worlds where bodies matter, all in contact mode, paired by seed
# (docs/collision-aware.md has its numbers over 20 seeds; the yards', yard-pen and
# yard-race, over the seeds it says).
#
#   python -m herdphys compare layers --out runs/layers       # or: herdphys layer-study
#
# Each world entry is a world file under one method (its controller section as the paper's
# gains give it); each variant adds layers to it. To compare a layer of your own, copy this
# file, add `mine: {plugins: [my_layer.py], controller: {collision_aware: [mine]}}` under
# variants, and run `herdphys compare my-layers.yaml --out DIR`.
title: Collision-aware layers
set: {physics: {collisions: true}}
worlds:
  - {file: worlds/crossing.yaml, name: crossing-m1,
     set: {controller: &m1 {method: fixed_gain, k_L: 3.0}}}
  - {file: worlds/crossing.yaml, name: crossing-m2,
     set: {controller: &m2 {method: adaptive_gain, alpha: 10.0}}}
  - {file: worlds/crossing.yaml, name: crossing-m3,
     set: {controller: &m3 {method: potential_field, k_L: 3.0}}}
  - {file: worlds/gate.yaml, name: gate-m1, set: {controller: *m1}}
  - {file: worlds/gate.yaml, name: gate-m2, set: {controller: *m2}}
  - {file: worlds/gate.yaml, name: gate-m3, set: {controller: *m3}}
  - {file: worlds/paper-fenced-lane.yaml, name: paper-fenced-lane-m1, set: {controller: *m1}}
  - {file: worlds/paper-fenced-lane.yaml, name: paper-fenced-lane-m2, set: {controller: *m2}}
  - {file: worlds/paper-fenced-lane.yaml, name: paper-fenced-lane-m3, set: {controller: *m3}}
  # The yards' files carry their own layers and controllers: each entry takes them off.
  - {file: worlds/yard-pen.yaml, name: yard-pen-m1,
     set: {controller: {method: fixed_gain, k_L: 3.0, collision_aware: []}}}
  - {file: worlds/yard-pen.yaml, name: yard-pen-m2,
     set: {controller: {method: adaptive_gain, alpha: 10.0, collision_aware: []}}}
  - {file: worlds/yard-pen.yaml, name: yard-pen-m3,
     set: {controller: {method: potential_field, k_L: 3.0, collision_aware: []}}}
  - {file: worlds/yard-race.yaml, name: yard-race-collect-drive,
     set: {controller: {method: collect_drive, collision_aware: []}}}
seeds: 20
baseline: none
variants:
  none: {}
  gentle: {controller: {collision_aware: [gentle]}}
  unblock: {controller: {collision_aware: [unblock]}}
  slide: {controller: {collision_aware: [slide]}}
  all three: {controller: {collision_aware: [unblock, slide, gentle]}}
metrics: [robot_cow_strikes, robot_cow_strikes_commanded, robot_cow_contacts, robot_cow_impulse_max, robot_cow_impulse_total,
          robot_fence_contacts, cow_fence_seconds, leader_blocked_seconds, formation_error_mean,
          time_to_goal, danger_entries, reached_goal, cows_in_goal]
quick: {seeds: 3, duration: 1500, worlds: [crossing-m1, gate-m1, paper-fenced-lane-m1]}
