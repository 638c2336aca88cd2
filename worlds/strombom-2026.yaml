# Strömbom, Hoitt and Cloud 2026's field (arXiv 2602.16750; its MATLAB, danielstrombom/Lead-Herd,
# Fig1AB.m and ISLMaster2020aNP.m): 46 point agents, one robot, the target at the field's
# corner. Their field's origin is the target; here it is shifted by (50, 50) so every body stays
# in the map: the target is (50, 50), the robot starts at (51, 52), and the agents start uniform
# in the square [116.7, 150] x [116.7, 150] (their upper third of L = 100; this file draws them
# in the disc inside that square instead; tools/studies/strombom_2026.py draws the square). An agent is
# delivered within 15 of the target. One step is 1 s; agents move delta = 1 a step.
#
#   python -m herdphys worlds/strombom-2026.yaml --headless
#   python tools/studies/strombom_2026.py                     # the paper's figure 1, side by side
#
# The herd is the code's: n = NN = 45 nearest, detection distance rr = 30, no noise and no
# grazing (an agent with no robot within 30 stands), evader heading 0.5 H + 2 R_a + 1 R_s +
# 1.5 C, follower heading 0.5 H + 2 R_a - 1 R_s (docs/herd-models.md). The robot's lengths
# scale with the code's agent radius ro = 1 (f(N) = N^(2/3), collect 1 behind, drive sqrt(N)
# behind, stop within 3 of an agent and within f(N) of the herd centre, lead when an agent is
# within 1), and it has no noise. Their code moves the robot and then the agents, which react
# to where it went: time.order: robots_first (docs/worlds.md).
name: strombom-2026
seed: 0
map: {width: 250, height: 250}
time: {dt: 1.0, duration: 6000, order: robots_first}
physics: {collisions: false}
herd:
  count: 46
  start: {center: [133.3, 133.3], radius: 16.6}
  model: {kind: strombom, n: 45, r_s: 30.0, c: 1.5, e: 0.0, graze_probability: 0.0}
  robots_as: {mixed: {followers: 0.5}}
robots:
  count: 1
  start: {center: [51, 52], radius: 0}
goal: {center: [50, 50], radius: 15}
controller: {method: lead_herd, interaction_distance: 1.0, noise: 0.0, follow_motion: false}
output: {record_every: 10}
