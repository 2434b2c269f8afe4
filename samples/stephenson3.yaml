# Stephenson III six-bar (the paper's Fig. 1 and eq. 4): an angular actuator on the
# input crank or a linear actuator on the output link.
#
#                       C -------- D           link5 C–D joins the coupler to link6
#                      /            \
#         A ---------/----- B        E ·····> G   the linear actuator `ram` runs G → E
#        /  coupler {A, B, C}  \      \
#      O2                      O4      O6      ground pivots O2, O4, O6 and G
#
# The four-bar O2–A–B–O4 carries the dyad C–D–O6. The paper drives it either by the angle
# of the input bar (here `motor` at O2, the paper's "angular actuator on OP") or by a
# linear actuator pushing the output link (here `ram`, from the ground point G to the
# point E of link6, the paper's "linear actuator along TQ"). Eq. (4) says the two efforts
# are related only by the geometry: T = F · dρ/dφ. The report's "virtual power residual"
# checks exactly that at every step.
#
# With the motor, the groups are crank{crank}, RRR{coupler, rocker}, RRR{link5, link6};
# with the ram, link6 becomes the driven unit and the rest is a class-III triad. Alone,
# each actuator has one conditioning joint (O2 for the motor, O6 for the ram), but
# between the two the pair rule predicts that every reaction may differ (the report's
# last table), because each one's driven body lies in the other's big group. A third actuator, `thrust`, is a force of fixed direction at D: it has the
# same plan as `ram`.
name: Stephenson III six-bar (paper Fig. 1)
gravity: [0, -9.81]
points:
  O2: [0, 0]
  A: [0.25, 0.45]    # crank O2A = 0.51 m
  B: [1.0, 0.7]
  C: [0.7, 1.2]
  O4: [1.2, 0]
  D: [1.5, 1.5]
  O6: [1.9, 0.6]
  E: [1.7, 1.05]     # on link6, where the ram pushes
  G: [2.4, 1.4]      # the ram's ground pivot
links:
  ground: {points: [O2, O4, O6, G]}
  crank: {points: [O2, A], mass: 1.0}
  coupler: {points: [A, B, C], mass: 2.0}
  rocker: {points: [O4, B], mass: 1.5}
  link5: {points: [C, D], mass: 1.0}
  link6: {points: [O6, D, E], mass: 1.2}
joints:
  O2: {type: revolute, links: [ground, crank]}
  A: {type: revolute, links: [crank, coupler]}
  B: {type: revolute, links: [coupler, rocker]}
  O4: {type: revolute, links: [ground, rocker]}
  C: {type: revolute, links: [coupler, link5]}
  D: {type: revolute, links: [link5, link6]}
  O6: {type: revolute, links: [ground, link6]}
actuators:
  motor: {type: angle, joint: O2}
  ram: {type: distance, points: [G, E], links: [ground, link6]}
  thrust: {type: force, link: link6, at: D, direction: [-1, 0.2]}
motion:
  by: motor
  from: 61 deg       # drawn: 60.95°
  to: 89 deg
  steps: 29
  speed: 2 rad/s
analysis: kinetostatic
