# Offset slider-crank: the guide runs 50 mm below the crank pivot.
#
#        P
#       / \____ rod (390 mm)
# crank/       \_____
# 100 /              \_____
#    O                     B [piston] ==> along the guide
#  - - - - - - - - - - - ===========  guide, 50 mm below O
#
# Two real actuators could produce the same motion: a motor at the crank pivot O, or a
# force pushing the piston along its guide. The drawn configuration has the crank
# straight up, so B lies 360 mm right of O (150² + 360² = 390²).
name: Offset slider-crank (crank 100 mm, rod 390 mm, offset 50 mm)
points:
  O: [0, 0]
  P: [0, 100 mm]
  B: [360 mm, -50 mm]
links:
  ground: {points: [O]}
  crank:  {points: [O, P], mass: 0.5 kg}
  rod:    {points: [P, B], mass: 1.2 kg}
  piston: {points: [B], mass: 0.8 kg}
joints:
  O:     {type: revolute, links: [ground, crank]}
  P:     {type: revolute, links: [crank, rod]}
  B:     {type: revolute, links: [rod, piston]}
  guide: {type: prismatic, links: [ground, piston], at: B, axis: [1, 0]}
actuators:
  motor:  {type: angle, joint: O}
  piston: {type: force, link: piston, at: B, direction: [-1, 0]}
# The crank turns from 10° to 160° at 10 rad/s: the stroke between the two dead centres
# of the piston force (crank and rod in line, near -6° and 170°).
motion: {by: motor, from: 10 deg, to: 160 deg, steps: 31, speed: 10 rad/s}
loads:
  - {type: force, link: piston, at: B, value: [400 N, 0]}   # the gas resists the stroke
