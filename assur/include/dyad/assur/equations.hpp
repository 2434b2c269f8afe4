// The equations of one constraint row in a given state: residual, Jacobian with respect
// to the (x, y, phi) of its two bodies, and the velocity-product term of its second time
// derivative. These are the only place the constraint geometry is written down; every
// numeric solve (group, global, Lagrange multipliers) and the decomposition's rank check
// use them (algorithms.md §3 "Global cross-check").
#pragma once

#include <array>
#include <span>

#include "dyad/assur/constraints.hpp"
#include "dyad/assur/data.hpp"

namespace dyad {

struct RowTerms {
    double residual = 0.0;            ///< Φ(q) − x (drivers) or Φ(q); angle rows wrapped to (−π, π]
    std::array<double, 3> d0{};       ///< ∂Φ/∂(x, y, phi) of links[0] (zeros for ground)
    std::array<double, 3> d1{};       ///< ∂Φ/∂(x, y, phi) of links[1]
    double quadratic = 0.0;           ///< c in Φ̈ = J·q̈ + c (velocity products, no q̈)
};

/// Evaluates `row` in the state `bodies` (indexed by LinkId). `x` is the row's driver
/// coordinate (ignored for joint rows). Velocity-level-only rows (lockForce,
/// lockTorque) have residual 0.
RowTerms evaluateRow(const Mechanism& mechanism, const Row& row, std::span<const BodyState> bodies, double x);

/// The drawn-configuration value of an actuator's coordinate (angle: direction of B's
/// line minus A's line at the joint, design.md §3; slide: 0).
double drawnCoordinate(const Mechanism& mechanism, ActuatorId actuator);

}  // namespace dyad
