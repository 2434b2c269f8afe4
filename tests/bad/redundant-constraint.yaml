# tests/bad: a double parallelogram: the third parallel bar is a redundant constraint (Grübler 0, moves)
points:
  O: [0, 0]
  R: [1, 0]
  M: [0.5, 0]
  P: [0, 0.6]
  Q: [1, 0.6]
  N: [0.5, 0.6]
links:
  ground: {points: [O, M, R]}
  left:   {points: [O, P]}
  middle: {points: [M, N]}
  right:  {points: [R, Q]}
  top:    {points: [P, N, Q]}
joints:
  O: {type: revolute, links: [ground, left]}
  M: {type: revolute, links: [ground, middle]}
  R: {type: revolute, links: [ground, right]}
  P: {type: revolute, links: [left, top]}
  N: {type: revolute, links: [middle, top]}
  Q: {type: revolute, links: [right, top]}
actuators:
  motor: {type: angle, joint: O}
motion: {by: motor, from: 90 deg, to: 100 deg, steps: 3}
