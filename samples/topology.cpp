// The graph layer in thirty lines: decompose the four-bar with each of its actuators
// and print the groups in solving order and the conditioning joints.
//   topology [MODEL]   (default: samples/fourbar.yaml)
#include <dyad/assur/conditioning.hpp>
#include <dyad/core/load.hpp>
#include <fmt/format.h>

int main(int argc, char** argv)
{
    const dyad::Mechanism mechanism = dyad::loadMechanism(argc > 1 ? argv[1] : DYAD_DEFAULT_SAMPLE);
    for (std::uint32_t a = 0; a < mechanism.actuators().size(); ++a) {
        const dyad::ActuatorId actuator{a};
        const dyad::ActuatorId actuators[] = {actuator};
        const dyad::Plan plan = dyad::decompose(mechanism, actuators);  // once per actuator
        fmt::print("actuator {}:\n", mechanism.actuator(actuator).name);
        for (const dyad::Group& group : plan.groups)
            fmt::print("  {} ({})\n", group.label(mechanism), dyad::toString(group.solver));
        const dyad::ConditioningSet set = dyad::conditioning(mechanism, plan, actuators);
        std::string conditioning, free;
        for (dyad::JointId j : set.conditioning) conditioning += " " + mechanism.joint(j).name;
        for (dyad::JointId j : set.nonConditioning) free += " " + mechanism.joint(j).name;
        fmt::print("  conditioning:{}\n  non-conditioning:{}\n", conditioning, free);
    }
    return 0;
}
