# The paper's scenario (worlds/paper-fixed-gain.yaml, Method 1) with realistic robots: unicycles
# with a heading, a top speed, a turn rate and acceleration limits, 2 m x 1.2 m boxes in contact
# mode (a quad bike's footprint), and a strip of mud across the path's northward leg that slows
# them to a tenth of their top speed and the cows to half their drift (docs/robots.md).
#
#   python -m herdphys worlds/paper-unicycle-mud.yaml --headless
#   python -m herdphys worlds/paper-unicycle-mud.yaml --headless --set physics.collisions=true
#   python -m herdphys robot-study --out runs/robots      # all three methods, with and without
#
# - The mud lies between D1 and D2, where the path turns north (x = 240) and Method 3's herd
#   passes too: 110 m wide, 35 m deep, so a herd kept within the bounds (d = 48 m) cannot go
#   round it.
# - The robots start facing east, along the path's first leg. They drive forward only
#   (max_reverse_speed 0) and turn on the spot toward a command behind them.
name: paper-unicycle-mud
seed: 0
map: {width: 600, height: 400}
time:
  dt: 1.0
  duration: 40000
physics:
  collisions: false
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
  dynamics: unicycle
  unicycle:
    max_speed: 2.0         # m/s
    max_turn_rate: 0.5     # rad/s
    max_accel: 0.5         # m/s^2
    max_turn_accel: 0.5    # rad/s^2
    shape: box
    length: 2.0
    width: 1.2
    heading: 0.0
path:
  waypoints: [[50, 50], [240, 50], [240, 240], [430, 240], [550, 340]]
  bound: 48
danger:
  - {name: D1, circle: {center: [152, 138], radius: 30}}
  - {name: D2, circle: {center: [328, 152], radius: 30}}
  - {name: D3, circle: {center: [395, 330], radius: 32}}
  - {name: D4, circle: {center: [555, 200], radius: 35}}
terrain:
  - name: mud
    polygon: [[185, 140], [295, 140], [295, 175], [185, 175]]
    speed_factor: 0.1
    cow_speed_factor: 0.5
goal: {center: [550, 340], radius: 20}
controller:
  method: fixed_gain
  k_L: 3.0
output:
  record_every: 10
