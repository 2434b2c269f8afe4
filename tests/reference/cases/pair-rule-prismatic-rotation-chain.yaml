# Regression case (tests/reference/check.py, random seed 67, trimmed to two actuators).
# motor (crank3 at O1) and ang (arm14 at J17): the rotations of crank3, sl6, sl16 and arm14
# are tied by the parallel rows of S9, S19 and S18. Remove B4 (or S10) and lock either
# actuator: crank3 and arm14 still cannot move (each is pinned to ground and its rotation
# is fixed through the prismatic chain). So by the kinematic pair rule B4 and S10 cannot
# differ between motor and ang, and dyad's own numbers agree (5e-13 N, "conditioning but
# equal"). dyad predicts all seven joints to differ (Down(S_ab) is everything in both plans).
# Expected predicted_conditioning for motor~ang: J17, O1, S18, S19, S9.
name: 'pair rule: motor and ang lock the same rotation through prismatic joints (random seed 67)'
gravity: [0, -9.81]
points:
  O1: [0.2129090885641352, 0.29578478625177257]
  A2: [0.340669559213305, 0.16065169788145497]
  B4: [0.3170502085900835, -0.016394029948188366]
  D5: [0.19455118463637858, -0.062084062971876075]
  D7: [0.2277787094305816, 0.11011589981356967]
  A11: [0.2890622413089332, 0.10410486235569222]
  Y12: [0.5203079140619951, 0.545796462399788]
  X13: [0.1169227722271653, 0.21282438954968963]
  Z15: [0.5107760587448528, 0.5184809206873815]
  G20: [-0.273827542177533, 0.6686106289775344]
links:
  ground:
    points: [O1, A11, G20]
  crank3:
    points: [O1, A2]
    mass: 2.757435
  sl6:
    points: [D5, B4]
    mass: 2.295941
  sl8:
    points: [D7, B4]
    mass: 0.456676
    com: [0.257184448, 0.049321355]
  arm14:
    points: [A11, X13]
    mass: 2.780759
  sl16:
    points: [Y12, Z15]
    mass: 1.664919
joints:
  O1:
    type: revolute
    links: [crank3, ground]
  S9:
    type: prismatic
    links: [crank3, sl6]
    at: D5
    axis: [-0.010833592992, -1.189365867863]
  B4:
    type: revolute
    links: [sl6, sl8]
  S10:
    type: prismatic
    links: [ground, sl8]
    at: D7
    axis: [1.219725665224, 1.2277144199]
  J17:
    type: revolute
    links: [ground, arm14]
    at: A11
  S18:
    type: prismatic
    links: [arm14, sl16]
    at: Y12
    axis: [-0.300739455497, 1.125949865002]
  S19:
    type: prismatic
    links: [sl6, sl16]
    at: Z15
    axis: [-1.75397890071, -0.902830728145]
actuators:
  motor: {type: angle, joint: O1}
  ang: {type: angle, joint: J17}
motion: {by: motor, from: 43.357334506701 deg, to: 82.838423439569 deg, steps: 5, speed: 0 rad/s, acceleration: 0.0}
analysis: kinetostatic
