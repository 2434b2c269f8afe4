# Regression case (tests/reference/check.py, random seed 177, trimmed to three actuators).
# cyl and cyl3 act on arm23 only. arm23 never rotates: its rotation is tied to ground by the
# parallel rows of S26 (arm23-sl25), S27 (sl25-sl6) and S9 (sl6-ground); its position is the
# pin A20 on sl14, which slides on ground (S17), and the cylinder's length. So with cyl (or
# cyl3) locked, removing O1, J10, S11, J18 or S19 leaves arm23 fixed: by the paper's
# definition these five are NON-conditioning for cyl and cyl3, and their reactions are the
# same under cyl and cyl3 (dyad's own numbers agree: "conditioning but equal", 0 N).
# dyad: one generic group of all seven bodies for cyl, so all ten joints "conditioning".
# Expected conditioning for cyl: A20, S17, S26, S27, S9.
name: 'conditioning superset: rotation reaches the acted link through prismatic joints (from random seed 177)'
gravity: [0, -9.81]
points:
  O1: [0.09456419428577978, 0.010475189823351772]
  A2: [-0.11688838262577869, -0.023112371152342097]
  B4: [0.5318245256984278, -0.1729125546536145]
  D5: [0.5958130984380634, -0.18515528715803015]
  D7: [0.6302979656875853, -0.21958387455827238]
  B12: [0.1183453765968358, -0.37212586215917276]
  D13: [0.13270902482349772, -0.5191584195464899]
  D15: [0.21634786783325236, -0.4619572542444554]
  A20: [0.2844606163405904, -0.6271646330920448]
  Y21: [0.029895792928093967, -0.6456532977842503]
  X22: [0.29856177078979607, -0.6412203831614377]
  Z24: [-0.10033982099062011, -0.7728940196060541]
  G28: [0.8872837572556863, -0.6981095507949121]
links:
  ground:
    points: [O1, G28]
  crank3:
    points: [O1, A2]
    mass: 0.628705
    com: [0.017152722, 0.009368922]
  sl6:
    points: [D5, B4]
    mass: 2.93724
  sl8:
    points: [D7, B4]
    mass: 1.485734
    com: [0.59501225, -0.163423735]
    inertia: 0.035098
  sl14:
    points: [D13, B12, A20]
    mass: 2.007298
    com: [0.216726977, -0.466264895]
    inertia: 0.084182
  sl16:
    points: [D15, B12]
  arm23:
    points: [A20, X22]
    mass: 0.768078
    com: [0.265354333, -0.590613631]
  sl25:
    points: [Y21, Z24]
    mass: 1.422321
joints:
  O1:
    type: revolute
    links: [ground, crank3]
  S9:
    type: prismatic
    links: [ground, sl6]
    at: D5
    axis: 113.016015897204 deg
  J10:
    type: revolute
    links: [sl6, sl8]
    at: B4
  S11:
    type: prismatic
    links: [crank3, sl8]
    at: D7
    axis: -104.449562731101 deg
  S17:
    type: prismatic
    links: [ground, sl14]
    at: D13
    axis: 157.155500414905 deg
  J18:
    type: revolute
    links: [sl14, sl16]
    at: B12
  S19:
    type: prismatic
    links: [sl8, sl16]
    at: D15
    axis: [-0.241520462544, -0.614640801441]
  A20:
    type: revolute
    links: [sl14, arm23]
  S26:
    type: prismatic
    links: [arm23, sl25]
    at: Y21
    axis: [-0.037250719868, -0.411655126745]
  S27:
    type: prismatic
    links: [sl6, sl25]
    at: Z24
    axis: 40.201914992732 deg
actuators:
  motor: {type: angle, joint: O1}
  cyl:
    type: distance
    points: [G28, X22]
  cyl3:
    type: distance
    points: [O1, A20]
    links: [ground, arm23]
motion: {by: motor, from: -170.974424286 deg, to: -165.974424286 deg, steps: 3, speed: 1 rad/s}
analysis: kinetostatic
loads:
- {type: torque, link: sl25, value: -9.80217}
- {type: torque, link: sl14, value: 6.533499}
