# Regression case (tests/reference/check.py): angles continuous through a dead centre in the driver unit revoluteDistance{crank}
# (revolute + distance). The crank is drawn 0.01 rad before the cylinder G-P reaches its
# longest stroke (theta = pi); the cylinder shortens 1 cm per step, so the crank turns back
# continuously: expected theta(crank) 3.1316 -> 2.7754 -> 2.6225.
# dyad: 3.1316 -> -3.5078 -> -3.6607 (-2 pi); the RRR after it also jumps
# (rod +2 pi, rocker -2 pi). Positions, rates and forces are right.
name: crank driven by a cylinder next to its longest stroke
points:
  O: [0, 0]
  P: [-0.19999000008333306, 0.001999966666833315]
  G: [0.6, 0]
  Q: [-0.3, 0.4]
  C: [-0.35, 0.25]
links:
  ground: {points: [O, G, Q]}
  crank: {points: [O, P], mass: 1}
  rod: {points: [P, C], mass: 1}
  rocker: {points: [Q, C], mass: 1}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, rod]}
  C: {type: revolute, links: [rod, rocker]}
  Q: {type: revolute, links: [ground, rocker]}
actuators:
  cyl: {type: distance, points: [G, P]}
  motor: {type: angle, joint: O}
motion: {by: cyl, from: 0.7999925000273438, to: 0.7799925000273438, steps: 3, speed: 0.1}
analysis: kinetostatic
