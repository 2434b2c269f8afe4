// Conditioning and non-conditioning joints (the paper §2.2; docs/theory.md).
#pragma once

#include <span>
#include <vector>

#include "dyad/assur/plan.hpp"

namespace dyad {

struct ConditioningSet {
    std::vector<ActuatorId> actuators;  ///< the actuator (or pair) this set is for
    std::vector<LinkId> actedLinks;     ///< bodies the actuators act on (ground excluded)
    std::vector<JointId> conditioning;  ///< reactions that may depend on the actuator
    std::vector<JointId>
        nonConditioning;  ///< not conditioned by these actuators (invariance belongs to a pair: pairConditioning)
};

/// For one plan: the joints of the groups that hold a body acted on by any of `acted`
/// actuators (or their locked rows), and of every group those depend on.
ConditioningSet conditioning(const Mechanism& mechanism, const Plan& plan, std::span<const ActuatorId> acted);

/// The bodies an actuator acts on (both ends; ground excluded).
std::vector<LinkId> actedLinks(const Mechanism& mechanism, ActuatorId actuator);

/// Pair rule (docs/theory.md): a joint is predicted invariant between the plans of
/// actuators a and b only if it lies outside Down(S_ab) in both plans, where S_ab are
/// the groups holding a body acted on by either actuator. Returns the joints predicted
/// to differ (conditioning for the pair), sorted by id.
std::vector<JointId> pairConditioning(const Mechanism& mechanism, const Plan& planA, const Plan& planB, ActuatorId a,
                                      ActuatorId b);

/// Pair rule for actuator sets (n DOF, docs/theory.md): S12 = the groups of each
/// plan that hold a body acted on by any actuator of either set (or a locked row of one);
/// a joint is predicted invariant only if it lies outside Down(S12) in both plans. Returns
/// the joints predicted to differ, sorted by id. With one actuator per set this is the
/// overload above.
std::vector<JointId> pairConditioning(const Mechanism& mechanism, const Plan& planA, const Plan& planB,
                                      std::span<const ActuatorId> setA, std::span<const ActuatorId> setB);

}  // namespace dyad
