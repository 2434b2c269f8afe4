// Kinetostatics: body wrenches (loads, gravity, d'Alembert inertia) and the reverse-order
// equilibrium of a plan's groups, giving every joint reaction and the effort of each of
// the plan's actuators (docs/numerics.md).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <span>
#include <vector>

#include "dyad/assur/data.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/core/status.hpp"

namespace dyad {

/// A force and a moment about a body's frame origin.
struct Wrench {
    Vec2 force{0.0, 0.0};
    double moment = 0.0;
};

/// Sum of everything but the joint reactions and the actuators acting on each body, at
/// its frame origin: gravity, point forces, torques, springs and dampers and — in
/// `kinetostatic` mode — the d'Alembert inertia (−m·a_G, −I·α). `kinematic` mode gives
/// zeros. `out` is indexed by LinkId (ground's entry is unused).
void bodyWrenches(const Mechanism& mechanism, std::span<const BodyState> bodies, AnalysisMode mode,
                  std::vector<Wrench>& out);

/// The reaction at one joint, exerted by links[0] on links[1] (the README's Conventions).
struct JointReaction {
    Vec2 force{0.0, 0.0};  ///< global axes [N]
    double normal = 0.0;   ///< prismatic/slot: force·(axis turned +90°) [N]; revolute: 0
    double moment = 0.0;   ///< prismatic: couple about the `at` point [N·m]; else 0
};

/// Mass properties of one body, in its frame (precomputed by a compiled program).
struct MassTerm {
    std::uint32_t link = 0;  ///< LinkId index
    double mass = 0.0;
    Vec2 comLocal{0.0, 0.0};
    double inertia = 0.0;
};

/// bodyWrenches with the mass properties taken from `masses` instead of the mechanism's
/// links: the same result for the links listed, without lookups (the others get none).
void bodyWrenches(const Mechanism& mechanism, std::span<const BodyState> bodies, AnalysisMode mode,
                  std::span<const MassTerm> masses, std::vector<Wrench>& out);

/// Gravity and (when `inertial`) the d'Alembert inertia of one body, added to `out`:
/// force m(g − a_G) at the centre of mass, couple −I·α, reduced to the frame origin.
inline void addMassWrench(const MassTerm& term, const BodyState& body, const Vec2& gravity, bool inertial, Wrench& out)
{
    const Vec2 arm = body.turn(term.comLocal);  // G − r
    Vec2 force = term.mass * gravity;
    double moment = 0.0;
    if (inertial) {
        force -= term.mass * (body.a + body.alpha * perp(arm) - body.omega * body.omega * arm);
        moment -= term.inertia * body.alpha;
    }
    out.force += force;
    out.moment += moment + cross(arm, force);
}

/// The forces of one plan in one kinematic state (solveReactions).
struct Reactions {
    Outcome outcome;                       ///< ok, singular, dead-point...
    std::vector<Wrench> wrenches;          ///< by LinkId: every body's applied and inertia wrench (bodyWrenches)
    std::vector<JointReaction> reactions;  ///< by JointId (zeros unless outcome is ok)
    std::vector<double> efforts;           ///< by plan actuator (Plan::actuators order; zeros unless ok)
};

/// Reverse-order equilibrium of `plan`'s groups in the kinematic state `bodies` (which
/// may come from another plan's Data: the motion is the same), in `mode`. A group whose
/// equilibrium matrix is singular gives `deadPoint` when the motion's own drivers keep
/// that group regular in this state (the force plan's actuator has lost control, e.g. a
/// piston at top dead centre under a crank motion), else `singular`.
///
/// The slow convenience path: each call compiles a program for the plan (compile,
/// dyad/dynamics/program.hpp) and allocates its results. Repeated solves (sweeps) compile
/// once and call solveForces(program, state, bodies). Throws std::invalid_argument as
/// compile does, and for a body count other than the mechanism's link count.
Reactions solveReactions(const Mechanism& mechanism, const Plan& plan, std::span<const BodyState> bodies,
                         AnalysisMode mode);

}  // namespace dyad
