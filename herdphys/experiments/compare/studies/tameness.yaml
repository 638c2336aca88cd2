# Leading versus driving from tame to wild, as a variants file: the paper's leading methods
# (Method 1 and Method 3, with and without the collision-aware layers), leading when a cow
# follows (lead_herd, Strömbom 2026), driving from behind (collect_drive, Strömbom 2014) and
# working the flight zones (stockman), on cattle from tame to wild, in contact mode
# (docs/cattle.md says what has been run of it).
#
#   python -m herdphys compare tameness --out runs/tameness
#   python -m herdphys compare tameness --out runs/tameness-quick --quick
#
# The herds (the entry's name says which): the Schwager herd taking the robots as members
# (tame: no flight zone, the paper's socially integrated robots), and the same cows with
# flight zones of 2, 5, 10 and 20 m (Grandin: 1.5 to 7.6 m for feedlot cattle, 30 m and more
# on range), each cow's own radius drawn with a standard deviation of a quarter of the zone's,
# with the point of balance and its default blind spot (docs/herd-models.md). A world entry is
# one map under one herd; the variants change only the controller, so every run has a twin
# of the baseline, Method 1, on the same map, herd and seed.
#
# The maps: the paper's (worlds/paper-fixed-gain.yaml: 30 cows, 5 robots, its path and danger
# zones) and generated maps (what `herdphys map random --seed S` writes: 30 cows, 5 robots,
# 600 m x 400 m, planned paths), each run cut at 20000 s. More maps: raise `count`.
title: Tameness
set:
  physics: {collisions: true}
  output: {record_every: 50}
  time: {duration: 20000}
worlds:
  - {file: worlds/paper-fixed-gain.yaml, name: paper-tame,
     set: {herd: &tame {model: {kind: schwager}, robots_as: member}}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-zone-2,
     set: {herd: &zone2 {model: {kind: schwager},
                         robots_as: {threat: {radius: 2.0, radius_sd: 0.5, balance: true}}}}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-zone-5,
     set: {herd: &zone5 {model: {kind: schwager},
                         robots_as: {threat: {radius: 5.0, radius_sd: 1.25, balance: true}}}}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-zone-10,
     set: {herd: &zone10 {model: {kind: schwager},
                          robots_as: {threat: {radius: 10.0, radius_sd: 2.5, balance: true}}}}}
  - {file: worlds/paper-fixed-gain.yaml, name: paper-zone-20,
     set: {herd: &zone20 {model: {kind: schwager},
                          robots_as: {threat: {radius: 20.0, radius_sd: 5.0, balance: true}}}}}
  - {random: &maps {count: 1, seed: 300}, name: tame, set: {herd: *tame}}
  - {random: *maps, name: zone-2, set: {herd: *zone2}}
  - {random: *maps, name: zone-5, set: {herd: *zone5}}
  - {random: *maps, name: zone-10, set: {herd: *zone10}}
  - {random: *maps, name: zone-20, set: {herd: *zone20}}
seeds: 10
baseline: M1
variants:
  M1: {controller: {method: fixed_gain, k_L: 3.0}}
  M1 + layers: {controller: {method: fixed_gain, k_L: 3.0,
                             collision_aware: &layers [unblock, slide, gentle]}}
  M3: {controller: {method: potential_field, k_L: 3.0}}
  M3 + layers: {controller: {method: potential_field, k_L: 3.0, collision_aware: *layers}}
  lead_herd: {controller: {method: lead_herd}}
  collect_drive: {controller: {method: collect_drive}}
  stockman: {controller: {method: stockman}}
metrics: [reached_goal, time_to_goal, cows_left_behind, cows_apart_at_end, robot_cow_strikes,
          cow_flight_seconds, cow_deep_flight_seconds, blind_spot_seconds, cow_running_seconds,
          herd_pressure_mean]
quick:
  seeds: 2
  duration: null
  worlds: [paper-tame, paper-zone-10]
