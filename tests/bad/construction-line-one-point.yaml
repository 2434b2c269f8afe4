# tests/bad: a point on a line given by one point twice
points:
  O: [0, 0]
  R: [1.0, 0]
  P: {on: [O, O], distance: 0.36}
  Q: [0.9, 0.55]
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
