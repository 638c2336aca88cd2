# The paper's herd-prediction calibration (section V.A, Fig. 5): five leaders held still, 30 cows
# placed at random in a 25 m disc 100 m away, the separation between herd centre and leaders
# tracked until the herd is close (~20 m).
#
#   python -m herdphys worlds/calibration.yaml --headless          # one run
#   python -m herdphys calibrate                                   # the fit over n = 1..8
#
# The leaders sit in a 2 m ring (all within a few metres, as "held stationary" together). The
# run stops at `duration`; `herdphys calibrate` overrides robots.count and reads the separation
# from the trajectory.
name: calibration
seed: 0
map: {width: 400, height: 400}
time: {dt: 1.0, duration: 12000}
physics: {collisions: false}
herd:
  count: 30
  start: {center: [100, 200], radius: 25}
robots:
  count: 5
  start: {center: [200, 200], radius: 2}
  formation: rigid
controller: {method: hold}
output: {record_every: 10}
