# An S bend whose lower stroke would run along the map's south edge: the planner keeps the
# danger clearance from the edge too, so the path goes the long way round (docs/planning.md).
#
#   python -m herdphys plan worlds/planned-s-edge.yaml --out plan.png    # see the path
#   python -m herdphys worlds/planned-s-edge.yaml --headless
#   python tools/studies/bench_edges.py --worlds worlds/planned-s-edge.yaml --maps 0 --seeds 20
#
# Layout (600 m x 400 m, x east, y north):
#
# - A = (90, 100), B = (510, 85): both more than the clearance (74 m in paper mode, 75 m in
#   contact mode) from every edge, as a planned path's ends must be.
# - D1, a tapering spur up from the south edge to y = 185: the path climbs over it.
# - D2, a block standing free between y = 80 and y = 245. The short way to B (732 m) runs under
#   it, between its foot and the south edge, 6 m from the edge: a herd led there within its
#   bound has cows off the map. Keeping 74 m from the edge closes that 80 m gap, and the path
#   (754 m) goes over D2 and down its east side instead, an S of two turns.
# - D3, a disc by the north edge that narrows the way over D2 to what the clearance needs.
# - bound d = 30 m; clearance and turn radius the defaults.
name: planned-s-edge
seed: 0
map: {width: 600, height: 400}
time: {dt: 1.0, duration: 40000}
physics:
  collisions: false    # the paper's point-mass model; true makes cows and robots bodies
herd:
  count: 30
  start: {center: [90, 100], radius: 20}
robots:
  count: 5
  start: {center: [97, 129], radius: 3}
  formation: rigid
path:
  plan: {method: visibility}   # clearance, turn radius: the defaults (see docs/planning.md)
  bound: 30
danger:
  - {name: D1, polygon: [[165, 0], [235, 0], [215, 185], [185, 185]]}
  - {name: D2, polygon: [[375, 245], [445, 245], [425, 80], [395, 80]]}
  - {name: D3, circle: {center: [240, 360], radius: 20}}
goal: {center: [510, 85], radius: 20}
controller: {method: fixed_gain, k_L: 3.0}
output: {record_every: 10}
