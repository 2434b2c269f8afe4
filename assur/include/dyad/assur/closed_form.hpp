// Closed-form kinematics of the driver units and class-II dyads (algorithms.md §2).
//
// Group contract (set by decompose()): for a dyad, Group::links = {i, j} where i carries
// the external joint named by the kind's first letter, the middle letter is the
// internal joint between i and j, and j carries the external joint of the last letter;
// Group::externalJoints = {joint on i, joint on j}, Group::internalJoints = {joint i–j}.
// For crank/slider/unit: links = {b}. The group's rows are Group::rows (3 per body).
#pragma once

#include <span>

#include "dyad/assur/data.hpp"
#include "dyad/core/status.hpp"

namespace dyad {

/// True if `group` can be solved by the closed forms here (kind and row pattern).
bool hasClosedForm(const Mechanism& mechanism, const Plan& plan, const Group& group);

/// The assembly mode σ (±1) of a closed-form group, read off the drawn configuration.
int closedFormBranch(const Mechanism& mechanism, const Plan& plan, const Group& group);

/// Positions of the group's bodies for driver coordinates `x` (by plan actuator), with the
/// earlier groups' bodies known in `bodies`.
Outcome solveClosedFormPositions(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                 std::span<BodyState> bodies, std::span<const double> x);
Outcome solveClosedFormVelocities(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                  std::span<BodyState> bodies, std::span<const double> xd);
Outcome solveClosedFormAccelerations(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                     std::span<BodyState> bodies, std::span<const double> xdd);

}  // namespace dyad
