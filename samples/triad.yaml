# A mechanism with a class-III Assur group (a triad), driven by a crank.
#
#     O ------- A3              crank O–A3 (0.54 m), driven by the motor at O
#                 \
#                  \ l3         l3 A3–B3 joins the crank to the triad
#                   B3
#                  /  \         ternary {B1, B2, B3}: a triangular plate
#                B1 -- B2       held by three binary links:
#               /        \        l1 A1–B1 and l2 A2–B2 to the frame,
#             A1          A2      l3 A3–B3 to the crank
#
# With the motor at O the four bodies ternary, l1, l2, l3 form ONE group: none of its
# dyads can be solved alone (removing any one binary link leaves the rest movable), so
# the whole triad is solved at once (three external joints, class III). Driving the
# ternary's orientation instead (`tilt`) breaks it up: generic{ternary, l1, l2} then the
# dyad RRR{crank, l3}.
name: Crank and class-III triad
gravity: [0, -9.81]
points:
  O: [0.3, 2.0]
  A3: [0.84, 2.04]
  A1: [0.5, 0.3]
  A2: [1.8, 0.2]
  B1: [0.9, 1.0]
  B2: [1.5, 0.9]
  B3: [1.1, 1.5]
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
  from: 4 deg        # drawn: 4.24° = atan2(0.04, 0.54); the triad locks just above 4.5°
  to: -26 deg        # the crank turns down by 30°
  steps: 21
  speed: 1 rad/s
analysis: kinetostatic
