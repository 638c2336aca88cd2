# Method 3 from a second start (the paper's Fig. 13 shows two): the herd starts on the west
# edge at A' = (50, 280), in the map's upper left, instead of A = (50, 50).
#
#   python -m herdphys worlds/paper-potential-field-west.yaml --headless
#   python -m herdphys worlds/paper-potential-field-west.yaml --headless \
#       --set physics.collisions=true
#
# Why here: the straight line from A' to B = (550, 340) passes 8.5 m south of D3's centre,
# through the region, so the field must turn the herd away from it. From a start farther north
# the line passes north of D3's centre and the field pushes the herd round D3's north side, off
# the top of the map; from y = 300 the line passes almost through D3's centre, where the push is
# nearly straight back (a near-balance that only the noise breaks).
# Everything else is worlds/paper-potential-field.yaml's (same map, regions, field and gain). A
# path is not needed by Method 3 and none would run near this start, so there is none: the path
# metrics of this world are empty.
name: paper-potential-field-west
seed: 0
map: {width: 600, height: 400}
time:
  dt: 1.0              # s; the herd data behind the model's parameters was logged at 1 s
  duration: 40000      # s; a run ends earlier when the herd centre reaches B
physics:
  collisions: false    # the paper's point-mass model; true makes cows, robots, fences bodies
herd:
  count: 30
  start: {center: [50, 280], radius: 25}
  radius: 0.75
  mass: 1.0
  model: {damping: 0.9294, theta1: 0.0225, theta2: 0.0732, noise_var: 0.0122}
robots:
  count: 5
  start: {center: [80, 280], radius: 3}
  radius: 0.5
  formation: rigid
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
