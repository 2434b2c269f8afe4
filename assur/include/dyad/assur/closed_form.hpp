// Closed-form kinematics of the driver units and class-II dyads (docs/numerics.md).
//
// Group contract (set by decompose()): for a dyad, Group::links = {i, j} where i carries
// the external joint named by the kind's first letter, the middle letter is the
// internal joint between i and j, and j carries the external joint of the last letter;
// Group::externalJoints = {joint on i, joint on j}, Group::internalJoints = {joint i–j}.
// For crank/slider/unit: links = {b}. The group's rows are Group::rows (3 per body).
//
// The closed forms read the structure off the group's rows themselves (closedFormLayout),
// so a dyad whose links come in the mirrored order (RRP given as PRR) is solved too.
// decompose() derives each closed-form group's layout once and keeps it in the plan
// (Plan::closedForms); a solve then reads only that layout and the body states.
//
// Conventions of the solvers here:
// - Known bodies (earlier groups) are read from `bodies`; only the group's bodies are written.
// - Angles stay unwrapped: a body whose rotation comes out as direction cosines (c, s) gets
//   phi = phi_previous + atan2(sin δ, cos δ) of the rotation δ from its previous state
//   (one atan2 per body, continuous as long as a step turns a body by less than π); a body
//   turned by a driver gets phi straight from the (unwrapped) coordinate; a body held
//   parallel to a known one copies its phi, c, s.
// - Failures are Outcome values (never NaN, never exceptions): `cannotAssemble` when a
//   discriminant is below −ε·L² (ε = kClosedFormEpsilon, measure "discriminant h²/L²"),
//   `singular` when it is within ±ε·L² (the toggle: the state is set to the clamped
//   configuration h = 0) or when the 2×2 velocity matrix has |sine| ≤ kClosedFormSingularSine
//   (measure "transmission sine"). On cannotAssemble the group's bodies are left as they were.
// - Calling a solver for a group without a closed form returns `noConvergence` (measure
//   "no closed form"), so a caller falls back to the numeric solver.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "dyad/assur/data.hpp"
#include "dyad/core/status.hpp"

