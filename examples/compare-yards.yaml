# Which shipped controller fills the yard worlds' pens best? Each variant is a herd and a
# controller (with or without the collision-aware layers), run on both yard worlds in contact
# mode, paired by seed; the table is in docs/collision-aware.md ("Yard worlds").
#
#   python -m herdphys compare examples/compare-yards.yaml --out runs/yards --seeds 3
#
# The Schwager herd (the paper's: robots are herd members) is led by Methods 1-3 and
# lead_herd; Strömbom's sheep (they flee the robots) are driven by collect_drive or led and
# driven by lead_herd in a half-follower herd. Every variant gives its herd, robots and
# controller whole, so it means the same on either world whatever the world file says.
title: Yard worlds
worlds: [worlds/yard-pen.yaml, worlds/yard-race.yaml]
set: {physics: {collisions: true}}
seeds: 3
baseline: m1
variants:
  m1: {herd: {model: {kind: schwager}}, robots: {count: 5, start: {radius: 3}, formation: rigid},
       controller: {method: fixed_gain, k_L: 3.0, collision_aware: []}}
  m1 + layers: {herd: {model: {kind: schwager}}, robots: {count: 5, start: {radius: 3}, formation: rigid},
                controller: {method: fixed_gain, k_L: 3.0, collision_aware: [unblock, slide, gentle]}}
  m1 + layers, planned path: {herd: {model: {kind: schwager}}, robots: {count: 5, start: {radius: 3}, formation: rigid},
                              path: {waypoints: [], plan: {clearance: 5, fence_clearance: 1.5}, bound: 30},
                              controller: {method: fixed_gain, k_L: 3.0, collision_aware: [unblock, slide, gentle]}}
  m2 + layers: {herd: {model: {kind: schwager}}, robots: {count: 5, start: {radius: 3}, formation: rigid},
                controller: {method: adaptive_gain, alpha: 10.0, collision_aware: [unblock, slide, gentle]}}
  m2: {herd: {model: {kind: schwager}}, robots: {count: 5, start: {radius: 3}, formation: rigid},
       controller: {method: adaptive_gain, alpha: 10.0, collision_aware: []}}
  m3: {herd: {model: {kind: schwager}}, robots: {count: 5, start: {radius: 3}, formation: rigid},
       controller: {method: potential_field, k_L: 3.0, collision_aware: []}}
  lead_herd: {herd: {model: {kind: schwager}}, robots: {count: 5, start: {radius: 3}, formation: rigid},
              controller: {method: lead_herd, collision_aware: [unblock, slide, gentle]}}
  m3 + layers: {herd: {model: {kind: schwager}}, robots: {count: 5, start: {radius: 3}, formation: rigid},
                controller: {method: potential_field, k_L: 3.0, collision_aware: [unblock, slide, gentle]}}
  collect_drive: {herd: {model: {kind: strombom}}, robots: {count: 1, start: {radius: 0}},
                  controller: {method: collect_drive, collision_aware: []}}
  collect_drive + layers: {herd: {model: {kind: strombom}}, robots: {count: 1, start: {radius: 0}},
                           controller: {method: collect_drive, collision_aware: [unblock, slide, gentle]}}
  lead_herd, half followers: {herd: {model: {kind: strombom}, robots_as: {mixed: {followers: 0.5}}},
                              robots: {count: 1, start: {radius: 0}},
                              controller: {method: lead_herd, collision_aware: [unblock, slide, gentle]}}
metrics: [cows_in_goal, robot_cow_strikes, reached_goal, time_to_goal, robot_cow_contacts,
          cow_fence_seconds, leader_blocked_seconds]
