# Leading versus driving as a variants file: the paper's leading methods (Method 1 and Method 3,
# with and without the collision-aware layers) against driving from behind (collect_drive,
# Strömbom 2014) and leading when a cow follows (lead_herd, Strömbom 2026), with several robots
# and with one, in contact mode (docs/leading-vs-driving.md has its numbers).
#
#   python -m herdphys compare leading-vs-driving --out runs/lvd
#   python -m herdphys compare leading-vs-driving --out runs/lvd-quick --quick
#
# What is paired. A world entry is one map under one herd; the variants change only the
# controller (and the robot count) on it, so every variant's run has a twin of the baseline,
# Method 1, on the same map, the same herd and the same seed. Herds differ between entries,
# never within one: a herd's own rows are the answer for that herd; the pooled rows ("all")
# mix herds and maps and are not an answer to anything.
#
# The herds (the entry's name says which): Schwager cows taking the robots as members (the
# paper's), the same cows fearing them (threat), the same cows mixed half and half
# (mixed-0.5), Strömbom's sheep fearing them (strombom: a mixed herd at p = 0), and Strömbom
# sheep mixed half and half and all followers (strombom-mixed-0.5, strombom-mixed-1). A
# Schwager herd mixed at p = 0 is the threat herd and at p = 1 the member herd (to rounding,
# docs/herd-models.md), so those two are not run twice.
#
# The maps: the paper's (worlds/paper-fixed-gain.yaml: 30 cows, 5 robots, its path and danger
# zones; runs cut at 20000 s, Method 1 there needs about 12500 s in contact mode), an open
# field (worlds/strombom-field.yaml with a straight path to the goal for the leaders, 3
# robots; 6000 s), and generated maps (what `herdphys map random --seed S` writes: 30 cows,
# 5 robots, 600 m x 400 m, planned paths; 20000 s). More maps: raise `count`.
title: Leading versus driving
set:
  physics: {collisions: true}
  output: {record_every: 50}
worlds:
  - {file: worlds/paper-fixed-gain.yaml, name: paper-members,
     set: {herd: &members {model: {kind: schwager}, robots_as: member},
           time: &paper-time {duration: 20000}}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-threat,
     set: {herd: &threat {model: {kind: schwager}, robots_as: threat}, time: *paper-time}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-mixed-0.5,
     set: {herd: &mixed {model: {kind: schwager}, robots_as: {mixed: {followers: 0.5}}},
           time: *paper-time}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-strombom,
     set: {herd: &strombom {model: {kind: strombom}, robots_as: threat}, time: *paper-time}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-strombom-mixed-0.5,
     set: {herd: &smixed {model: {kind: strombom}, robots_as: {mixed: {followers: 0.5}}},
           time: *paper-time}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-strombom-mixed-1,
     set: {herd: &sfollow {model: {kind: strombom}, robots_as: {mixed: {followers: 1.0}}},
           time: *paper-time}}
  - {file: worlds/strombom-field.yaml, name: field-members,
     set: {herd: *members, robots: &field-robots {count: 3, start: {radius: 3}},
           path: &field-path {waypoints: [[105, 105], [20, 20]], bound: 30}}}
  - {file: worlds/strombom-field.yaml, name: field-threat,
     set: {herd: *threat, robots: *field-robots, path: *field-path}}
  - {file: worlds/strombom-field.yaml, name: field-mixed-0.5,
     set: {herd: *mixed, robots: *field-robots, path: *field-path}}
  - {file: worlds/strombom-field.yaml, name: field-strombom,
     set: {herd: *strombom, robots: *field-robots, path: *field-path}}
  - {file: worlds/strombom-field.yaml, name: field-strombom-mixed-0.5,
     set: {herd: *smixed, robots: *field-robots, path: *field-path}}
  - {file: worlds/strombom-field.yaml, name: field-strombom-mixed-1,
     set: {herd: *sfollow, robots: *field-robots, path: *field-path}}
  - {random: &maps {count: 1, seed: 300}, name: members,
     set: {herd: *members, time: *paper-time}}
  - {random: *maps, name: threat, set: {herd: *threat, time: *paper-time}}
  - {random: *maps, name: mixed-0.5, set: {herd: *mixed, time: *paper-time}}
  - {random: *maps, name: strombom, set: {herd: *strombom, time: *paper-time}}
  - {random: *maps, name: strombom-mixed-0.5, set: {herd: *smixed, time: *paper-time}}
  - {random: *maps, name: strombom-mixed-1, set: {herd: *sfollow, time: *paper-time}}
seeds: 5
baseline: M1
variants:
  M1: {controller: {method: fixed_gain, k_L: 3.0}}
  M1 + layers: {controller: {method: fixed_gain, k_L: 3.0,
                             collision_aware: &layers [unblock, slide, gentle]}}
  M3: {controller: {method: potential_field, k_L: 3.0}}
  M3 + layers: {controller: {method: potential_field, k_L: 3.0, collision_aware: *layers}}
  collect_drive: {controller: {method: collect_drive}}
  lead_herd: {controller: {method: lead_herd}}
  collect_drive, 1 robot: {controller: {method: collect_drive}, robots: {count: 1}}
  lead_herd, 1 robot: {controller: {method: lead_herd}, robots: {count: 1}}
metrics: [reached_goal, time_to_goal, cows_left_behind, robot_cow_strikes,
          robot_cow_strikes_commanded, cow_flight_seconds,
          cow_running_seconds, max_cow_speed, herd_pressure_mean, robot_cow_impulse_max,
          danger_entries]
quick:
  seeds: 2
  duration: 1500
  worlds: [field-members, field-threat, field-strombom, field-strombom-mixed-0.5]
