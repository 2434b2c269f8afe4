// The global Lagrange-multiplier reference (docs/numerics.md): every
// row of the mechanism with the given actuators locked, in one system, solved without
// plans, groups or closed forms. Kinematics: Newton on Φ(q) = 0, Φ_q q̇ = ẋ,
// Φ_q q̈ = ẍ − c. Forces, in centre-of-mass coordinates with M = diag(m, m, I):
// λ = Φ_q^{−T}(Q − M q̈). It is written independently of the group solver (its own loads,
// its own coordinates and factorization) so that tests can compare the two.
#pragma once

#include <Eigen/Dense>
#include <span>
#include <vector>

#include "dyad/assur/constraints.hpp"
#include "dyad/assur/data.hpp"
#include "dyad/core/status.hpp"
#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad {

struct GlobalSolution {
    std::vector<Row> rows;                 ///< constraintRows(mechanism, actuators)
    Eigen::VectorXd multipliers;           ///< by row
    std::vector<double> efforts;           ///< by actuator, in the given order (−λ of its row)
    std::vector<JointReaction> reactions;  ///< by JointId, exerted by links[0] on links[1]
};

/// Positions of all moving bodies for the actuators' coordinates `x` (same order), by
/// Newton from the state in `bodies` (indexed by LinkId, ground fixed).
Outcome globalPositions(const Mechanism& mechanism, std::span<const ActuatorId> actuators, std::span<BodyState> bodies,
                        std::span<const double> x);

/// Positions, then velocities for the rates `xd`, then accelerations for `xdd`.
Outcome globalKinematics(const Mechanism& mechanism, std::span<const ActuatorId> actuators, std::span<BodyState> bodies,
                         std::span<const double> x, std::span<const double> xd, std::span<const double> xdd);

/// Multipliers, efforts and joint reactions in the kinematic state `bodies` (which may
/// come from any solver). `singular` (or `deadPoint`, when the rank is lost only with
/// the actuator rows) if Φ_q is not invertible.
Outcome globalMultipliers(const Mechanism& mechanism, std::span<const ActuatorId> actuators,
                          std::span<const BodyState> bodies, AnalysisMode mode, GlobalSolution& out);

}  // namespace dyad
