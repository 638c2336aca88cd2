# The paper's scenario (section III, Fig. 2) led by Method 1, the fixed-gain controller (section IV).
#
#   python -m herdphys worlds/paper-fixed-gain.yaml --headless
#   python -m herdphys worlds/paper-fixed-gain.yaml --headless --set physics.collisions=true
#
# The paper's Fig. 2 is not in its text, so the layout follows its description: a 600 m x 400 m
# area, the herd of 30 cows at A, the goal B, four danger regions known beforehand, and a path
# from A to B that threads between them with turns sharp enough that a high gain makes the herd
# cut the corners (Fig. 4). Coordinates are metres, x east, y north.
#
# - A = (50, 50), bottom left; B = (550, 340), top right. The herd starts in a 25 m disc about A,
#   the paper's start spread (the same disc as its calibration, Fig. 5).
# - The path runs east, turns 90 degrees north, 90 degrees east, then 40 degrees north-east to B:
#   a left, a right and a gentle turn, so the herd strays to both sides.
# - The danger regions sit where a herd that leaves the path ends up: D1 and D2 inside the two
#   right-angle corners (where corner cutting goes), D3 inside the last turn, D4 off its outside.
#   Each is about 58 m (the bound plus a herd's half-width) from the path, so a herd kept within
#   the bounds keeps its cows out of them; the straight line from A to B crosses D1, which is
#   why a path (or, in Method 3, a field) is needed at all.
# - bound d = 48 m. The paper gives no value. It was chosen so that, as in Fig. 4's caption,
#   k_L <= 5 keeps the herd centre within the bounds and larger gains let it out at the turns
#   (the agreement with the caption is therefore by construction, not a finding). Over 20
#   seeds (`herdphys paper`, docs/paper.md) the split lands one gain step higher: the worst
#   seed's largest deviation is 42 m at k_L = 5, 46 m at 6, and 51 m at 7, where 3 of 20
#   seeds leave the bounds.
# - Five robots start 30 m ahead of A, in a 3 m ring about the leader. The formation is `rigid`:
#   with the paper's follower rule (`formation: paper`) the followers, capped at theta1 =
#   0.0225 m/s, fall behind a herd that walks at about 0.05 m/s (see the README).
name: paper-fixed-gain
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
path:
  waypoints: [[50, 50], [240, 50], [240, 240], [430, 240], [550, 340]]
  bound: 48
danger:
  - {name: D1, circle: {center: [152, 138], radius: 30}}
  - {name: D2, circle: {center: [328, 152], radius: 30}}
  - {name: D3, circle: {center: [395, 330], radius: 32}}
  - {name: D4, circle: {center: [555, 200], radius: 35}}
goal: {center: [550, 340], radius: 20}
controller:
  method: fixed_gain
  k_L: 3.0
output:
  record_every: 10
