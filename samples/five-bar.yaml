# Two-DOF five-bar: two motors at the frame, one RRR dyad.
#
#               B
#             /   \           link2 A–B and link3 C–B: the dyad
#            A     C
#            |      \         crank1 O1–A and crank4 O5–C, each driven by its motor
#           O1       O5       frame O1–O5 = 1 m
#
# Two degrees of freedom need two prescribed coordinates: the motion has two `drivers`,
# run together step by step. The decomposition is crank{crank1}, crank{crank4},
# RRR{link2, link3}. The two motors form one actuator set ("m1+m4"), and the analysis
# gives both torques at every step.
#
# A cylinder from G (on the frame) to C can replace motor m4 (not m1: crank4 would have
# two drivers and crank1 none), giving the second set "m1+cyl". Its efforts follow from
# the motors' by virtual power, τ2 = (∂x2/∂x1)^{-T} τ1, and the pair rule predicts that
# only the reactions at O1 and O5 change (the groups holding crank1 and crank4, the
# bodies acted on by either set); A, B and C are invariant.
name: Five-bar (2 DOF)
gravity: [0, -9.81]
points:
  O1: [0, 0]
  O5: [1, 0]
  G: [1.3, 0.9]
  A: [0.1, 0.4]
  B: [0.5, 0.8]
  C: [0.9, 0.45]
links:
  ground: {points: [O1, O5, G]}
  crank1: {points: [O1, A], mass: 1.0}
  link2: {points: [A, B], mass: 1.0}
  link3: {points: [C, B], mass: 1.0}
  crank4: {points: [O5, C], mass: 1.0}
joints:
  O1: {type: revolute, links: [ground, crank1]}
  A: {type: revolute, links: [crank1, link2]}
  B: {type: revolute, links: [link2, link3]}
  C: {type: revolute, links: [link3, crank4]}
  O5: {type: revolute, links: [ground, crank4]}
actuators:
  m1: {type: angle, joint: O1}
  m4: {type: angle, joint: O5}
  cyl: {type: distance, points: [G, C], links: [ground, crank4]}
motion:
  steps: 21
  drivers:
    - {by: m1, from: 75.96 deg, to: 93.15 deg, speed: 1 rad/s}     # opens by 0.3 rad
    - {by: m4, from: 102.53 deg, to: 85.34 deg, speed: -1 rad/s}   # closes by 0.3 rad
analysis: kinetostatic
