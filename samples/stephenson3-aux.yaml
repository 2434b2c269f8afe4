# Stephenson III with the auxiliary mechanism of the paper's Fig. 9–10: a real hydraulic
# cylinder in place of the "linear actuator along TQ".
#
# samples/stephenson3.yaml drives link6 by a `distance` actuator G–E. Most programs have
# no such actuator, so the paper builds it: an auxiliary mechanism of negligible inertia —
# a barrel pivoted on the frame at G and a rod pivoted on link6 at E, sliding in each
# other (a prismatic joint `cyl` along G→E) — and drives it by a slide actuator. The
# slide's effort is then the cylinder's force, along G→E, exactly as the distance
# actuator's effort in stephenson3.yaml (Fig. 10), and all the original reactions come
# out directly. Because the barrel and rod are massless, the force in the pins G and E
# lies along the cylinder: a two-force member.
#
# Same dimensions and masses as samples/stephenson3.yaml (M is the sliding contact, half
# way from G to E as drawn).
name: Stephenson III with its auxiliary cylinder (paper Fig. 9-10)
gravity: [0, -9.81]
points:
  O2: [0, 0]
  A: [0.25, 0.45]
  B: [1.0, 0.7]
  C: [0.7, 1.2]
  O4: [1.2, 0]
  D: [1.5, 1.5]
  O6: [1.9, 0.6]
  E: [1.7, 1.05]
  G: [2.4, 1.4]
  M: [2.05, 1.225]   # where barrel and rod overlap (the prismatic joint's point)
links:
  ground: {points: [O2, O4, O6, G]}
  crank: {points: [O2, A], mass: 1.0}
  coupler: {points: [A, B, C], mass: 2.0}
  rocker: {points: [O4, B], mass: 1.5}
  link5: {points: [C, D], mass: 1.0}
  link6: {points: [O6, D, E], mass: 1.2}
  barrel: {points: [G]}        # auxiliary, massless (the barrel carries the sliding line)
  rod: {points: [E, M]}        # auxiliary, massless
joints:
  O2: {type: revolute, links: [ground, crank]}
  A: {type: revolute, links: [crank, coupler]}
  B: {type: revolute, links: [coupler, rocker]}
  O4: {type: revolute, links: [ground, rocker]}
  C: {type: revolute, links: [coupler, link5]}
  D: {type: revolute, links: [link5, link6]}
  O6: {type: revolute, links: [ground, link6]}
  G: {type: revolute, links: [ground, barrel]}
  E: {type: revolute, links: [link6, rod]}
  cyl: {type: prismatic, links: [barrel, rod], at: M, axis: [-0.7, -0.35]}   # along G→E
actuators:
  motor: {type: angle, joint: O2}
  cylinder: {type: slide, joint: cyl}       # the real actuator: the oil's force
motion:
  by: motor
  from: 61 deg
  to: 89 deg
  steps: 29
  speed: 2 rad/s
analysis: kinetostatic
