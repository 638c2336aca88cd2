# The paper's scenario (section III, Fig. 2) led by Method 3, potential-field navigation
# (section VI): the danger regions repel the herd centre, the goal B attracts it, and the
# leader keeps ahead of the herd along the unit direction of the total force (Figs. 11-13).
#
#   python -m herdphys worlds/paper-potential-field.yaml --headless
#   python -m herdphys worlds/paper-potential-field.yaml --headless --set physics.collisions=true
#   python -m herdphys worlds/paper-potential-field-west.yaml --headless   # Fig. 13's 2nd start
#
# The map is worlds/paper-fixed-gain.yaml's, coordinate for coordinate (see its comments). The
# straight line from A to B crosses D1, so the field has to steer the herd round it.
#
# Field choices (the paper gives no values; see docs/methods.md for the sweep behind them):
# - influence: each region repels out to its radius + 60 m, measured from its centre (the paper's
#   r_i). The herd is wide (cows straggle up to ~30 m from its centre), so the centre must keep
#   well clear for no cow to wander in; with the region's own radius as r_i the field would be
#   zero everywhere outside the region.
# - k_obst = 3e6 with k_goal = 1 and the conical goal field: the repulsion of a 30 m region
#   balances the goal's pull 47 m outside its edge.
# - attraction: conical and repulsion: cutoff are the defaults (see herdphys/fields.py); with
#   repulsion: as_written every region attracts beyond its radius and the herd stalls short of B.
name: paper-potential-field
seed: 0
map: {width: 600, height: 400}
time:
  dt: 1.0              # s; the herd data behind the model's parameters was logged at 1 s
  duration: 40000      # s; a run ends earlier when the herd centre reaches B
physics:
  collisions: false    # the paper's point-mass model; true makes cows, robots, fences bodies
herd:
  count: 30
  start: {center: [50, 50], radius: 25}
  radius: 0.75
  mass: 1.0
  model: {damping: 0.9294, theta1: 0.0225, theta2: 0.0732, noise_var: 0.0122}
robots:
  count: 5
  start: {center: [80, 50], radius: 3}
  radius: 0.5
  formation: rigid
path:                  # not used by Method 3: kept so the bound metrics compare with Methods 1, 2
  waypoints: [[50, 50], [240, 50], [240, 240], [430, 240], [550, 340]]
  bound: 48
danger:
  - {name: D1, circle: {center: [152, 138], radius: 30}, influence: 90}
  - {name: D2, circle: {center: [328, 152], radius: 30}, influence: 90}
  - {name: D3, circle: {center: [395, 330], radius: 32}, influence: 92}
  - {name: D4, circle: {center: [555, 200], radius: 35}, influence: 95}
goal: {center: [550, 340], radius: 20}
controller:
  method: potential_field
  k_L: 3.0
  k_goal: 1.0
  k_obst: 3.0e+6
  attraction: conical
  repulsion: cutoff
  edge: false          # the paper's field: regions and goal only, no band along the map's edge
output:
  record_every: 10
