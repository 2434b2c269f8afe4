# Folding shelf with its alias mechanism (the paper's Fig. 7, right): the hand's force
# obtained directly as a constraint force, with no post-processing.
#
# The paper's trick for programs that have no "force perpendicular to a moving bar"
# actuator: build a duplicate of the mechanism (the alias: aOQ, aOR, aShelf) with
# negligible inertia, drive the alias by an ordinary angle actuator, and join it to the
# original shelf by a pin P (on the shelf) running in a guide of the alias shelf, along
# QP. The two mechanisms move identically (the duplicate has the same dimensions), the pin
# adds no redundancy (Grübler: 6 links, 8 revolute + 1 slot → 1 DOF), and the only thing
# the alias can do to the shelf is push at P perpendicular to the guide — perpendicular
# to QP. So the guide's normal force `fn` IS the hand's force of samples/shelf.yaml.
#
# Check it: `dyad analyze samples/shelf-alias.yaml --csv a.csv` and compare the column
# `aliasMotor.guideP.fn [N]` with `hand.effort [N]` (of this file, or of shelf.yaml run
# with the same steps): equal to rounding. The test suite checks this to 1e-9 relative.
#
# Dimensions are those of samples/shelf.yaml (drawn with OQ at 35°; dead point at 45°).
# The sweep runs from 34° to 44°, stopping short of the dead point at 45°. There the
# original mechanism is no longer guided by the pin (P moves along the guide), the
# original group's Jacobian is singular and changes sign: dyad refuses to continue past
# it ("singular ... determinant sign change"), because it cannot tell which way the
# original shelf goes on. The direct model (shelf.yaml) has no such problem.
name: Folding shelf with its alias mechanism (paper Fig. 7)
gravity: [0, -9.81]
points:
  O: [0, 0]
  O': [0.6, 0]
  Q: [0.347536779204, 0.243347872604]
  R: [0.745797214723, 0.280612138332]
  P: [0.944927432482, 0.299244271196]
  # The alias's own pins, drawn on top of the original ones.
  Qa: [0.347536779204, 0.243347872604]
  Ra: [0.745797214723, 0.280612138332]
links:
  ground: {points: [O, O']}
  OQ: {points: [O, Q]}
  OR: {points: [O', R]}
  shelf: {points: [Q, R, P], mass: 2 kg}   # the only body with mass
  # The alias: massless (negligible inertia) copies of the brackets and of the shelf.
  aOQ: {points: [O, Qa]}
  aOR: {points: [O', Ra]}
  aShelf: {points: [Qa, Ra]}
joints:
  O: {type: revolute, links: [ground, OQ]}
  O': {type: revolute, links: [ground, OR]}
  Q: {type: revolute, links: [OQ, shelf]}
  R: {type: revolute, links: [OR, shelf]}
  Oa: {type: revolute, links: [ground, aOQ], at: O}
  O'a: {type: revolute, links: [ground, aOR], at: O'}
  Qa: {type: revolute, links: [aOQ, aShelf]}
  Ra: {type: revolute, links: [aOR, aShelf]}
  # The guide is in the alias shelf (first link; its axis turns with it), the pin P is on
  # the original shelf. Axis: the direction Q→P as drawn, so fn is the force ⊥ QP.
  guideP: {type: slot, links: [aShelf, shelf], at: P, axis: [0.9956510887973977, 0.09316066432006839]}
actuators:
  aliasMotor: {type: angle, joint: Oa}                       # drives the alias only
  hand: {type: force, link: shelf, at: P, normal_to: [Q, P]}  # the direct model, for comparison
motion:
  by: aliasMotor
  from: 34 deg
  to: 44 deg
  steps: 11
analysis: static
