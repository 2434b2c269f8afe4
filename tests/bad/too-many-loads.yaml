# tests/bad: 100 001 loads: over the limit of 100 000 of each kind.
# The `#@repeat N TEXT` line below stands for N lines TEXT with {i} = 0 .. N-1: the tests
# expand it (tests/bad/run.cmake, tests/test_bad_input.cpp) so the committed file stays small.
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
  rocker:  {points: [R, Q], mass: 1.5}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  motor:    {type: angle, joint: O}
  cylinder: {type: distance, points: [A, P], links: [ground, crank]}
motion: {by: motor, from: 20 deg, to: 140 deg, steps: 2}
loads:
  - {type: force, link: rocker, at: Q, value: [0, -50]}
#@repeat 100000   - {type: torque, link: rocker, value: 1}
