// Forward execution of a plan: positions, velocities, accelerations, group by group.
#pragma once

#include <array>
#include <span>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/data.hpp"
#include "dyad/core/status.hpp"

namespace dyad {

/// The current value of an actuator's coordinate (the README's Conventions) in the state of `data`.
/// Force actuators have no coordinate: std::invalid_argument.
double actuatorCoordinate(const Mechanism& mechanism, ActuatorId actuator, const Data& data);

/// The rate of an actuator's coordinate in the state of `data` (force actuator: e·v_P;
/// torque actuator: the link's angular velocity).
double actuatorRate(const Mechanism& mechanism, ActuatorId actuator, const Data& data);

/// Solves every group's positions for the plan's driver coordinates `x` (one per plan
/// actuator, in the plan's order), starting from the state in `data` (the previous step,
/// or the drawn configuration): closed-form groups take their plan branch, numeric
/// groups converge from the current state.
Outcome solvePositions(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x);

/// Options of the numeric position solve.
struct SolveOptions {
    /// Newton stopping tolerance of the numeric groups: a group has converged when its
    /// scaled residual ‖Φs‖ (angle rows × L) is at most tolerance·S, S = the mechanism's
    /// position scale (its extent or its distance from the origin, whichever is larger).
    /// 0 (the default): the library's own rule — ‖Φs‖ ≤ 1e-13·S, then iterate on while the
    /// Newton step still shrinks. A tolerance below the round-off floor falls back to that
    /// rule. Closed-form groups are exact and ignore it.
    double tolerance = 0.0;
};

/// solvePositions with options (SolveOptions{} gives the same result as the overload above).
Outcome solvePositions(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x,
                       const SolveOptions& options);

/// Velocities for the driver rates `xd` (positions must be solved).
Outcome solveVelocities(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> xd);

/// Accelerations for the driver accelerations `xdd` (velocities must be solved).
Outcome solveAccelerations(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> xdd);

/// Velocities and accelerations in one pass over the groups (each group's velocities,
/// then its accelerations): the same result as solveVelocities then solveAccelerations.
Outcome solveRates(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> xd,
                   std::span<const double> xdd);

/// Positions, velocities and accelerations in one pass over the groups (each group's three
/// stages before the next group): the same result as the three calls in order, which stop
/// at the first failure — the first stage that fails is reported (positions before rates)
/// and every earlier stage is complete for all groups.
Outcome solveKinematics(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x,
                        std::span<const double> xd, std::span<const double> xdd);
Outcome solveKinematics(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x,
                        std::span<const double> xd, std::span<const double> xdd, const SolveOptions& options);

/// The stages `first` … `last` of group g alone, in the state `bodies` (the earlier groups
/// known), with the group's own workspace: its closed form (the plan's cached layout) or,
/// where it has none, the local Newton solve — the building block of solveKinematics and of
/// compiled programs (dyad/dynamics/program.hpp). `values[stage]` are the driver values of
/// each stage; `positionsSolvedFor` the driver coordinates the current positions were solved
/// for (needed when `first` is not the position stage and a numeric rate solve must factor
/// the Jacobian first). `scale` is the position scale of the Newton tolerance (negative:
/// computed here and stored). Stops at the first failure and sets `failedStage`.
Outcome solveGroupKinematics(const Mechanism& mechanism, const Plan& plan, std::size_t g, std::span<BodyState> bodies,
                             GroupWorkspace& workspace, const std::array<std::span<const double>, 3>& values,
                             KinematicStage first, KinematicStage last, std::span<const double> positionsSolvedFor,
                             double& scale, const SolveOptions& options, KinematicStage& failedStage);

}  // namespace dyad
