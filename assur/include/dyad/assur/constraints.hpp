// The scalar constraint rows of a mechanism under a set of actuators: every joint and
// every actuator's locked coordinate, one row each scalar equation. These rows are the
// edges of the body–bar constraint graph (docs/theory.md) and the rows of the
// Jacobian of every numeric solve (group, global and Lagrange multipliers).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "dyad/core/mechanism.hpp"

namespace dyad {

enum class RowKind {
    pinX,              ///< revolute: x of (P on links[0]) − (P on links[1]) = 0
    pinY,              ///< revolute: y of the same
    parallel,          ///< prismatic: phi[1] − phi[0] = 0                        (angle type)
    onLine,            ///< prismatic/slot: n·(P on links[1] − Q on links[0]) = 0, n = axis⊥ turned with links[0]
    driveAngle,        ///< angle actuator at a revolute joint: phi[1] − phi[0] = x − offset (angle type)
    driveOrientation,  ///< orientation of a link: phi = x − theta0                 (angle type)
    driveDistance,     ///< distance actuator: |P1 − P0| = x
    driveSlide,        ///< slide actuator: u·(P on links[1] − Q on links[0]) = x − offset
    lockForce,         ///< force actuator: e·δP = 0 (velocity level only: no coordinate)
    lockTorque,        ///< torque actuator: δphi = 0 (velocity level only)   (angle type)
};

/// One scalar constraint. `links` are the two bodies the row ties (ground allowed; for
/// rows on one link, links[0] is ground). Exactly one of joint/actuator is set.
struct Row {
    RowKind kind = RowKind::pinX;
    std::array<LinkId, 2> links{};
    std::optional<JointId> joint;
    std::optional<ActuatorId> actuator;

    [[nodiscard]] bool angleType() const;
    /// Rows with a position-level equation (all but lockForce/lockTorque).
    [[nodiscard]] bool holonomic() const;
};

/// The rows of every joint (in joint order), then of each actuator in `actuators` (in
/// the given order). Throws std::invalid_argument for an unknown actuator id.
std::vector<Row> constraintRows(const Mechanism& mechanism, std::span<const ActuatorId> actuators);

}  // namespace dyad
