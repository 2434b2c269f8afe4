# Ping-pong table wing (the paper's Fig. 4–6): quasi-static closing, a Stephenson III
# with a pin-in-slot guide.
#
#        O ---- T                          legs: legTO (O–T) and legST (S–T)
#                \
#        R    S   \                        wing {Q, P, R, S}: the table top, a plate,
#       /  \__ \___\___ P                  5 kg, the hand pushes at its edge P
#      /     Q ~~~~ the pin Q runs in a slot of the frame (direction (1, 0.2))
#     O'                                   bar O'–R: the wing's hinge arm
#
# The paper wants the force of a person closing the wing, pushing at P perpendicularly to
# the wing (`hand`: force at P normal to QP). Its simulation program had no such actuator,
# so it drove the wing's angle (`tilt`: orientation of the wing) and converted the torque
# to the hand's force by virtual power (eq. 8). dyad does both: `tilt` prescribes the
# motion, and the hand's effort is solved directly.
#
# Which reactions change with the actuator? The wing's motion is set by the bar O'R, the
# pin R and the guide Q alone: these condition it. The legs S–T–O are an RRR dyad added
# afterwards: their joints S, T, O carry the same force whichever actuator closes the
# wing. The guide's normal force (Fig. 6) does depend on it: compare
# `tilt.Q.fn [N]` and `hand.Q.fn [N]` in `dyad analyze --csv`.
name: Ping-pong table wing (paper Fig. 4-6)
gravity: [0, -9.81]
points:
  O': [0, 0]         # frame pivot of the hinge arm
  R: [0.3, 0.5]      # arm–wing pin (|O'R| = 0.58 m)
  Q: [0.9, 0.3]      # the wing's pin in the frame's slot
  P: [1.4, 0.9]      # the wing's edge: the hand pushes here
  S: [0.6, 0.7]      # wing–leg pin
  T: [0.45, 1.25]    # knee of the legs
  O: [-0.3, 0.9]     # frame pivot of the legs
links:
  ground: {points: [O', O]}
  bar: {points: [O', R], mass: 1.0}
  wing: {points: [Q, P, S, R], mass: 5.0}   # a plate; line Q→P: its angle is measured along it
  legST: {points: [S, T], mass: 0.5}
  legTO: {points: [O, T], mass: 0.5}
joints:
  O': {type: revolute, links: [ground, bar]}
  R: {type: revolute, links: [bar, wing]}
  Q: {type: slot, links: [ground, wing], axis: [1, 0.2]}   # the guide of the frame
  S: {type: revolute, links: [wing, legST]}
  T: {type: revolute, links: [legST, legTO]}
  O: {type: revolute, links: [ground, legTO]}
actuators:
  tilt: {type: orientation, link: wing}                      # the simulation's actuator
  hand: {type: force, link: wing, at: P, normal_to: [Q, P]}  # the real one
motion:
  by: tilt
  from: 50.19 deg    # as drawn (atan2(0.6, 0.5))
  to: 67.39 deg      # closing: the wing turns up by 0.3 rad
  steps: 31
analysis: static
