# tests/bad: a point at distances from two points whose circles do not meet
points:
  O: [0, 0]
  R: [1.0, 0]
  P: [0.2, 0.3]
  Q: {from: [P, R], distances: [0.3, 0.2], side: left}
links:
  ground:  {points: [O, R]}
  crank:   {points: [O, P]}
  coupler: {points: [P, Q]}
  rocker:  {points: [R, Q]}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  motor: {type: angle, joint: O}
motion: {by: motor, from: 30 deg, to: 60 deg, steps: 3}
