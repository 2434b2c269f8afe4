// Conditioning and non-conditioning joints in the DAG form of docs/theory.md (the
// seed paper §2.2): the groups holding the acted bodies, closed under "uses".
#include "dyad/assur/conditioning.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <set>
#include <stdexcept>

#include "dyad/assur/equations.hpp"
#include "dyad/core/log.hpp"

namespace dyad {
namespace {

void checkPlan(const Mechanism& mechanism, const Plan& plan)
{
    if (plan.groupOfLink.size() != mechanism.links().size())
        throw std::invalid_argument("conditioning: the plan was not made for this mechanism (link count differs)");
}

/// S: the groups holding a body in `acted` or a row of an actuator in `actuators`.
std::vector<bool> seedGroups(const Plan& plan, std::span<const LinkId> acted, std::span<const ActuatorId> actuators)
{
    std::vector<bool> chosen(plan.groups.size(), false);
    for (LinkId l : acted) {
        if (l.index() >= plan.groupOfLink.size())
            throw std::out_of_range(fmt::format("conditioning: no link with index {}", l.index()));
        const int g = plan.groupOfLink[l.index()];
        if (g >= 0) chosen[static_cast<std::size_t>(g)] = true;
    }
    for (std::size_t g = 0; g < plan.groups.size(); ++g)
        for (ActuatorId a : plan.groups[g].drivers)
            if (std::find(actuators.begin(), actuators.end(), a) != actuators.end()) chosen[g] = true;
    return chosen;
}

/// Down(S) = S ∪ every group reachable along dependsOn. Groups only use earlier groups, so
/// one backward sweep closes the set.
std::vector<bool> downClosure(const Plan& plan, std::vector<bool> chosen)
{
    for (std::size_t k = plan.groups.size(); k-- > 0;) {
        if (!chosen[k]) continue;
        for (std::uint32_t used : plan.groups[k].dependsOn) {
            if (used >= plan.groups.size())
                throw std::invalid_argument("conditioning: a group depends on a group that does not exist");
            chosen[used] = true;
        }
    }
    // dependsOn normally points backwards; close again in case a plan was built otherwise.
    bool changed = true;
    while (changed) {
        changed = false;
        for (std::size_t k = 0; k < plan.groups.size(); ++k)
            if (chosen[k])
                for (std::uint32_t used : plan.groups[k].dependsOn)
                    if (!chosen[used]) chosen[used] = changed = true;
    }
    return chosen;
}

/// Joints with any row owned by a chosen group.
std::set<JointId> jointsOf(const Plan& plan, const std::vector<bool>& chosen)
{
    std::set<JointId> joints;
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        if (!chosen[g]) continue;
        for (std::uint32_t r : plan.groups[g].rows) {
            if (r >= plan.rows.size())
                throw std::invalid_argument("conditioning: a group owns a row that does not exist");
            if (plan.rows[r].joint) joints.insert(*plan.rows[r].joint);
        }
    }
    return joints;
}

/// Largest Down(S) (in moving bodies) for which the removal test below is run; above it
/// the DAG answer is kept (a superset of the exact one, never missing a conditioning joint).
constexpr std::size_t kMaxRemovalBodies = 200;

/// The paper's definition checked on the DAG rule's candidates (docs/theory.md): a joint
/// of Down(S) conditions the acted bodies only if removing its rows, with the plan's
/// actuators still locked, frees a velocity of an acted body. For Assur groups the DAG
/// rule is exact; it over-predicts when an acted body is fixed through angle-only rows
/// (a body's rotation passed on by a chain of prismatic joints), where a joint of the
/// group can go without moving the acted body.
///
/// Down(S) is a union of whole groups, so its scaled Jacobian J (rows of Down(S), columns
/// of its bodies, at the drawn configuration) is square and regular (decompose() checked
/// every group there). Without joint j's rows r the remaining rows are independent and
/// their null space is spanned by the columns J⁻¹e_r (J·J⁻¹e_r vanishes on every other
/// row): one LU of J, then two solves per joint. The joint is conditioning when the
/// orthonormalised null space has a component above 1e-8 on an acted body's coordinates.
/// Candidates are only ever removed; a singular J keeps them all.
std::set<JointId> confirmByRemoval(const Mechanism& mechanism, const Plan& plan, const std::vector<bool>& chosen,
                                   std::set<JointId> candidates, std::span<const LinkId> acted)
{
    std::vector<int> column(mechanism.links().size(), -1);
    int columns = 0;
    std::vector<std::uint32_t> rows;
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        if (!chosen[g]) continue;
        for (LinkId l : plan.groups[g].links) column[l.index()] = 3 * columns++;
        rows.insert(rows.end(), plan.groups[g].rows.begin(), plan.groups[g].rows.end());
    }
    if (static_cast<std::size_t>(columns) > kMaxRemovalBodies || rows.size() != 3 * static_cast<std::size_t>(columns)) {
        logger()->debug("conditioning: Down(S) holds {} bodies and {} rows: the DAG rule's joints are kept unchecked",
                        columns, rows.size());
        return candidates;
    }
    for (LinkId l : acted)
        if (column[l.index()] < 0) return candidates;  // an acted body outside Down(S): keep the DAG answer
    std::vector<BodyState> bodies(mechanism.links().size());
    for (std::size_t l = 0; l < bodies.size(); ++l) bodies[l].r = mechanism.links()[l].origin;
    const double length = mechanism.lengthScale();
    const auto n = static_cast<Eigen::Index>(rows.size());
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const Row& row = plan.rows[rows[static_cast<std::size_t>(i)]];
        const RowTerms terms = evaluateRow(mechanism, row, bodies, 0.0);
        const double scale = row.angleType() ? length : 1.0;
        for (int side = 0; side < 2; ++side) {
            const LinkId link = row.links[side];
            if (link == kGround || column[link.index()] < 0) continue;
            const auto c = static_cast<Eigen::Index>(column[link.index()]);
            const auto& d = side == 0 ? terms.d0 : terms.d1;
            J(i, c) += scale * d[0];
            J(i, c + 1) += scale * d[1];
            J(i, c + 2) += scale * d[2] / length;
        }
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
    if (!(lu.rcond() >= 1e-12)) {
        logger()->debug(
            "conditioning: Down(S)'s Jacobian is singular at the drawing (rcond {:.3g}): the DAG rule's "
            "joints are kept unchecked",
            lu.rcond());
        return candidates;
    }
    std::set<JointId> confirmed;
    for (JointId joint : candidates) {
        std::vector<Eigen::Index> removed;
        for (Eigen::Index i = 0; i < n; ++i) {
            const Row& row = plan.rows[rows[static_cast<std::size_t>(i)]];
            if (row.joint && *row.joint == joint) removed.push_back(i);
        }
        if (removed.empty()) continue;  // no row in Down(S): nothing to free
        Eigen::MatrixXd unit = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(removed.size()));
        for (std::size_t k = 0; k < removed.size(); ++k) unit(removed[k], static_cast<Eigen::Index>(k)) = 1.0;
        const Eigen::MatrixXd freed = lu.solve(unit);  // a basis of the null space without the joint
        const Eigen::HouseholderQR<Eigen::MatrixXd> qr(freed);
        const Eigen::MatrixXd basis = qr.householderQ() * Eigen::MatrixXd::Identity(n, freed.cols());
        double moved = 0.0;
        for (LinkId l : acted) moved = std::max(moved, basis.middleRows(column[l.index()], 3).norm());
        if (moved > 1e-8)
            confirmed.insert(joint);
        else
            logger()->debug("conditioning: removing joint '{}' leaves the acted bodies fixed: non-conditioning",
                            mechanism.joint(joint).name);
    }
    return confirmed;
}

