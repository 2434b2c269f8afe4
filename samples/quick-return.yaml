# Quick-return (crank-shaper) mechanism: an RPR inversion with a slot.
#
#                 C ------------ D [ram] ==> slides along y = 0.9
#                /   rod C–D
#               / lever O4–C, with a slot along it
#          A  /                 the crank pin A runs in the lever's slot
#         / \/
#       O2   |                  crank O2–A = 0.18 m turns full circles
#            O4                 the lever rocks about O4, 0.3 m below O2
#
# The crank turns at constant speed; the lever swings slowly forward and fast back (the
# "quick return"). With the motor at O2 the groups are crank{crank}, revoluteSlot{lever}
# (the lever is placed by the pin in its slot) and RRP{rod, ram}. Driving the lever instead
# (`leverMotor` at O4) exchanges the roles of crank and lever; the joints that condition
# the motion are then O4 instead of O2, and the pair's rule adds the slot.
name: Quick-return mechanism (crank 0.18 m, lever 0.94 m)
gravity: [0, -9.81]
points:
  O4: [0, 0]
  O2: [0, 0.3]
  A: [0.15, 0.4]     # crank pin
  C: [0.33, 0.88]    # lever top
  D: [0.8, 0.9]      # ram pin
links:
  ground: {points: [O2, O4]}
  crank: {points: [O2, A], mass: 0.5}
  lever: {points: [O4, C], mass: 1.0}
  rod: {points: [C, D], mass: 0.5}
  ram: {points: [D], mass: 3.0}
joints:
  O2: {type: revolute, links: [ground, crank]}
  O4: {type: revolute, links: [ground, lever]}
  slot: {type: slot, links: [lever, crank], at: A, axis: [0.15, 0.4]}   # along O4→A
  C: {type: revolute, links: [lever, rod]}
  D: {type: revolute, links: [rod, ram]}
  guide: {type: prismatic, links: [ground, ram], at: D, axis: [1, 0]}
actuators:
  motor: {type: angle, joint: O2}
  leverMotor: {type: angle, joint: O4}
motion:
  by: motor
  from: 33.69 deg    # as drawn: atan2(0.1, 0.15)
  to: 393.69 deg     # one full turn
  steps: 73
  speed: 5 rad/s
analysis: kinetostatic
loads:
  - {type: force, link: ram, at: D, value: [-100, 0]}   # the cutting force on the ram
