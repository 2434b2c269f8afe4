# Folding shelf (the paper's Fig. 7–8): the hand's force on the shelf, with its dead point.
#
#                      I  (0.9, 0.9) instantaneous centre of the shelf at the dead point
#                    . |
#                  .   |  (the extension of OQ and of O'R meet at I, right above P)
#                .     |
#   Q ========= R === P          shelf QP: 0.6 m, horizontal at the dead point
#    \         /                 R is 0.4 m from Q
#     \ OQ    / O'R
#      O     O'                  wall brackets: O (0, 0), O' (0.6, 0)
#
# A four-bar O–Q–R–O' with the shelf as its coupler. A user opens the shelf by pushing at
# its free end P, perpendicular to the shelf: a `force` actuator `normal_to: [Q, P]`.
# Most programs cannot drive a mechanism by such a force, so the motion is prescribed by
# the angle of the bracket OQ (`motor`) and the hand's force follows by virtual power
# (paper eq. 8: F·v(P)⊥QP = T·ω).
#
# Dead point. The hand's force does no work when P moves along the shelf, i.e. when the
# shelf's instantaneous centre I (where OQ and O'R extended meet, by Aronhold–Kennedy)
# lies on the perpendicular to QP through P. The geometry is chosen so that this happens
# with OQ at 45°: then I = (0.9, 0.9) is straight above P = (0.9, 0.3) (sketch above). The sweep crosses 45° with a step on
# it: the report marks that step as a dead point (no effort can hold the shelf there)
# and `dyad report` exits with status 1. On either side the force changes sign and grows
# without bound: the discontinuity of the paper's Fig. 8. (This shelf has a second dead
# point near OQ = 30.7°, just before the sweep starts: that is why the force is large at
# 34° too.)
#
# Only the shelf has mass (a uniform 2 kg bar Q–P, centre at its middle); the brackets are
# massless, as in the paper. Quasi-static: `analysis: static`.
#
# Try: move P to [1.0, 0.3] (a longer shelf). The dead point disappears from the sweep,
# because the perpendicular through P no longer passes through I at 45°.
name: Folding shelf, hand force at P (paper Fig. 7–8)
gravity: [0, -9.81]
points:
  O: [0, 0]          # lower bracket pivot on the wall
  O': [0.6, 0]       # second bracket pivot
  # Drawn at OQ = 35° (a model is not accepted drawn exactly at a dead point). These are
  # the positions at 35° of the shelf whose dead position (OQ at 45°) is
  # Q (0.3, 0.3), R (0.7, 0.3), P (0.9, 0.3): |OQ| = 0.4243, |O'R| = 0.3162, |QR| = 0.4,
  # |QP| = 0.6 m. Twelve digits keep the dead point on the 45° step.
  Q: [0.347536779204, 0.243347872604]   # shelf–bracket pin
  R: [0.745797214723, 0.280612138332]   # shelf–bracket pin
  P: [0.944927432482, 0.299244271196]   # the free end of the shelf, where the hand pushes
links:
  ground: {points: [O, O']}
  OQ: {points: [O, Q]}                  # massless bracket
  OR: {points: [O', R]}                 # massless bracket
  shelf: {points: [Q, R, P], mass: 2 kg}  # collinear points: a uniform bar Q–P
joints:
  O: {type: revolute, links: [ground, OQ]}
  O': {type: revolute, links: [ground, OR]}
  Q: {type: revolute, links: [OQ, shelf]}
  R: {type: revolute, links: [OR, shelf]}
actuators:
  motor: {type: angle, joint: O}                          # replacement actuator (simulation)
  hand: {type: force, link: shelf, at: P, normal_to: [Q, P]}  # the real one: a push ⊥ QP at P
motion:
  by: motor
  from: 34 deg
  to: 60 deg
  steps: 27          # 1° apart; step 11 is 45°, the dead point of the hand
analysis: static
