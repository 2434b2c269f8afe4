# A mechanism with a class-III Assur group (a triad), driven by a crank.
#
#   crank   O–A3, driven by the motor at O
#   l3      A3–B3 joins the crank to the triad
#   ternary {B1, B2, B3}: a triangular plate held by three binary links:
#           l1 A1–B1 and l2 A2–B2 to the frame, l3 A3–B3 to the crank
#   (the links cross each other in the drawing: they move in parallel planes)
#
# With the motor at O the four bodies ternary, l1, l2, l3 form ONE group: none of its
# dyads can be solved alone (removing any one binary link leaves the rest movable), so
# the whole triad is solved at once (three external joints, class III). Driving the
# ternary's orientation instead (`tilt`) breaks it up: generic{ternary, l1, l2} then the
# dyad RRR{crank, l3}.
#
# At the drawn crank angle the triad has six assemblies; the drawing picks one of them,
# and the sweep starts on it (README, "Numerics": which assembly is the drawn one). That
# assembly follows the crank without a lock-up at least from 67° to 296° (sweeps of
# −1.5 rad and +2.5 rad from the drawing); the motion below stays well inside.
name: Crank and class-III triad
gravity: [0, -9.81]
points:
  O: [1.55, 0.6]
  A3: [0.25, 1.25]
  A1: [0.45, 0.95]
  A2: [1.95, 0.2]
  B1: [1.75, 1.0]
  B2: [0.85, 1.7]
  B3: [1.55, 0.15]
links:
  ground: {points: [O, A1, A2]}
  crank: {points: [O, A3], mass: 1.0}
  ternary: {points: [B1, B2, B3], mass: 2.0}
  l1: {points: [A1, B1], mass: 1.0}
  l2: {points: [A2, B2], mass: 1.0}
  l3: {points: [A3, B3], mass: 1.0}
joints:
  O: {type: revolute, links: [ground, crank]}
  A1: {type: revolute, links: [ground, l1]}
  A2: {type: revolute, links: [ground, l2]}
  A3: {type: revolute, links: [crank, l3]}
  B1: {type: revolute, links: [ternary, l1]}
  B2: {type: revolute, links: [l2, ternary]}
  B3: {type: revolute, links: [ternary, l3]}
actuators:
  motor: {type: angle, joint: O}
  tilt: {type: orientation, link: ternary}
motion:
  by: motor
  from: 153 deg      # drawn: 153.43° = atan2(0.65, -1.3)
  to: 123 deg        # the crank turns down by 30°
  steps: 21
  speed: 1 rad/s
analysis: kinetostatic
