// Test helpers shared by the fuzz harness and the bad-input / honesty tests: a copy of a
// mechanism with its motion cut short, and the motion's actuators.
#pragma once

#include <utility>
#include <vector>

#include "dyad/core/mechanism.hpp"

namespace dyad::testing {

/// The mechanism's model with the motion cut to at most `steps` steps (same start, same
/// step length), so that one evaluation of any model stays cheap.
inline Mechanism withAtMostSteps(const Mechanism& m, int steps)
{
    MechanismSpec spec;
    spec.name = m.name();
    spec.sourceFile = m.sourceFile();
    spec.gravity = m.gravity();
    spec.points.assign(m.points().begin(), m.points().end());
    spec.links.assign(m.links().begin(), m.links().end());
    spec.joints.assign(m.joints().begin(), m.joints().end());
    spec.actuators.assign(m.actuators().begin(), m.actuators().end());
    spec.loads.assign(m.loads().begin(), m.loads().end());
    spec.motion = m.motion();
    spec.analysis = m.analysis();
    if (spec.motion.steps > steps) {
        for (std::size_t d = 0; d < spec.motion.drivers.size(); ++d)
            spec.motion.drivers[d].to = m.motion().coordinate(d, steps - 1);
        spec.motion.steps = steps;
    }
    return Mechanism(std::move(spec));
}

/// The actuators whose coordinates the motion prescribes, in the motion's order.
inline std::vector<ActuatorId> motionActuators(const Mechanism& m)
{
    std::vector<ActuatorId> ids;
    for (const Driver& d : m.motion().drivers) ids.push_back(d.actuator);
    return ids;
}

}  // namespace dyad::testing
