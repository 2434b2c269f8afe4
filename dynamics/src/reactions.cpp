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

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/linear_algebra.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/log.hpp"
#include "dyad/dynamics/closed_form_reactions.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "row_reaction.hpp"
#include "singular_groups.hpp"

namespace dyad {

ForceData::ForceData(const Mechanism& mechanism, const Plan& plan)
    : wrenches(mechanism.links().size()),
      reactions(mechanism.joints().size()),
      efforts(plan.actuators.size(), 0.0),
      multipliers(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(plan.rows.size()))),
      groups(plan.groups.size()),
      effective(mechanism.links().size()),
      rowTerms(plan.rows.size()),
      rowEvaluated(plan.rows.size(), 0)
{
    precompute(mechanism, plan);
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        const auto rows = static_cast<Eigen::Index>(plan.groups[g].rows.size());
        const auto columns = static_cast<Eigen::Index>(3 * plan.groups[g].links.size());
        GroupWorkspace& w = groups[g];
        w.jacobian.setZero(rows, columns);
        w.residual.setZero(rows);
        w.step.setZero(rows);
        w.rhs.setZero(columns);
        if (rows == columns) w.lu = Eigen::PartialPivLU<Eigen::MatrixXd>(rows);
    }
}

void ForceData::precompute(const Mechanism& mechanism, const Plan& plan)
{
    // Mass terms in group order, so that the reverse pass reads them in sequence.
    const auto massTerm = [&](std::uint32_t l) {
        const Link& link = mechanism.links()[l];
        return MassTerm{l, link.mass->mass, link.mass->com - link.origin, link.mass->inertia};
    };
    std::vector<char> inGroup(mechanism.links().size(), 0);
    massTerms.clear();
    massBegin.assign(1, 0);
    for (const Group& group : plan.groups) {
        for (const LinkId id : group.links) {
            if (id == kGround || id.index() >= mechanism.links().size() || inGroup[id.index()]) continue;
            inGroup[id.index()] = 1;
            if (mechanism.links()[id.index()].mass) massTerms.push_back(massTerm(id.index()));
        }
        massBegin.push_back(static_cast<std::uint32_t>(massTerms.size()));
    }
    outsideMassTerms.clear();
    for (std::uint32_t l = 1; l < mechanism.links().size(); ++l)
        if (!inGroup[l] && mechanism.links()[l].mass) outsideMassTerms.push_back(massTerm(l));
    rowGeometry.assign(plan.rows.size(), RowGeometry{});
    for (std::size_t r = 0; r < plan.rows.size(); ++r) {
        const Row& row = plan.rows[r];
        if ((row.kind != RowKind::pinX && row.kind != RowKind::pinY) || !row.joint) continue;
        const PointId at = mechanism.joint(*row.joint).at;
        rowGeometry[r].pin = true;
        rowGeometry[r].axis = row.kind == RowKind::pinX ? 0 : 1;
        rowGeometry[r].local0 = mechanism.local(row.links[0], at);
        rowGeometry[r].local1 = mechanism.local(row.links[1], at);
        rowGeometry[r].joint = row.joint->index();
    }
    for (std::size_t r = 0; r < plan.rows.size(); ++r) rowGeometry[r].effort = driverIndex(plan, plan.rows[r]);
    pinComponent.assign(plan.rows.size(), -1);
    for (std::size_t r = 0; r < plan.rows.size(); ++r)
        if (rowGeometry[r].pin)
            pinComponent[r] = static_cast<std::int32_t>(2 * rowGeometry[r].joint) + rowGeometry[r].axis;
    nonRevoluteJoints.clear();
    for (std::uint32_t j = 0; j < mechanism.joints().size(); ++j)
        if (mechanism.joints()[j].type != JointType::revolute) nonRevoluteJoints.push_back(j);
    earlierRows.clear();
    earlierBegin.assign(1, 0);
    for (const Group& group : plan.groups) {
        for (std::uint32_t r : group.rows) {
            if (r >= plan.rows.size()) continue;
            const Row& row = plan.rows[r];
            for (int side = 0; side < 2; ++side) {
                const LinkId link = row.links[side];
                bool inside = false;
                for (LinkId l : group.links) inside = inside || l == link;
                rowGeometry[r].earlier[side] = link != kGround && !inside;
            }
            if (rowGeometry[r].earlier[0] || rowGeometry[r].earlier[1]) earlierRows.push_back(r);
        }
        earlierBegin.push_back(static_cast<std::uint32_t>(earlierRows.size()));
    }
    builtForMechanism = &mechanism;
    builtForPlan = &plan;
    builtForMechanismSerial = mechanism.serial();
    builtForPlanSerial = plan.serial;
}

