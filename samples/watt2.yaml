# Watt II six-bar: two four-bars in series through the ternary rocker4 {O4, B, C}.
#
#      A ------- B         C ------- D
#     /           \       /            \
#   O2             \     /              O6
#                   O4 (rocker4 is the plate O4–B–C)
#
# The motor at O2 gives crank{crank}, RRR{coupler3, rocker4}, RRR{coupler5, rocker6};
# driving the output rocker instead (`motor6` at O6) runs the decomposition backwards:
# crank{rocker6}, RRR{rocker4, coupler5}, RRR{crank, coupler3}. Conditioning: only O2 for
# the motor, only O6 for motor6. For the pair, though, the pair rule predicts that every
# joint on the path between the two driven bodies may differ.
name: Watt II six-bar
gravity: [0, -9.81]
points:
  O2: [0, 0]
  A: [0.3, 0.4]
  B: [1.0, 0.6]
  O4: [1.1, 0]
  C: [1.5, 0.5]
  D: [2.0, 1.0]
  O6: [2.4, 0.2]
links:
  ground: {points: [O2, O4, O6]}
  crank: {points: [O2, A], mass: 1.0}
  coupler3: {points: [A, B], mass: 1.0}
  rocker4: {points: [O4, B, C], mass: 1.0}
  coupler5: {points: [C, D], mass: 1.0}
  rocker6: {points: [O6, D], mass: 1.0}
joints:
  O2: {type: revolute, links: [ground, crank]}
  A: {type: revolute, links: [crank, coupler3]}
  B: {type: revolute, links: [coupler3, rocker4]}
  O4: {type: revolute, links: [ground, rocker4]}
  C: {type: revolute, links: [rocker4, coupler5]}
  D: {type: revolute, links: [coupler5, rocker6]}
  O6: {type: revolute, links: [ground, rocker6]}
actuators:
  motor: {type: angle, joint: O2}
  motor6: {type: angle, joint: O6}
motion:
  by: motor
  from: 53.13 deg    # as drawn: atan2(0.4, 0.3)
  to: 87.51 deg      # 0.6 rad
  steps: 25
  speed: 3 rad/s
analysis: kinetostatic
