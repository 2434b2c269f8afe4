// Reverse-order equilibrium of a plan's groups (docs/numerics.md): with the rows ordered
// by group, Φ_qᵀ is block upper-triangular, so the multipliers follow by back
// substitution, J_kkᵀ λ_k = W_k with W_b = Q*_b − Σ_{rows r of later groups touching b}
// J_{r,b}ᵀ λ_r. The generalized constraint force of row r on body b is −J_{r,b}ᵀ λ_r
// (dyad/assur/equations.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "dyad/assur/constraints.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"
#include "singular_groups.hpp"

namespace dyad {

namespace {

bool holdsDriver(const Plan& plan, const Group& group)
{
    for (std::uint32_t r : group.rows)
        if (plan.rows[r].actuator) return true;
    return false;
}

/// Whether the mechanism with its motion's drivers locked is regular in this state (its
/// whole scaled Jacobian), or nullopt when that system is not square.
std::optional<bool> motionRegular(const Mechanism& mechanism, std::span<const BodyState> bodies)
{
    std::vector<ActuatorId> drivers;
    for (const Driver& d : mechanism.motion().drivers) drivers.push_back(d.actuator);
    Plan motion;
    motion.actuators = drivers;
    motion.rows = constraintRows(mechanism, drivers);
    if (drivers.empty() || motion.rows.size() != 3 * mechanism.movingLinkCount()) return std::nullopt;
    Group all;
    for (std::uint32_t l = 1; l < mechanism.links().size(); ++l) all.links.push_back(LinkId{l});
    for (std::uint32_t r = 0; r < motion.rows.size(); ++r) all.rows.push_back(r);
    GroupWorkspace w;
    const auto n = static_cast<Eigen::Index>(motion.rows.size());
    w.jacobian.setZero(n, n);
    w.residual.setZero(n);
    assembleGroup(mechanism, motion, all, bodies, {}, w, true);
    w.lu.compute(w.jacobian);
    return w.lu.rcond() >= kSingularRcond;
}

/// A singular group of a force plan: if the motion itself is regular here, the plan's
/// actuators cannot hold it (their rate vanishes: dead point), else the configuration is
/// a singularity of the motion. Without a usable motion: dead point when the group holds
/// a driver row.
StepStatus classifySingular(const Mechanism& mechanism, const Plan& plan, const Group& group,
                            std::span<const BodyState> bodies)
{
    const std::optional<bool> regular = motionRegular(mechanism, bodies);
    if (regular) return *regular ? StepStatus::deadPoint : StepStatus::singular;
    return holdsDriver(plan, group) ? StepStatus::deadPoint : StepStatus::singular;
}

}  // namespace

StepStatus classifySingularGroup(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                 std::span<const BodyState> bodies)
{
    return classifySingular(mechanism, plan, group, bodies);
}

Reactions solveReactions(const Mechanism& mechanism, const Plan& plan, std::span<const BodyState> bodies,
                         AnalysisMode mode)
{
    if (bodies.size() != mechanism.links().size())
        throw std::invalid_argument(
            fmt::format("solveReactions: {} body states for {} links", bodies.size(), mechanism.links().size()));
    Outputs outputs;
    outputs.mode = mode;
    const Program program = compile(mechanism, plan, outputs);
    ProgramState state(program);
    Reactions result;
    result.outcome = solveForces(program, state, bodies);
    bodyWrenches(mechanism, bodies, mode, result.wrenches);
    result.reactions.assign(state.reactions().begin(), state.reactions().end());
    result.efforts.assign(state.efforts().begin(), state.efforts().end());
    return result;
}

}  // namespace dyad