namespace {

/// evaluateRow's partials of a pin row (Φ = P on links[0] − P on links[1], one axis) from
/// the precomputed local coordinates: d0 = (e, (R0 s0)⊥·e), d1 = −(e, (R1 s1)⊥·e).
void pinPartials(const ForceData::RowGeometry& geometry, const Row& row, std::span<const BodyState> bodies,
                 RowTerms& terms)
{
    terms = RowTerms{};
    const int axis = geometry.axis;
    if (row.links[0] != kGround) {
        const Vec2 d = perp(bodies[row.links[0].index()].turn(geometry.local0));
        terms.d0 = {axis == 0 ? 1.0 : 0.0, axis == 0 ? 0.0 : 1.0, d[axis]};
    }
    if (row.links[1] != kGround) {
        const Vec2 d = perp(bodies[row.links[1].index()].turn(geometry.local1));
        terms.d1 = {axis == 0 ? -1.0 : 0.0, axis == 0 ? 0.0 : -1.0, -d[axis]};
    }
}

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

/// J_kkᵀ λ_k = W_k on the scaled block: Jsᵀ μ = D_c W, λ = D_r μ.
Outcome solveNumericMultipliers(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                std::span<const BodyState> bodies, std::span<const Wrench> effective, GroupWorkspace& w,
                                Eigen::VectorXd& multipliers)
{
    const double length = mechanism.lengthScale();
    assembleGroup(mechanism, plan, group, bodies, {}, w, true);
    w.lu.compute(w.jacobian);
    const double rcond = reciprocalCondition(w.lu, w.jacobian);  // linear_algebra.hpp: lu.rcond() without allocating
    if (!(rcond >= kSingularRcond))
        return Outcome{classifySingular(mechanism, plan, group, bodies), group.label(mechanism), "reactions", "rcond",
                       rcond};
    for (std::size_t k = 0; k < group.links.size(); ++k) {
        const Wrench& wrench = effective[group.links[k].index()];
        w.rhs.segment<3>(static_cast<Eigen::Index>(3 * k)) << wrench.force.x(), wrench.force.y(),
            wrench.moment / length;
    }
    solveWith(w.lu, w.rhs, w.step, true);  // Jsᵀ μ = rhs without allocating
    if (!w.step.allFinite())
        return Outcome{classifySingular(mechanism, plan, group, bodies), group.label(mechanism), "reactions", "rcond",
                       rcond};
    for (std::size_t i = 0; i < group.rows.size(); ++i) {
        const Row& row = plan.rows[group.rows[i]];
        multipliers[group.rows[i]] = rowScale(row, length) * w.step[static_cast<Eigen::Index>(i)];
    }
    return Outcome::success();
}

/// Adds row r's share to its joint's reaction (exerted by links[0] on links[1]) or sets its
/// actuator's effort (−λ). Called for a group's rows as soon as their multipliers are known
/// (a joint's rows all belong to one group), so the rows are walked once.
void addRowReaction(const Mechanism& mechanism, const Plan& plan, std::span<const BodyState> bodies, ForceData& out,
                    std::uint32_t r)
{
    const double lambda = out.multipliers[static_cast<Eigen::Index>(r)];
    if (const std::int32_t component = out.pinComponent[r]; component >= 0) {
        // Pin rows: λ is the force exerted by links[0] on links[1] along the row's axis.
        out.reactions[static_cast<std::size_t>(component >> 1)].force[component & 1] += lambda;
        return;
    }
    const ForceData::RowGeometry& geometry = out.rowGeometry[r];
    const Row& row = plan.rows[r];
    if (row.actuator) {
        if (geometry.effort >= 0) out.efforts[static_cast<std::size_t>(geometry.effort)] = -lambda;
        return;
    }
    if (!row.joint) return;
    JointReaction& reaction = out.reactions[row.joint->index()];
    if (!out.rowEvaluated[r]) out.rowTerms[r] = evaluateRow(mechanism, row, bodies, 0.0);
    addJointRowReaction(mechanism, mechanism.joint(*row.joint), out.rowTerms[r], bodies, lambda, reaction);
}

}  // namespace

StepStatus classifySingularGroup(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                 std::span<const BodyState> bodies)
{
    return classifySingular(mechanism, plan, group, bodies);
}

namespace {

void clear(ForceData& out)
{
    out.multipliers.setZero();
    for (JointReaction& r : out.reactions) r = JointReaction{};
    for (double& e : out.efforts) e = 0.0;
}

}  // namespace

