# Four-bar driven at the coupler (the paper's Fig. 3).
#
#            E (coupler point, 0.6, 0.8)        G (ground, 0.1, 1.0)
#           / \                                 the linear actuator `push` runs G → E
#          P---Q       coupler {P, Q, E}: a triangular plate
#         /     \
#        O       R     crank OP, rocker RQ, ground O–R = 1 m
#
# The same motion of the coupler PQ is produced two ways: an angular actuator that sets
# the coupler's orientation (`tilt`, like the paper's φ2) or a linear actuator from a
# ground point G to a coupler point E (`push`, the paper's ρ2). Now the driven body is the
# coupler, which is held by the whole chain: every joint conditions its motion, so the
# decomposition predicts that every reaction — including R, the paper's F_v example — may
# depend on the actuator. The report confirms it: R differs (compare Fig. 2,
# samples/fourbar.yaml, where R was the same for both actuators).
name: Four-bar driven at the coupler (paper Fig. 3)
gravity: [0, -9.81]
points:
  O: [0, 0]
  P: [0.2, 0.3]      # |OP| = 0.36 m
  Q: [0.9, 0.55]     # |PQ| = 0.74 m
  R: [1.0, 0]        # |RQ| = 0.56 m
  E: [0.6, 0.8]      # the coupler point where the linear actuator pushes
  G: [0.1, 1.0]      # the actuator's ground pivot
links:
  ground: {points: [O, R, G]}
  crank: {points: [O, P], mass: 1.0}
  coupler: {points: [P, Q, E], mass: 2.0}   # a uniform triangular plate
  rocker: {points: [R, Q], mass: 1.5}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  tilt: {type: orientation, link: coupler}                 # the coupler's angle P→Q
  push: {type: distance, points: [G, E], links: [ground, coupler]}
motion:
  by: tilt
  from: 10 deg       # drawn: 19.65°
  to: 30 deg
  steps: 21
  speed: 1 rad/s
analysis: kinetostatic
loads:
  - {type: force, link: rocker, at: Q, value: [0, -50]}
