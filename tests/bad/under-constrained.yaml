# tests/bad: a five-bar (2 DOF) driven by one actuator
points:
  O: [0, 0]
  P: [0.2, 0.3]
  Q: [0.6, 0.7]
  S: [1.0, 0.35]
  R: [1.2, 0]
links:
  ground: {points: [O, R]}
  a: {points: [O, P]}
  b: {points: [P, Q]}
  c: {points: [Q, S]}
  d: {points: [S, R]}
joints:
  O: {type: revolute, links: [ground, a]}
  P: {type: revolute, links: [a, b]}
  Q: {type: revolute, links: [b, c]}
  S: {type: revolute, links: [c, d]}
  R: {type: revolute, links: [ground, d]}
actuators:
  motor: {type: angle, joint: O}
motion: {by: motor, from: 60 deg, to: 70 deg, steps: 3}
