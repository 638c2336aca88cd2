# The collision-aware layers where cows press in: each method bare and with
# [unblock, slide, gentle], all in contact mode, paired by seed (docs/collision-aware.md,
# "Crowds", has its numbers).
#
#   python -m herdphys compare crowds --out runs/crowds --workers 2
#
# The worlds:
# - paper-followers-m1: the paper's map with Strömbom sheep that all follow the robots
#   (the 2026 paper's followers walk at the robot at full speed and close in all round it);
#   Method 1 leads them. Runs cut at 20000 s (bare Method 1 needs about 1800 s).
# - crossing-lead-herd: worlds/crossing.yaml (the robots start behind a dense herd and must
#   pass it) with one robot and half the sheep following it, under lead_herd, which leads
#   while a sheep follows and drives otherwise.
# - crossing-m1, crossing-m3: worlds/crossing.yaml as it ships (Schwager cows, five robots),
#   Methods 1 and 3: what the layers were first made for.
title: Collision-aware layers in crowds
set: {physics: {collisions: true}, output: {record_every: 50}}
worlds:
  - {file: worlds/paper-fixed-gain.yaml, name: paper-followers-m1,
     set: {herd: {model: {kind: strombom}, robots_as: {mixed: {followers: 1.0}}},
           time: {duration: 20000}, controller: {method: fixed_gain, k_L: 3.0}}}
  - {file: worlds/crossing.yaml, name: crossing-lead-herd,
     set: {herd: {model: {kind: strombom}, robots_as: {mixed: {followers: 0.5}}},
           robots: {count: 1}, controller: {method: lead_herd}}}
  - {file: worlds/crossing.yaml, name: crossing-m1,
     set: {controller: {method: fixed_gain, k_L: 3.0}}}
  - {file: worlds/crossing.yaml, name: crossing-m3,
     set: {controller: {method: potential_field, k_L: 3.0}}}
seeds: 3
baseline: none
variants:
  none: {}
  layers: {controller: {collision_aware: [unblock, slide, gentle]}}
metrics: [reached_goal, time_to_goal, robot_cow_strikes, robot_cow_strikes_commanded,
          robot_cow_contacts, robot_cow_impulse_max, leader_blocked_seconds, mean_lead_distance,
          cows_left_behind]
quick: {seeds: 3, duration: 1500}