Outcome solveReactions(const Mechanism& mechanism, const Plan& plan, std::span<const BodyState> bodies,
                       AnalysisMode mode, ForceData& out)
{
    if (out.groups.size() != plan.groups.size() ||
        out.multipliers.size() != static_cast<Eigen::Index>(plan.rows.size()) ||
        out.efforts.size() != plan.actuators.size() || out.reactions.size() != mechanism.joints().size())
        throw std::invalid_argument("solveReactions: the ForceData was not built for this plan");
    if (bodies.size() != mechanism.links().size())
        throw std::invalid_argument(
            fmt::format("solveReactions: {} body states for {} links", bodies.size(), mechanism.links().size()));
    if (out.builtForMechanism != &mechanism || out.builtForPlan != &plan ||
        out.builtForMechanismSerial != mechanism.serial() || out.builtForPlanSerial != plan.serial ||
        out.rowGeometry.size() != plan.rows.size() || out.earlierBegin.size() != plan.groups.size() + 1 ||
        out.massBegin.size() != plan.groups.size() + 1 || out.pinComponent.size() != plan.rows.size())
        out.precompute(mechanism, plan);
    clear(out);
    // The loads now (and the masses of links in no group); each group's gravity and inertia
    // when the reverse pass reaches it (one pass over the body states instead of two).
    bodyWrenches(mechanism, bodies, mode, out.outsideMassTerms, out.wrenches);
    if (out.effective.size() != out.wrenches.size() || out.rowTerms.size() != plan.rows.size() ||
        out.rowEvaluated.size() != plan.rows.size())
        throw std::invalid_argument("solveReactions: the ForceData was not built for this plan");
    std::vector<Wrench>& effective = out.effective;
    std::fill(effective.begin(), effective.end(), Wrench{});
    std::fill(out.rowEvaluated.begin(), out.rowEvaluated.end(), 0);
    const Vec2 gravity = mechanism.gravity();
    const bool weighed = mode != AnalysisMode::kinematic;
    const bool inertial = mode == AnalysisMode::kinetostatic;

    const bool cached = plan.closedForms.size() == plan.groups.size();  // Plan::closedForms filled
    for (std::size_t g = plan.groups.size(); g-- > 0;) {
        const Group& group = plan.groups[g];
        if (group.rows.size() != 3 * group.links.size())
            throw std::invalid_argument(fmt::format("group {} has {} rows for {} unknowns", group.label(mechanism),
                                                    group.rows.size(), 3 * group.links.size()));
        // W_b = the body's own wrench + what the later groups' rows exert on it (already in
        // `effective`).
        if (weighed) {
            for (std::uint32_t i = out.massBegin[g]; i < out.massBegin[g + 1]; ++i) {
                const ForceData::MassTerm& term = out.massTerms[i];
                addMassWrench(term, bodies[term.link], gravity, inertial, out.wrenches[term.link]);
            }
        }
        for (const LinkId link : group.links) {
            const Wrench& own = out.wrenches[link.index()];
            Wrench& w = effective[link.index()];
            w.force += own.force;
            w.moment += own.moment;
        }
        bool solved = false;
        if (group.solver == SolverKind::closedForm) {
            const ClosedFormLayout* layout = cached && plan.closedForms[g] ? &*plan.closedForms[g] : nullptr;
            const Outcome outcome =
                layout ? solveClosedFormMultipliers(mechanism, plan, group, *layout, bodies, effective, out.multipliers)
                       : solveClosedFormMultipliers(mechanism, plan, group, bodies, effective, out.multipliers);
            solved = outcome.ok();
            if (!solved)
                logger()->debug("closed-form reactions of {}: {}; solving numerically", group.label(mechanism),
                                describe(outcome));
        }
        if (!solved) {
            const Outcome outcome =
                solveNumericMultipliers(mechanism, plan, group, bodies, effective, out.groups[g], out.multipliers);
            if (!outcome.ok()) {
                clear(out);
                return outcome;
            }
        }
        // The rows' reactions on the earlier bodies they touch (precompute(): which rows, which sides).
        for (std::uint32_t i = out.earlierBegin[g]; i < out.earlierBegin[g + 1]; ++i) {
            const std::uint32_t r = out.earlierRows[i];
            const double lambda = out.multipliers[r];
            const Row& row = plan.rows[r];
            const ForceData::RowGeometry& geometry = out.rowGeometry[r];
            RowTerms terms;
            if (geometry.pin) {
                pinPartials(geometry, row, bodies, terms);  // not kept: addRowReaction does not need it
            }
            else {
                terms = evaluateRow(mechanism, row, bodies, 0.0);
                out.rowTerms[r] = terms;  // for addRowReaction
                out.rowEvaluated[r] = 1;
            }
            for (int side = 0; side < 2; ++side) {
                if (!geometry.earlier[side]) continue;
                const auto& d = side == 0 ? terms.d0 : terms.d1;
                Wrench& w = effective[row.links[side].index()];
                w.force -= lambda * Vec2(d[0], d[1]);
                w.moment -= lambda * d[2];
            }
        }
        // Each row's joint reaction or actuator effort (a non-finite λ: the group is singular;
        // what was added above is cleared).
        for (std::uint32_t r : group.rows) {
            if (!std::isfinite(out.multipliers[r])) {
                clear(out);
                return Outcome{StepStatus::singular, group.label(mechanism), "reactions", "multiplier", 0.0};
            }
            addRowReaction(mechanism, plan, bodies, out, r);  // its joint's reaction or its actuator's effort
        }
    }

    // Normal forces of the prismatic and slot joints, from their final reactions.
    for (const std::uint32_t j : out.nonRevoluteJoints) {
        const Joint& joint = mechanism.joints()[j];
        const Vec2 normal = bodies[joint.links[0].index()].turn(perp(joint.axis));
        out.reactions[j].normal = out.reactions[j].force.dot(normal);
    }
    return Outcome::success();
}

}  // namespace dyad
