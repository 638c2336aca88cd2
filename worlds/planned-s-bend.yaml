# A field the paper's map was not made for, with no path drawn by hand: three danger regions and
# a path the planner finds around them, an S bend (docs/planning.md).
#
#   python -m herdphys plan worlds/planned-s-bend.yaml --out plan.png    # see the path
#   python -m herdphys worlds/planned-s-bend.yaml --headless
#   python -m herdphys worlds/planned-s-bend.yaml --headless --set physics.collisions=true
#   python -m herdphys worlds/planned-s-bend.yaml --headless --set "controller={method: adaptive_gain}"
#
# Layout (600 m x 400 m, x east, y north), chosen so that the only way through is an S:
#
# - A = (80, 80), bottom left; B = (520, 320), top right, each 80 m from the nearest edges (a
#   planned path keeps its clearance from the map's edge too, so its ends must). The straight
#   line from A to B crosses both spurs below, so a path is needed.
# - D1, a tapering spur up from the south edge to y = 185, and D2, its mirror down from the north
#   edge to y = 215, 150 m further east: the path must climb over D1 and then drop under D2,
#   a left turn, a right turn, a left turn. Each spur's tip is what the herd would cut toward.
# - D3, a disc off the outside of the last turn toward B, where a herd that swings wide ends up.
# - bound d = 30 m. The planner keeps the default clearance, the bound plus 1.5 times the herd's
#   expected radius (29.4 m for 30 cows, herdphys.model.spread), 74.1 m, from every region and
#   from the map's edge; the gap between the tips, measured along the path's descent, is about
#   twice that. Turns follow the inflated tips' arcs, radius about 74 m.
# - Five robots start 30 m ahead of A along the first leg, as in the paper's map.
#
# With the seed below, Methods 1 (k_L = 3) and 2 lead the herd to B with no cow entering a region
# or leaving the map in both modes (closest cow 14 to 21 m from a region, largest deviation of
# the herd centre 25 to 26 m of d = 30 m). Method 3 follows its field, not the path: in contact
# mode it walks a fifth of its cow samples off the map, and in paper mode it stalls short of B.
name: planned-s-bend
seed: 0
map: {width: 600, height: 400}
time: {dt: 1.0, duration: 40000}
physics:
  collisions: false    # the paper's point-mass model; true makes cows, robots and fences bodies
herd:
  count: 30
  start: {center: [80, 80], radius: 20}
robots:
  count: 5
  start: {center: [88, 109], radius: 3}
  formation: rigid
path:
  plan: {method: visibility}   # clearance, turn radius: the defaults (see docs/planning.md)
  bound: 30
danger:
  - {name: D1, polygon: [[165, 0], [235, 0], [215, 185], [185, 185]]}
  - {name: D2, polygon: [[345, 400], [415, 400], [395, 215], [365, 215]]}
  - {name: D3, circle: {center: [545, 110], radius: 25}}
goal: {center: [520, 320], radius: 20}
controller: {method: fixed_gain, k_L: 3.0}
output: {record_every: 10}
