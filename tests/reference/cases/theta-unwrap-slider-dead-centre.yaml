# Regression case (tests/reference/check.py): unwrapped angles jump by whole turns.
# A plain slider-crank (crank 0.1 m, rod 0.35 m) drawn 0.01 rad past the inner dead
# centre, driven by the piston (slide), which moves 1 cm per step away from the dead centre.
# The crank turns continuously by +0.518 rad over step 0 -> 1 (P goes from
# (-0.1000, -0.0010) to (-0.0863, -0.0504)), so
#   expected theta(crank): -3.1316 -> -2.6128 -> -2.3939
#   expected theta(rod):    0.0029 ->  0.1446 ->  0.1955
# dyad (exit 0, every step ok):
#   theta(crank): -3.1316 -> 9.9536 -> 10.1724     (+4 pi)
#   theta(rod):    0.0029 -> 6.4278 ->  6.4787     (+2 pi)
# Positions, rates, efforts and reactions are right; only the unwrapped angles are off.
# Likely cause: the RRR's angle is unwrapped against the linear predictor
# theta + (d theta/dx) dx, and near the dead centre d theta/dx is huge (omega = 140 rad/s
# for 0.1 m/s at step 0: the predictor says +14 rad), while the sub-step rule limits only
# the driver's coordinate (5 % of L) and the "correction > half the predicted step" test
# cannot fire when the predictor itself is the wild one. With delta = 0.001 rad the jump
# is +138 rad (22 turns). Same root cause: theta-unwrap-2pi-jump.yaml (random seed 194).
name: slider-crank driven by the piston next to a dead centre
points:
  O: [0, 0]
  P: [-0.09999500004166653, -0.000999983333416633]
  B: [0.250003571431608, 0]
links:
  ground: {points: [O]}
  crank: {points: [O, P], mass: 0.5}
  rod: {points: [P, B], mass: 1.2}
  piston: {points: [B], mass: 0.8}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, rod]}
  B: {type: revolute, links: [rod, piston]}
  guide: {type: prismatic, links: [ground, piston], at: B, axis: [1, 0]}
actuators:
  ram: {type: slide, joint: guide}
  motor: {type: angle, joint: O}
motion: {by: ram, from: 0, to: 0.02, steps: 3, speed: 0.1}
analysis: kinetostatic
