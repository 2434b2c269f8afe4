// Kinetostatics: body wrenches (loads, gravity, d'Alembert inertia) and the reverse-order
// equilibrium of a plan's groups, giving every joint reaction and the effort of each of
// the plan's actuators (docs/numerics.md).
#pragma once

#include <Eigen/Dense>
#include <array>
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

/// Buffers for the reactions of one plan (the "force plan" of an actuator set).
class ForceData {
public:
    ForceData(const Mechanism& mechanism, const Plan& plan);

    std::vector<Wrench> wrenches;          ///< by LinkId
    std::vector<JointReaction> reactions;  ///< by JointId
    std::vector<double> efforts;           ///< by plan actuator (Plan::actuators order)
    Eigen::VectorXd multipliers;           ///< by plan row
    std::vector<GroupWorkspace> groups;    ///< by group index

    // Scratch of solveReactions (kept here so that a solve does not allocate).
    std::vector<Wrench> effective;   ///< by LinkId: body wrenches plus the later groups' reactions
    std::vector<RowTerms> rowTerms;  ///< by plan row: the row's derivatives at the current state
    std::vector<char> rowEvaluated;  ///< by plan row: rowTerms[r] is valid for this solve

    /// Mass properties of one body, in its frame (precomputed for bodyWrenches).
    struct MassTerm {
        std::uint32_t link = 0;  ///< LinkId index
        double mass = 0.0;
        Vec2 comLocal{0.0, 0.0};
        double inertia = 0.0;
    };
    /// What solveReactions needs of a plan row without looking it up: pin rows (pinX/pinY)
    /// with the joint point's local coordinates on both links.
    struct RowGeometry {
        bool pin = false;
        int axis = 0;  ///< 0 pinX, 1 pinY
        Vec2 local0{0.0, 0.0}, local1{0.0, 0.0};
        /// By side: the row touches an earlier body there (not ground, not in the row's group).
        std::array<bool, 2> earlier{false, false};
        int effort = -1;          ///< an actuator's row: its index in Plan::actuators (−λ is its effort)
        std::uint32_t joint = 0;  ///< pin rows: the joint's index
    };
    /// Every link with a mass, ordered by group: group g's are massTerms[massBegin[g] ..
    /// massBegin[g + 1]) (solveReactions adds them when it reaches the group).
    std::vector<MassTerm> massTerms;
    std::vector<std::uint32_t> massBegin;
    /// The moving links with a mass in no group of the plan (a plan built by hand may leave
    /// some out): their wrenches are added with the loads, so `wrenches` holds every body's.
    std::vector<MassTerm> outsideMassTerms;
    std::vector<RowGeometry> rowGeometry;  ///< by plan row
    /// By plan row: a pin row's reaction component, 2·joint + axis (its λ is that component
    /// of the joint's reaction); −1 for every other row. Compact, for the per-row pass.
    std::vector<std::int32_t> pinComponent;
    /// The rows of group g that touch an earlier body are earlierRows[earlierBegin[g] ..
    /// earlierBegin[g + 1]) (the back substitution's only work besides the group solve).
    std::vector<std::uint32_t> earlierRows;
    std::vector<std::uint32_t> earlierBegin;
    std::vector<std::uint32_t> nonRevoluteJoints;  ///< joints with a normal force to report
    const Mechanism* builtForMechanism = nullptr;  ///< what the precomputed terms describe
    const Plan* builtForPlan = nullptr;            ///< (compared by address, never dereferenced,
    std::uint64_t builtForMechanismSerial = 0;     ///<  and by serial number: another object
    std::uint64_t builtForPlanSerial = 0;          ///<  may live at a destroyed one's address)

    /// (Re)computes massTerms and rowGeometry (pin geometry, and which sides of each row touch
    /// earlier groups); solveReactions calls it when it is given
    /// another mechanism or plan than the ones this ForceData was built (or last used) for.
    void precompute(const Mechanism& mechanism, const Plan& plan);
};

/// bodyWrenches with the mass properties taken from `masses` (ForceData::massTerms) instead
/// of the mechanism's links: the same result, without lookups.
void bodyWrenches(const Mechanism& mechanism, std::span<const BodyState> bodies, AnalysisMode mode,
                  std::span<const ForceData::MassTerm> masses, std::vector<Wrench>& out);

/// Gravity and (when `inertial`) the d'Alembert inertia of one body, added to `out`:
/// force m(g − a_G) at the centre of mass, couple −I·α, reduced to the frame origin.
inline void addMassWrench(const ForceData::MassTerm& term, const BodyState& body, const Vec2& gravity, bool inertial,
                          Wrench& out)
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

/// Reverse-order equilibrium of `plan`'s groups in the kinematic state `bodies` (which
/// may come from another plan's Data: the motion is the same). Fills reactions and
/// efforts; a group whose equilibrium matrix is singular returns `deadPoint` when the
/// motion's own drivers keep that group regular in this state (the force plan's
/// actuator has lost control, e.g. a piston at top dead centre under a crank motion),
/// else `singular`.
Outcome solveReactions(const Mechanism& mechanism, const Plan& plan, std::span<const BodyState> bodies,
                       AnalysisMode mode, ForceData& out);

}  // namespace dyad