/// The conditioning joints of one plan for the acted bodies `acted` of `actuators`: the DAG
/// rule's joints, confirmed by removal.
std::set<JointId> conditioningJoints(const Mechanism& mechanism, const Plan& plan, std::span<const LinkId> acted,
                                     std::span<const ActuatorId> actuators)
{
    const std::vector<bool> chosen = downClosure(plan, seedGroups(plan, acted, actuators));
    return confirmByRemoval(mechanism, plan, chosen, jointsOf(plan, chosen), acted);
}

std::vector<LinkId> actedUnion(const Mechanism& mechanism, std::span<const ActuatorId> actuators)
{
    std::set<LinkId> links;
    for (ActuatorId a : actuators)
        for (LinkId l : actedLinks(mechanism, a)) links.insert(l);
    return {links.begin(), links.end()};
}

}  // namespace

std::vector<LinkId> actedLinks(const Mechanism& mechanism, ActuatorId actuator)
{
    if (actuator.index() >= mechanism.actuators().size())
        throw std::out_of_range(fmt::format("actedLinks: no actuator with index {}", actuator.index()));
    const Actuator& a = mechanism.actuator(actuator);
    std::array<LinkId, 2> ends{};
    switch (a.type) {
    case ActuatorType::angle:
    case ActuatorType::slide: ends = mechanism.joint(a.joint).links; break;
    case ActuatorType::distance: ends = a.links; break;
    case ActuatorType::orientation:
    case ActuatorType::force:
    case ActuatorType::torque: ends = {a.link, a.link}; break;
    }
    std::vector<LinkId> links;
    for (LinkId l : ends)
        if (l != kGround && std::find(links.begin(), links.end(), l) == links.end()) links.push_back(l);
    std::sort(links.begin(), links.end());
    return links;
}

ConditioningSet conditioning(const Mechanism& mechanism, const Plan& plan, std::span<const ActuatorId> acted)
{
    checkPlan(mechanism, plan);
    ConditioningSet set;
    set.actuators.assign(acted.begin(), acted.end());
    set.actedLinks = actedUnion(mechanism, acted);
    const std::set<JointId> joints = conditioningJoints(mechanism, plan, set.actedLinks, acted);
    set.conditioning.assign(joints.begin(), joints.end());
    for (std::uint32_t j = 0; j < mechanism.joints().size(); ++j)
        if (!joints.count(JointId{j})) set.nonConditioning.push_back(JointId{j});
    return set;
}

std::vector<JointId> pairConditioning(const Mechanism& mechanism, const Plan& planA, const Plan& planB, ActuatorId a,
                                      ActuatorId b)
{
    const std::array<ActuatorId, 1> setA{a}, setB{b};
    return pairConditioning(mechanism, planA, planB, setA, setB);
}

std::vector<JointId> pairConditioning(const Mechanism& mechanism, const Plan& planA, const Plan& planB,
                                      std::span<const ActuatorId> setA, std::span<const ActuatorId> setB)
{
    checkPlan(mechanism, planA);
    checkPlan(mechanism, planB);
    // Every actuator of either set: its acted bodies must stay still in the virtual motion
    // that removing an invariant joint frees (docs/theory.md).
    std::vector<ActuatorId> both(setA.begin(), setA.end());
    for (ActuatorId id : setB)
        if (std::find(both.begin(), both.end(), id) == both.end()) both.push_back(id);
    const std::vector<LinkId> acted = actedUnion(mechanism, both);
    std::set<JointId> joints = conditioningJoints(mechanism, planA, acted, both);
    const std::set<JointId> inB = conditioningJoints(mechanism, planB, acted, both);
    joints.insert(inB.begin(), inB.end());
    return {joints.begin(), joints.end()};
}

}  // namespace dyad