namespace dyad {

/// True if `group` can be solved by the closed forms here (kind and row pattern).
bool hasClosedForm(const Mechanism& mechanism, const Plan& plan, const Group& group);

/// The assembly mode σ (±1) of a closed-form group, read off the drawn configuration.
int closedFormBranch(const Mechanism& mechanism, const Plan& plan, const Group& group);

/// Positions of the group's bodies for driver coordinates `x` (by plan actuator), with the
/// earlier groups' bodies known in `bodies`.
Outcome solveClosedFormPositions(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                 std::span<BodyState> bodies, std::span<const double> x);
Outcome solveClosedFormVelocities(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                  std::span<BodyState> bodies, std::span<const double> xd);
Outcome solveClosedFormAccelerations(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                     std::span<BodyState> bodies, std::span<const double> xdd);
/// The same with the group's layout given (e.g. plan.closedForms[g]): no cache lookup.
Outcome solveClosedFormPositions(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                 const ClosedFormLayout& layout, std::span<BodyState> bodies,
                                 std::span<const double> x);
Outcome solveClosedFormVelocities(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                  const ClosedFormLayout& layout, std::span<BodyState> bodies,
                                  std::span<const double> xd);
Outcome solveClosedFormAccelerations(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                     const ClosedFormLayout& layout, std::span<BodyState> bodies,
                                     std::span<const double> xdd);

/// How the position solve of a closed-form group sets the angle phi of one of its bodies
/// (the Conventions above). Its r, c and s follow from the known bodies' r, c, s and the
/// driver value alone; phi also depends on the body's previous state when it is `turned`.
struct ClosedFormAngle {
    enum class Rule {
        turned,  ///< from direction cosines: phi = turnedAngle(the previous phi, c, s; the new c, s)
        driven,  ///< phi = phi of `from` (the reference) + sign·(x − offset); c, s from phi
        copied,  ///< phi, c, s of `from` (a known body, or one set before in the same solve)
    };
    Rule rule = Rule::turned;
    LinkId body;
    LinkId from;
};

/// The rules of the group's bodies in the order its position solve sets them (one or two
/// entries; none for a kind without a closed form).
std::vector<ClosedFormAngle> closedFormAngles(const Plan& plan, const ClosedFormLayout& layout);

/// The unwrapped angle of a body turned from the state (phi0, c0, s0) to the direction
/// cosines (c, s) (normalised): phi0 + atan2(sin δ, cos δ) of the turn δ, as
/// atan(sin δ / cos δ) where cos δ > 0 (a step turns a body by far less than π/2, and there
/// it is the same angle within an ulp at a fraction of glibc's atan2 cost).
inline double turnedAngle(double phi0, double c0, double s0, double c, double s)
{
    const double sine = s * c0 - c * s0;
    const double cosine = c * c0 + s * s0;
    return phi0 + (cosine > 0.0 ? std::atan(sine / cosine) : std::atan2(sine, cosine));
}

/// The stages of a kinematic solve, in the order they are solved.
enum class KinematicStage { position, velocity, acceleration };

/// The stages `first` … `last` of one group in one call (a fused pass: the group's
/// positions, then its velocities, then its accelerations, before the next group), with
/// `values[stage]` the driver coordinates, rates or accelerations of that stage. Stops at
/// the first failure and sets `failedStage` to its stage (untouched on success).
Outcome solveClosedFormStages(const Mechanism& mechanism, const Plan& plan, const Group& group,
                              const ClosedFormLayout& layout, std::span<BodyState> bodies,
                              const std::array<std::span<const double>, 3>& values, KinematicStage first,
                              KinematicStage last, KinematicStage& failedStage);

// ---------------------------------------------------------------------------------------
// Tolerances and pure primitives (usable by other solvers and tests).

/// ε of the discriminant tests: |h²| ≤ ε·L² is a toggle, h² < −ε·L² cannot assemble.
inline constexpr double kClosedFormEpsilon = 1e-10;
/// |sine| of a transmission angle (or of the angle between two guides) at or below which
/// the 2×2 velocity matrix of a closed form counts as singular.
inline constexpr double kClosedFormSingularSine = 1e-8;

/// Circle–circle intersection (RRR): B with |B−A| = L1, |B−C| = L2 on side σ of
/// d = C−A (σ = +1 ⇔ d×(B−A) > 0). `discriminant` = h² = L1² − p²; when it is negative the
/// point is the clamped one (h = 0). `degenerate`: A and C coincide (no point).
struct CircleCircle {
    Vec2 point{0.0, 0.0};
    double discriminant = 0.0;
    bool degenerate = false;
};
CircleCircle rrrPosition(const Vec2& A, double L1, const Vec2& C, double L2, int sigma);

/// Circle–line intersection (RRP): B = Q + s·u (u unit) with |B−A| = L1,
/// s = −w·u + σ√Δ, w = Q−A, Δ = L1² − (w×u)² (`discriminant`); σ = sign((B−A)·u).
/// Negative Δ gives the clamped point (√Δ → 0).
struct CircleLine {
    Vec2 point{0.0, 0.0};
    double along = 0.0;  ///< s
    double discriminant = 0.0;
};
CircleLine rrpPosition(const Vec2& A, double L1, const Vec2& Q, const Vec2& u, int sigma);

/// The direction of a line at signed offset e (u×(C−A) = e) from A through C (RPR):
/// d = C−A = ρu + e·u⊥ with ρ = σ√(|d|² − e²) (`discriminant` = |d|² − e², clamped at 0).
/// `degenerate`: d = 0 (no direction).
struct LineThroughPoint {
    Vec2 axis{1.0, 0.0};  ///< u, unit
    double rho = 0.0;
    double discriminant = 0.0;
    bool degenerate = false;
};
LineThroughPoint rprDirection(const Vec2& d, double e, int sigma);

/// s1·u1 + s2·u2 = delta (PRP, RPP) for unit u1, u2; `sine` = u1×u2. When
/// |sine| ≤ kClosedFormSingularSine the s are left 0.
struct TwoSlides {
    double s1 = 0.0;
    double s2 = 0.0;
    double sine = 0.0;
};
TwoSlides twoSlides(const Vec2& delta, const Vec2& u1, const Vec2& u2);

// ---------------------------------------------------------------------------------------
// The structure of a closed-form group, as read off its rows (shared with the compiled
// program's kernels, dynamics/src/patterns/).

// ClosedFormLayout is defined in dyad/assur/plan.hpp (the plan caches one layout per
// closed-form group, Plan::closedForms); its kind is the group's (GroupKind).

/// The layout of a group that has a closed form (its rows fit group.kind), or nullopt.
std::optional<ClosedFormLayout> closedFormLayout(const Mechanism& mechanism, const Plan& plan, const Group& group);

/// The closed-form kind a one-body group's rows fit (crank, slider, revoluteDistance,
/// revoluteSlot, prismaticSlot), whatever group.kind says; nullopt for any other group.
/// decompose() names one-body groups by it (GroupKind::unit when none fits).
std::optional<GroupKind> closedFormUnitKind(const Mechanism& mechanism, const Plan& plan, const Group& group);

/// The layout cached by decompose() for `group` (which must be an element of
/// plan.groups), or nullptr when the plan holds none for it (a plan built by hand, or a
/// group passed by copy). The solvers use it and fall back to closedFormLayout().
const ClosedFormLayout* cachedClosedFormLayout(const Plan& plan, const Group& group);

/// Fills plan.closedForms (one entry per group, a layout for every closed-form group).
/// decompose() calls it; call it again after editing a plan's groups by hand.
void cacheClosedFormLayouts(const Mechanism& mechanism, Plan& plan);

}  // namespace dyad
