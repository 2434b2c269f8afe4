// Shared pieces of the benchmarks: one configuration of "full kinematics + kinetostatics"
// through a plan, and a Newton driver with a chosen tolerance.
//
// The library's numeric group solver (assur/src/kinematics.cpp, solveNumericPositions)
// has a fixed stopping rule (‖Φ‖ ≤ 1e-13·scale, then iterate while the step shrinks) and
// no tolerance option. To chart speed against accuracy, `newtonPositions` below runs
// plain Newton on the library's own group blocks (assembleGroup, the group's LU in Data)
// with a stopping tolerance ‖Φs‖ ≤ tol·L; the velocities, accelerations and reactions are
// then the library's (they reuse the LU left in Data at the converged positions).
#pragma once

#include <cmath>
#include <span>
#include <vector>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad::bench {

/// Plain Newton on every numeric group (closed-form groups: the library's closed form),
/// stopping when the scaled residual is at most tol·L. At most 50 iterations per group.
inline Outcome newtonPositions(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x,
                               double tolerance)
{
    const double length = mechanism.lengthScale();
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        const Group& group = plan.groups[g];
        if (group.solver == SolverKind::closedForm) {
            const Outcome outcome = solveClosedFormPositions(mechanism, plan, group, data.bodies, x);
            if (!outcome.ok()) return outcome;
            continue;
        }
        GroupWorkspace& w = data.groups[g];
        for (int iteration = 0;; ++iteration) {
            assembleGroup(mechanism, plan, group, data.bodies, x, w, true);
            w.lu.compute(w.jacobian);  // kept: the velocity and acceleration solves reuse it
            if (w.residual.norm() <= tolerance * length) break;
            if (iteration == 50 || !w.residual.allFinite())
                return Outcome{StepStatus::noConvergence, "bench", "position", "residual", w.residual.norm()};
            w.step = w.lu.solve(w.residual);
            unscaleColumns(w.step, length);
            for (std::size_t k = 0; k < group.links.size(); ++k) {
                BodyState& b = data.bodies[group.links[k].index()];
                const auto i = static_cast<Eigen::Index>(3 * k);
                b.r -= Vec2(w.step[i], w.step[i + 1]);
                b.setAngle(b.phi - w.step[i + 2]);
            }
        }
    }
    data.x.assign(x.begin(), x.end());
    return Outcome::success();
}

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

/// One method on one mechanism: plan, state and force buffers.
struct Runner {
    const Mechanism& mechanism;
    Plan plan;
    Data data;
    ForceData force;
    double tolerance = 0.0;  ///< 0: the library's own position solve; else newtonPositions

    Runner(const Mechanism& m, Method method, double newtonTolerance = 0.0)
        : mechanism(m),
          plan(decompose(m, motionActuators(m), method)),
          data(m, plan),
          force(m, plan),
          tolerance(newtonTolerance)
    {
    }

    /// Full kinematics + kinetostatics of one configuration.
    Outcome step(std::span<const double> x, std::span<const double> xd, std::span<const double> xdd)
    {
        Outcome outcome = tolerance > 0.0 ? newtonPositions(mechanism, plan, data, x, tolerance)
                                          : solvePositions(mechanism, plan, data, x);
        if (!outcome.ok()) return outcome;
        outcome = solveVelocities(mechanism, plan, data, xd);
        if (!outcome.ok()) return outcome;
        outcome = solveAccelerations(mechanism, plan, data, xdd);
        if (!outcome.ok()) return outcome;
        return solveReactions(mechanism, plan, data.bodies, mechanism.analysis(), force);
    }
};

}  // namespace dyad::bench
