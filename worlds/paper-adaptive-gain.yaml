# The paper's scenario (section III, Fig. 2) led by Method 2, the adaptive-gain controller
# (section V): the leader's gain is alpha * s_min / d, s_min the margin between the herd's
# predicted trajectory and the bounds, so it scouts far ahead on the straights and slows at the
# turns until the herd has come round (the paper's Fig. 10).
#
#   python -m herdphys worlds/paper-adaptive-gain.yaml --headless
#   python -m herdphys worlds/paper-adaptive-gain.yaml --headless --set physics.collisions=true
#   python -m herdphys worlds/paper-adaptive-gain.yaml --headless \
#       --set controller.prediction=runs/calibration/calibration.json   # a recalibrated v_n
#
# The map is worlds/paper-fixed-gain.yaml's, coordinate for coordinate (see its comments for the
# layout), so the two methods compare on the same ground: compare this world with
# paper-fixed-gain.yaml at --set controller.k_L=10, which lets the herd out at the turns.
# alpha = 10 is that gain; `horizon: auto` follows the predicted herd for d / v_n seconds
# (966 s here), and `prediction` is the paper's fit v_n = 0.0102 n - 0.0013 (n = 5 robots).
name: paper-adaptive-gain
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
  method: adaptive_gain
  alpha: 10.0
  horizon: auto        # d / v_n = 966 s here
  prediction: {slope: 0.0102, intercept: -0.0013}
output:
  record_every: 10
