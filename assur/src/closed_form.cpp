// Temporary stub until the closed forms land: no group has a closed form yet, so every
// group is solved numerically.
#include "dyad/assur/closed_form.hpp"

namespace dyad {

bool hasClosedForm(const Mechanism&, const Plan&, const Group&) { return false; }
int closedFormBranch(const Mechanism&, const Plan&, const Group&) { return 1; }
Outcome solveClosedFormPositions(const Mechanism&, const Plan&, const Group& , std::span<BodyState>,
                                 std::span<const double>)
{
    return Outcome{StepStatus::noConvergence, "closed form", "position", "", 0.0};
}
Outcome solveClosedFormVelocities(const Mechanism&, const Plan&, const Group&, std::span<BodyState>,
                                  std::span<const double>)
{
    return Outcome{StepStatus::noConvergence, "closed form", "velocity", "", 0.0};
}
Outcome solveClosedFormAccelerations(const Mechanism&, const Plan&, const Group&, std::span<BodyState>,
                                     std::span<const double>)
{
    return Outcome{StepStatus::noConvergence, "closed form", "acceleration", "", 0.0};
}

}  // namespace dyad
