# Regression case (tests/reference/check.py, random seed 194, kinematic only).
# Between step 0 and step 1 the RRR{L15, L16} turns fast (omega of L15 = -617 rad/s at
# step 0 for a coordinate rate of 0.73 m/s: d(theta)/dx = -850 rad/m) but continuously:
# a continuation in 2000 sub-steps per step (at most 0.005 rad of L15 per sub-step) gives
#   theta(L15): -2.11601 -> -0.79051 -> -0.01322 -> 0.48039
#   theta(L16): -2.27430 -> -2.49773 -> -2.03670 -> -1.36640
# dyad:  theta(L15): -2.1160 -> 5.4927 -> 6.2700 -> 6.7636   (+2 pi from step 1 on)
#        theta(L16): -2.2743 -> -8.7809 -> -8.3199 -> -7.6496 (-2 pi from step 1 on)
# Positions, velocities, accelerations and forces agree; only the unwrapped angle jumps.
# The values dyad reports are the 2 pi-equivalents nearest to the linear predictor
# theta0 + (d theta/dx) dx = -2.116 + 10.5 = 8.4, i.e. the unwrap follows the predictor.
name: theta unwrapped with a spurious 2 pi (random seed 194)
gravity: [0 m/s^2, -9810 mm/s^2]
points:
  B1: [289.359308228167 mm, 26.9903934970118 cm]
  A4: [588.353615441721 mm, -11.8052900871758 cm]
  C5: [89.8808158627143 mm, -15.710246015055 cm]
  M6: [334.371104591279 mm, -18.9308144573436 cm]
  X7: [834.146832581779 mm, -29.0057826405709 cm]
  A12: [179.81057706468 mm, -4.39184828620209 cm]
  C13: [114.269506987627 mm, -21.3805646016525 cm]
  B14: [225.507229475002 mm, -14.1298320825127 cm]
  G20: [357.782763945577 mm, -86.3128184927549 cm]
  K21: [957.043441151808 mm, -37.6060289172685 cm]
links:
  ground:
    points: [C5, G20]
  slider2:
    points: [B1, A4, C13]
    mass: 242.151 g
    com: [376.859379 mm, -23.091019 mm]
  barrel8:
    points: [A4, X7, K21]
    mass: 2256.842 g
    line: [X7, A4]
  rod9:
    points: [C5, M6, A12]
  L15:
    points: [A12, B14]
    mass: 2316.825 g
    com: [221.292646 mm, -69.393096 mm]
    inertia: 756830 g·cm^2
  L16:
    points: [B14, C13]
joints:
  S3:
    type: prismatic
    links: [ground, slider2]
    at: B1
    axis: [1.492963787356, 1.166726361958]
  J10:
    type: revolute
    links: [slider2, barrel8]
    at: A4
  C5:
    type: revolute
    links: [ground, rod9]
  S11:
    type: prismatic
    links: [barrel8, rod9]
    at: M6
    axis: [0.596552975559, -0.417464937935]
  J17:
    type: revolute
    links: [rod9, L15]
    at: A12
  J18:
    type: revolute
    links: [L15, L16]
    at: B14
  J19:
    type: revolute
    links: [L16, slider2]
    at: C13
actuators:
  cyl2:
    type: distance
    points: [B1, X7]
    links: [slider2, barrel8]
motion: {by: cyl2, from: 788.791724833355 mm, to: 751.496962914136 mm, steps: 4, speed: 726.274807831674 mm/s, acceleration: -2533.13490158748 mm/s^2}
analysis: kinematic
