# The realistic-robot study as a variants file: the paper's three methods on its map with
# holonomic and unicycle robots, with and without a strip of mud across the path, in both
# modes, paired by seed (docs/robots.md has its numbers over 20 seeds).
#
#   python -m herdphys compare robots --out runs/robots       # or: herdphys robot-study
#
# The unicycles have the schema's default limits and a 2 m x 1.2 m box footprint (a quad
# bike's); the mud (worlds/paper-unicycle-mud.yaml has the same) lies across the path's
# northward leg between D1 and D2 and slows robots to a tenth of their top speed and the herd
# to half its drift. Every variant is paired with the paper's robots on open ground; the
# contrasts pair the unicycle with the holonomic robot on the same ground (what it costs).
title: Realistic robots
set: {robots: {unicycle: {shape: box, length: 2.0, width: 1.2}}}
worlds:
  - {file: worlds/paper-fixed-gain.yaml, name: method1-paper, set: {physics: {collisions: false}}}
  - {file: worlds/paper-fixed-gain.yaml, name: method1-contact, set: {physics: {collisions: true}}}
  - {file: worlds/paper-adaptive-gain.yaml, name: method2-paper,
     set: {physics: {collisions: false}}}
  - {file: worlds/paper-adaptive-gain.yaml, name: method2-contact,
     set: {physics: {collisions: true}}}
  - {file: worlds/paper-potential-field.yaml, name: method3-paper,
     set: {physics: {collisions: false}}}
  - {file: worlds/paper-potential-field.yaml, name: method3-contact,
     set: {physics: {collisions: true}}}
seeds: 20
baseline: holonomic, open
variants:
  holonomic, open: {robots: {dynamics: holonomic}, terrain: []}
  holonomic, mud:
    robots: {dynamics: holonomic}
    terrain: &mud [{name: mud, polygon: [[185, 140], [295, 140], [295, 175], [185, 175]],
                    speed_factor: 0.1, cow_speed_factor: 0.5}]
  unicycle, open: {robots: {dynamics: unicycle}, terrain: []}
  unicycle, mud: {robots: {dynamics: unicycle}, terrain: *mud}
metrics: [time_to_goal, max_path_deviation, fraction_outside_bounds, danger_entries,
          mean_lead_distance, tracking_error_mean, leader_speed_limited_seconds,
          leader_turn_limited_seconds, formation_error_mean, robot_cow_strikes,
          robot_cow_strikes_commanded, leader_blocked_seconds, reached_goal]
quick: {seeds: 3, duration: null}
contrasts:
  - {variant: "unicycle, open", against: "holonomic, open"}
  - {variant: "unicycle, mud", against: "holonomic, mud"}
