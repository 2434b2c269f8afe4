// Closed-form equilibrium of the driver units and class-II dyads (docs/numerics.md).
//
// Interface shared with the numeric path: a group's equilibrium is J_kkᵀ λ_k = W_k, where
// W_k is, for each body b of the group, the wrench at b's origin of everything but the
// group's own rows: applied loads and inertia minus Σ J_{r,b}ᵀ λ_r over the rows r of later
// groups that touch b (dyad::Wrench, force + moment about the body origin). The result is
// the multipliers λ of the group's rows (Plan::rows indices), in the sign convention of
// dyad/assur/equations.hpp: the generalized constraint force on a body is −J_{r,b}ᵀ λ_r.
// E.g. a revolute row pair (Φ = P on links[0] − P on links[1]) has λ = force exerted by
// links[0] on links[1]; a driver row has λ = −effort.
#pragma once

#include <Eigen/Dense>
#include <span>

#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad {

/// Solves the group's multipliers in closed form; `effective` is indexed by LinkId and
/// `multipliers` by plan row (only the group's rows are written).
Outcome solveClosedFormMultipliers(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                   std::span<const BodyState> bodies, std::span<const Wrench> effective,
                                   Eigen::VectorXd& multipliers);
/// The same with the group's layout given (e.g. plan.closedForms[g]): no cache lookup.
Outcome solveClosedFormMultipliers(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                   const ClosedFormLayout& layout, std::span<const BodyState> bodies,
                                   std::span<const Wrench> effective, Eigen::VectorXd& multipliers);

}  // namespace dyad
