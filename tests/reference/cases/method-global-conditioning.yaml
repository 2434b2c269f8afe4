# Regression case: run with --method global. The paper's Fig. 2 four-bar (samples/fourbar.yaml).
#   dyad report method-global-conditioning.yaml                 -> motor: conditioning O; P, Q, R non-conditioning
#   dyad report method-global-conditioning.yaml --method global -> motor: conditioning O, P, Q, R
# Conditioning is a property of the mechanism and the actuator (paper 2.2), not of the solver;
# with --method global the report's conditioning sets and pair predictions become 'everything'.
name: Four-bar driven at the crank (paper Fig. 2)
gravity: [0, -9.81]
points:
  O: [0, 0]
  P: [0.2, 0.3]
  Q: [0.9, 0.65]
  R: [1.0, 0]
  A: [0.5, -0.2]
links:
  ground:  {points: [O, R, A]}
  crank:   {points: [O, P], mass: 1.0}
  coupler: {points: [P, Q], mass: 2.0}
  rocker:  {points: [R, Q], mass: 1.5, com: [0.95, 0.33], inertia: 0.03}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  motor:    {type: angle, joint: O}
  cylinder: {type: distance, points: [A, P], links: [ground, crank]}
motion:
  by: motor
  from: 20 deg                 # the cylinder A–P reaches a dead point when O, P and A
  to: 140 deg                  # line up (crank at -21.8° and 158.2°): stay between them
  steps: 49
  speed: 10 rad/s
  acceleration: 0
analysis: kinetostatic
loads:
  - {type: force, link: rocker, at: Q, value: [0, -50]}
  - {type: torque, link: rocker, value: 5}
