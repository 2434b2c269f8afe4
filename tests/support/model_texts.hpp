// Model texts shared by more than one test unit.
#pragma once

namespace dyad::test {

/// The quick-return of samples/quick-return.yaml (crank 0.18 m about O2, slotted lever
/// about O4 0.3 m below) with a force on the ram along its guide instead of the lever's
/// motor: the ram turns back where the lever does, where the crank stands at right angles
/// to the lever (crank angles −90° ± acos(0.18/0.3)), between steps 36/37 and 57/58.
inline constexpr const char* kQuickReturnRam = R"(
name: quick-return with a ram force
points: {O4: [0, 0], O2: [0, 0.3], A: [0.15, 0.4], C: [0.33, 0.88], D: [0.8, 0.9]}
links:
  ground: {points: [O2, O4]}
  crank: {points: [O2, A], mass: 0.5}
  lever: {points: [O4, C], mass: 1.0}
  rod: {points: [C, D], mass: 0.5}
  ram: {points: [D], mass: 3.0}
joints:
  O2: {type: revolute, links: [ground, crank]}
  O4: {type: revolute, links: [ground, lever]}
  slot: {type: slot, links: [lever, crank], at: A, axis: [0.15, 0.4]}
  C: {type: revolute, links: [lever, rod]}
  D: {type: revolute, links: [rod, ram]}
  guide: {type: prismatic, links: [ground, ram], at: D, axis: [1, 0]}
actuators:
  motor: {type: angle, joint: O2}
  ram: {type: slide, joint: guide}
motion: {by: motor, from: 33.69 deg, to: 393.69 deg, steps: 73, speed: 5 rad/s}
analysis: kinetostatic
loads:
  - {type: force, link: ram, at: D, value: [-100, 0]}
)";

}  // namespace dyad::test
