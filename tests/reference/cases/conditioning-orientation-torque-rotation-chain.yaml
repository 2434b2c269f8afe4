# Regression case (tests/reference/check.py, random seed 737, trimmed to three actuators).
# tilt (orientation of arm22) and shaft (torque on arm22). With arm22's rotation locked, the
# parallel rows of S26, S27 lock arm14's rotation, S17, S18 that of crank3, so crank3 (pinned
# at O1) is fixed, then L6 and sl8 (RRP), and arm22 is pinned to sl8 at A19 (J25).
# Remove A11 (arm14-sl8): arm14, sl16, sl24 get two translations free, but arm22 does not
# move. So A11 is non-conditioning for tilt and shaft by the paper's definition.
# dyad: one generic group of all seven bodies, all ten joints "conditioning".
# Expected conditioning for tilt and for shaft: A4, J10, J25, O1, S17, S18, S26, S27, S9.
name: conditioning superset for an orientation / torque / force actuator (random seed 737)
gravity: [-6.954295, -6.735648]
points:
  O1: [0.26598656960950556, -0.09223271169677708]
  A2: [0.4317953067021429, -0.1761294194577687]
  A4: [0.6007052943795639, -0.16156320597518703]
  B5: [0.957212113971635, -0.10004541924932156]
  D7: [1.0706446044460265, -0.024040437042804674]
  A11: [1.3758686793413162, 0.13051154849528052]
  Y12: [1.4357279738596378, -0.1412272347345439]
  X13: [1.3190295080909555, 0.1305643507601775]
  Z15: [1.4772616432995866, -0.2868242194721166]
  A19: [1.114794267816986, -0.10299060631377181]
  Y20: [1.0102720312240279, 0.2800680501253]
  X21: [0.9757083618581979, -0.23770356571389212]
  Z23: [0.9035351647595968, 0.14733144033784698]
  G28: [0.4404546682829643, -0.25155913301765553]
links:
  ground:
    points: [O1, G28]
  crank3:
    points: [O1, A2, A4]
    mass: 0.276147
  L6:
    points: [A4, B5]
    mass: 2.002407
  sl8:
    points: [B5, A19, A11, D7]
    mass: 2.658703
  arm14:
    points: [A11, X13]
    mass: 2.861944
    com: [1.29971231, 0.104049746]
    inertia: 0.008054
  sl16:
    points: [Y12, Z15]
    mass: 1.602602
    com: [1.467407612, -0.205247513]
  arm22:
    points: [A19, X21]
    mass: 2.273941
    com: [1.073702108, -0.20904562]
  sl24:
    points: [Y20, Z23]
    mass: 0.599099
    com: [0.942693805, 0.213712946]
    inertia: 0.064206
joints:
  O1:
    type: revolute
    links: [ground, crank3]
  S9:
    type: prismatic
    links: [ground, sl8]
    at: D7
    axis: 117.036392551151 deg
  A4:
    type: revolute
    links: [L6, crank3]
  J10:
    type: revolute
    links: [sl8, L6]
    at: B5
  A11:
    type: revolute
    links: [arm14, sl8]
  S17:
    type: prismatic
    links: [arm14, sl16]
    at: Y12
    axis: [1.351855303943, 0.897575722759]
  S18:
    type: prismatic
    links: [crank3, sl16]
    at: Z15
    axis: 84.261403914692 deg
  J25:
    type: revolute
    links: [sl8, arm22]
    at: A19
  S26:
    type: prismatic
    links: [arm22, sl24]
    at: Y20
    axis: -152.362184017594 deg
  S27:
    type: prismatic
    links: [arm14, sl24]
    at: Z23
    axis: [1.137011957935, -0.823985317611]
actuators:
  motor: {type: angle, joint: O1}
  tilt: {type: orientation, link: arm22}
  shaft: {type: torque, link: arm22}
motion: {by: motor, from: -24.487808156422 deg, to: -16.450284940158 deg, steps: 9, speed: -0.0838007034128 rad/s, acceleration: 1.815686787}
analysis: kinetostatic
loads:
- type: force
  link: arm22
  at: A19
  value: [-31.459196, -43.161807]
- type: spring
  links: [sl16, arm14]
  points: [Y12, X13]
  stiffness: 582.975121
  rest_length: 0.397056
  damping: 7.434829
- {type: torque, link: arm14, value: 2.250091}
