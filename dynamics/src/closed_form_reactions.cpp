// Temporary stub until the closed forms land.
#include "dyad/dynamics/closed_form_reactions.hpp"

namespace dyad {

Outcome solveClosedFormMultipliers(const Mechanism&, const Plan&, const Group&, std::span<const BodyState>,
                                   std::span<const Wrench>, Eigen::VectorXd&)
{
    return Outcome{StepStatus::noConvergence, "closed form", "reactions", "", 0.0};
}

}  // namespace dyad
