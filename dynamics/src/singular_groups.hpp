// Shared by the plan's reactions and the compiled programs (not installed).
#pragma once

#include <span>

#include "dyad/assur/data.hpp"
#include "dyad/core/status.hpp"

namespace dyad {

/// A singular group of a force plan: deadPoint when the motion's own drivers keep the
/// mechanism regular in this state (the plan's actuators cannot hold it), else singular;
/// without a usable motion, deadPoint when the group holds a driver row.
StepStatus classifySingularGroup(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                 std::span<const BodyState> bodies);

}  // namespace dyad
