# Slider-crank: the mechanism of a piston engine or a compressor.
#
#            P
#           /  \___ rod (0.35 m)
#   crank  /       \___
#  (0.1 m)/            \___
#        O                  B [piston] ==> slides along the x axis
#      (ground)          ========= guide (fixed to ground)
#
# The crank OP turns about O; the connecting rod PB links it to the piston B, which
# slides on a horizontal guide through O. Two real actuators could produce the motion:
#   - a motor at the crank pivot O (an electric motor turning the crank), or
#   - a force on the piston along the guide (the gas in an engine's cylinder).
# The motion is prescribed by the motor: one full turn at 10 rad/s. The analysis then
# gives, for each actuator, the effort it needs (motor torque, piston force) and the
# reactions in every joint.
name: Slider-crank (crank 0.1 m, rod 0.35 m)

# Gravity points down (this is the default; written here to show the key).
gravity: [0, -9.81 m/s^2]

# Points of the mechanism as drawn (the "assembly configuration"), in global
# coordinates: x to the right, y up. Numbers without a unit are metres.
points:
  O: [0, 0]                 # crank pivot on the frame
  P: [0, 100 mm]            # crank pin: the crank is drawn pointing straight up
  B: [335.4102 mm, 0]       # piston pin, on the x axis: |PB| = 0.35 m

# Rigid bodies. `ground` (the frame) always exists; it is listed only to give it points.
links:
  ground: {points: [O]}
  # Only `mass`: a uniform bar between its two points (centre of mass at the middle,
  # moment of inertia m·L²/12).
  crank: {points: [O, P], mass: 0.5 kg}
  # `mass` with `com` and `inertia`: measured mass properties. A real connecting rod is
  # heavier at its big end (P): its centre of mass is a third of the way from P to B.
  rod: {points: [P, B], mass: 1.2 kg, com: [111.8 mm, 66.7 mm], inertia: 0.011 kg·m^2}
  # A link with a single point and a mass: a point mass (the piston's mass sits at B).
  piston: {points: [B], mass: 0.8 kg}

# Joints. A joint's name is the point where it stands unless `at:` says otherwise.
joints:
  O: {type: revolute, links: [ground, crank]}      # the main bearing
  P: {type: revolute, links: [crank, rod]}         # the crank pin (big end)
  B: {type: revolute, links: [rod, piston]}        # the piston pin (small end)
  # The piston slides on the guide: a prismatic joint. Its axis [1, 0] is fixed in the
  # first link (ground, which carries the guide line through B); B is a point of the
  # second link (the piston) only.
  guide: {type: prismatic, links: [ground, piston], at: B, axis: [1, 0]}

# Actuators: the alternative ways of driving the mechanism. Forces are computed for
# each of them under the same motion.
actuators:
  motor: {type: angle, joint: O}     # a torque at O, applied by ground to the crank
  ram: {type: slide, joint: guide}   # a force along the guide, applied by ground to the piston

# The prescribed motion: the motor's angle (the direction of the crank O→P, measured
# counter-clockwise from the x axis) goes from 90° (as drawn) through one full turn,
# in 73 configurations (every 5°), turning at a constant 10 rad/s.
# Twice per turn (crank at 180° and 360°, steps 18 and 54) crank and rod are in line:
# these are the dead points of the ram, where a force along the guide cannot turn the
# crank. The motor does not mind; the analysis reports the ram's dead points.
motion:
  by: motor
  from: 90 deg
  to: 450 deg
  steps: 73
  speed: 10 rad/s
  acceleration: 0 rad/s^2

# kinetostatic: forces include the inertia of the moving masses (d'Alembert).
# (static would ignore it; kinematic computes the motion only.)
analysis: kinetostatic

# External loads. The gas pushes on the piston crown toward the crank with 1 kN
# (a constant force here, to keep the example simple).
loads:
  - {type: force, link: piston, at: B, value: [-1 kN, 0]}
