# The crowd study's layers one part at a time (docs/collision-aware.md, "Crowds"): gentle's
# switches, unblock's keep_ahead and each layer alone, against all three, on the worlds of
# `compare crowds` where cows press in, contact mode, 3 seeds paired by seed. Two rows are
# measurements, not variants to use: gentle on the followers only (the leader left to the
# method), and no layers with the drive capped at the strike speed (robots that can never
# drive at a cow faster than metrics.strike_speed).
#
#   python -m herdphys compare examples/compare-crowd-parts.yaml --out runs/crowd-parts --workers 2
title: The layers in crowds, one part at a time
set: {physics: {collisions: true}, output: {record_every: 50}}
worlds:
  - {file: worlds/paper-fixed-gain.yaml, name: paper-followers-m1,
     set: {herd: {model: {kind: strombom}, robots_as: {mixed: {followers: 1.0}}},
           time: {duration: 20000}, controller: {method: fixed_gain, k_L: 3.0}}}
  - {file: worlds/crossing.yaml, name: crossing-lead-herd,
     set: {herd: {model: {kind: strombom}, robots_as: {mixed: {followers: 0.5}}},
           robots: {count: 1}, controller: {method: lead_herd}}}
  - {file: worlds/crossing.yaml, name: crossing-m3,
     set: {controller: {method: potential_field, k_L: 3.0}}}
seeds: 3
baseline: all three
variants:
  all three: {controller: {collision_aware: [unblock, slide, gentle]}}
  gentle: {controller: {collision_aware: [gentle]}}
  unblock: {controller: {collision_aware: [unblock]}}
  gentle, plain projection: {controller: {collision_aware: [{name: gentle, sideways: 1.0}]}}
  gentle, no press: {controller: {collision_aware: [{name: gentle, press: false}]}}
  gentle, receding: {controller: {collision_aware: [{name: gentle, receding: true}]}}
  all three, receding:
    controller: {collision_aware: [unblock, slide, {name: gentle, receding: true}]}
  all three, touch speed 0.3:
    controller: {collision_aware: [unblock, slide, {name: gentle, touch_speed: 0.3}]}
  all three, gentle on followers:
    controller: {collision_aware: [unblock, slide, {name: gentle, applies_to: followers}]}
  none, drive capped at 0.3 m/s: {robots: {drive: {max_speed: 0.3}}}
  all three, no keep ahead:
    controller: {collision_aware: [{name: unblock, keep_ahead: 0}, slide, gentle]}
metrics: [reached_goal, time_to_goal, robot_cow_strikes, robot_cow_strikes_commanded,
          leader_blocked_seconds]
