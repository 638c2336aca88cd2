# A small world to learn herding on in minutes: the paper's herd (30 cows, its model and start
# spread) and five robots, on a 230 m x 150 m field with a path of about 200 m that bends
# north-east past one danger region, to a goal. The paper's map (worlds/paper-fixed-gain.yaml)
# needs about 11 000 s of herding with Method 1; this one about a quarter of that, so that a
# learning controller sees many whole episodes in a short training run (examples/train_ppo.py,
# docs/rl.md).
#
#   python -m herdphys worlds/rl-bend.yaml --headless        # Method 1, the baseline
name: rl-bend
seed: 0
map: {width: 230, height: 150}
time: {dt: 1.0, duration: 8000}
physics: {collisions: false}
herd:
  count: 30
  start: {center: [30, 40], radius: 25}
robots:
  count: 5
  start: {center: [60, 40], radius: 3}
  formation: rigid
path:
  waypoints: [[30, 40], [120, 40], [200, 115]]
  bound: 30
danger:
  - {name: D1, circle: {center: [165, 32], radius: 15}}
goal: {center: [200, 115], radius: 15}
controller: {method: fixed_gain, k_L: 3.0}
output: {record_every: 10}
