# Regression case (dyad output): at a step that cannot be assembled, `analyze --json`
# (and the CSV's coordinate column) must give the step's prescribed coordinate, not the
# last good state's. Non-Grashof four-bar (crank 0.5, coupler 0.602, rocker 0.461,
# ground 1.0): the crank's toggle is at cos(phi) = (0.25 + 1 - (l1+l2)^2)/1 -> phi = 83.1 deg
# = 1.4504 rad; beyond it up to 276.9 deg nothing assembles. Steps 3-6 (90, 120, 150,
# 180 deg) are cannot-assemble in dyad and in the reference (right), but their
# "coordinates" read 1.4504153583 (the toggle, where the continuation stopped) instead of
# 1.5708, 2.0944, 2.6180, 3.1416 (README: the column is the motion coordinate;
# AnalysisStep::coordinates "the motion drivers' values"). Likely cause:
# dynamics/src/analysis.cpp `step.coordinates = data.x` with data.x = SweepStep::reached
# (assur/src/sweep.cpp, sweep()); SweepStep::x holds the prescribed values.
name: non-Grashof four-bar through its toggle
points:
  O: [0, 0]
  A: [0.5, 0.0]
  B: [0.9, 0.45]
  C: [1.0, 0.0]
links:
  ground:
    points: [O, C]
  crank:
    points: [O, A]
    mass: 1.0
  coupler:
    points: [A, B]
    mass: 1.0
  rocker:
    points: [C, B]
    mass: 1.0
joints:
  O:
    type: revolute
    links: [ground, crank]
  A:
    type: revolute
    links: [crank, coupler]
  B:
    type: revolute
    links: [coupler, rocker]
  C:
    type: revolute
    links: [ground, rocker]
actuators:
  motor: {type: angle, joint: O}
motion: {by: motor, from: 0 deg, to: 180 deg, steps: 7, speed: 1 rad/s}
analysis: kinetostatic
