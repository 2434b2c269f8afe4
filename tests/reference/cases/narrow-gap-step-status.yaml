# Regression case (doubtful status, narrow gap): a barely non-Grashof four-bar whose
# crank tip passes 0.0052 from the rocker pivot C5, while the dyad needs |A4 C5| >=
# |l1 - l2| = 0.00963: no assembly for motor in about (-5.8958, -5.935) rad, a gap narrower
# than one step. Step 1 (motor = -5.9703 rad) IS assemblable on the drawn branch (hand
# check: |A4 C5| = 0.0235 there; the reference assembles it with the drawing's branch
# signature, and dyad itself solves step 2 = -6.0708 rad beyond the same gap on that
# branch, equal to the reference). dyad reports step 1 cannot-assemble with the
# discriminant h^2/L^2 = -0.0108 of a sub-step inside the gap and coordinate -5.8958 (the
# last good sub-step, see blocked-step-coordinate.yaml); the reference: ok. So whether a
# step after a narrow gap is solved depends on whether a sub-step lands in the gap (the
# step after it is then re-entered fine). Likely cause: assur/src/sweep.cpp,
# Continuation::advance: when the continuation from a good state fails (`!gap_`), the
# step is failed at once; only the NEXT step tries restart() (a direct solve at its target
# from the last good state, branch kept), which would have solved this step too.
name: narrow gap between two steps
gravity: [0, -9.81]
points:
  O1: [0.016497693520277412, -0.24785479782414965]
  A2: [-0.3686398921526454, -0.33333522507268154]
  A4: [-0.3827289952646049, -0.3772293455133715]
  C5: [0.38735011476616943, -0.06279518426524044]
  B6: [0.11236305075040785, -0.47423369610782484]
  G10: [0.32941961087950444, 0.1953232807888814]
links:
  ground:
    points: [O1, C5, G10]
  crank3:
    points: [O1, A2, A4]
    mass: 2.628526
  L7:
    points: [A4, B6]
    mass: 0.741561
    com: [-0.163105928, -0.408094012]
    inertia: 0.011528
  L8:
    points: [B6, C5]
    mass: 1.524621
    com: [0.28139168, -0.288681293]
joints:
  O1:
    type: revolute
    links: [ground, crank3]
  A4:
    type: revolute
    links: [crank3, L7]
  J9:
    type: revolute
    links: [L7, L8]
    at: B6
  C5:
    type: revolute
    links: [L8, ground]
actuators:
  motor: {type: angle, joint: O1}
  tilt: {type: orientation, link: L8}
motion: {by: motor, from: -336.309220976661 deg, to: -347.832275918272 deg, steps: 3, speed: -4.87492991023 rad/s}
analysis: kinetostatic
