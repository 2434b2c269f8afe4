// Shared pieces of the benchmarks: one configuration of "full kinematics + kinetostatics"
// through a plan. The Newton tolerance of the numeric methods is the library's own option
// (dyad/assur/kinematics.hpp, SolveOptions::tolerance; 0 = the library's default rule).
#pragma once

#include <span>
#include <vector>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"

namespace dyad::bench {

/// The motion's configurations, forward then back (so that a repeated pass never jumps).
struct Pass {
    std::vector<std::vector<double>> x, xd, xdd;
    [[nodiscard]] std::size_t size() const { return x.size(); }
};

inline std::vector<ActuatorId> motionActuators(const Mechanism& mechanism)
{
    std::vector<ActuatorId> actuators;
    for (const Driver& d : mechanism.motion().drivers) actuators.push_back(d.actuator);
    return actuators;
}

inline Pass motionPass(const Mechanism& mechanism, bool andBack = true)
{
    const Motion& motion = mechanism.motion();
    Pass pass;
    std::vector<int> order;
    for (int k = 0; k < motion.steps; ++k) order.push_back(k);
    if (andBack)
        for (int k = motion.steps - 1; k >= 0; --k) order.push_back(k);
    for (int k : order) {
        std::vector<double> x, xd, xdd;
        for (std::size_t d = 0; d < motion.drivers.size(); ++d) {
            x.push_back(motion.coordinate(d, k));
            xd.push_back(motion.drivers[d].speed);
            xdd.push_back(motion.drivers[d].acceleration);
        }
        pass.x.push_back(x);
        pass.xd.push_back(xd);
        pass.xdd.push_back(xdd);
    }
    return pass;
}

/// One method on one mechanism: plan, state, and the plan's compiled force program.
struct Runner {
    const Mechanism& mechanism;
    Plan plan;
    Data data;
    Program forces;
    ProgramState forceState;
    SolveOptions options;  ///< options.tolerance = 0: the library's default stopping rule

    Runner(const Mechanism& m, Method method, double newtonTolerance = 0.0)
        : mechanism(m),
          plan(decompose(m, motionActuators(m), method)),
          data(m, plan),
          forces(compile(m, plan)),
          forceState(forces),
          options{newtonTolerance}
    {
    }

    /// Full kinematics + kinetostatics of one configuration.
    Outcome step(std::span<const double> x, std::span<const double> xd, std::span<const double> xdd)
    {
        // One fused pass over the groups (positions, velocities, accelerations of each
        // group before the next), then the reactions in reverse order.
        if (Outcome o = solveKinematics(mechanism, plan, data, x, xd, xdd, options); !o.ok()) return o;
        return solveForces(forces, forceState, data.bodies);
    }
};

}  // namespace dyad::bench
