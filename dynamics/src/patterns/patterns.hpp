// The catalogue of a compiled program's closed-form kernels (dyad/dynamics/program.hpp),
// one unit per pattern:
//
//   pattern   unit        group                                     forward          backward
//   crank     crank.cpp   one body: revolute + angle/orientation    one sincos       pin force, torque
//   RRR       rrr.cpp     dyad: three revolutes                     one sqrt, two ÷  two moment balances
//   triad     triad.cpp   class III: ternary + three binaries, all  Newton on f(θ1), three moment balances,
//                         revolute                                  rates by a 2×2   a 3×3 on the ternary
//   driven    driven_     two bodies holding a driver's row: q's    one sqrt, two ÷  slot force, pins,
//   dyad      dyad.cpp    orientation driven, p on R–R, q's pin in                   driver's couple
//                         a slot of a known body (ping-pong wing)
//
// Each unit has `match` (does the group's layout, read off its rows, fit the pattern),
// `compile` (every term the kernel needs: body and joint indices, local vectors, lengths,
// branch), `forward` (positions, velocities and accelerations in one pass, reusing the
// direction cosines; the angle unwrapped only when asked) and `backward` (the group's
// equilibrium from the wrenches on its bodies: its joint reactions, its effort, and the
// reactions pushed onto the earlier bodies). The other closed-form patterns and the
// numeric groups run through the plan's layouts and the local Newton solver
// (program.cpp).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/core/status.hpp"
#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad::patterns {

using Stage = KinematicStage;

/// Rotates a body to the direction cosines (c, s) (unit), its angle unwrapped from its
/// previous rotation when `keepAngle` (atan of the turn, as the closed forms do).
inline void setRotation(BodyState& body, double c, double s, bool keepAngle)
{
    if (keepAngle) {
        const double sine = s * body.c - c * body.s;
        const double cosine = c * body.c + s * body.s;
        body.phi += cosine > 0.0 ? std::atan(sine / cosine) : std::atan2(sine, cosine);
    }
    body.c = c;
    body.s = s;
}

/// A kernel's forward result: ok, or the finding and the stage that failed.
struct ForwardResult {
    Finding finding;
    Stage stage = Stage::position;
};

// ----- crank ------------------------------------------------------------------------------

struct CrankTerms {
    std::uint32_t body = 0;       ///< b
    std::uint32_t known = 0;      ///< k: the other link of the revolute (0: ground)
    std::uint32_t reference = 0;  ///< the body the angle is measured from (0: ground)
    std::uint32_t driver = 0;     ///< index of the driver in x, xd, xdd (and the efforts)
    std::uint32_t joint = 0;      ///< the revolute's JointId index
    double sign = 1.0;            ///< phi_b = phi_reference + sign·(x − offset)
    double offset = 0.0;
    double reactionSign = 1.0;  ///< +1 if b is the joint's links[1] (reported force = force on b)
    double effortSign = 1.0;    ///< +1 if b is the driver row's links[1] (effort = couple on b)
    Vec2 pinOnKnown{0.0, 0.0};  ///< the pin in k's frame (ground: global)
    Vec2 pinOnBody{0.0, 0.0};   ///< the pin in b's frame
};

bool matchCrank(const ClosedFormLayout& layout);
CrankTerms compileCrank(const Mechanism& mechanism, const Plan& plan, const ClosedFormLayout& layout);
/// Never fails. Stages up to `last`.
void crankForward(const CrankTerms& t, std::span<BodyState> bodies, double x, double xd, double xdd, Stage last);
void crankBackward(const CrankTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                   std::span<JointReaction> reactions, std::span<double> efforts);

// ----- RRR --------------------------------------------------------------------------------

struct RRRTerms {
    std::uint32_t i = 0, j = 0;                         ///< the dyad's bodies: i carries A, j carries C, B between them
    std::uint32_t a = 0, c = 0;                         ///< the known bodies at A and C (0: ground)
    std::array<std::uint32_t, 3> joints{};              ///< JointId indices of A, B, C
    std::array<double, 3> reactionSign{};               ///< +1 if the joint's links[1] is the dyad body it acts on
    Vec2 pinAOnKnown{0.0, 0.0}, pinCOnKnown{0.0, 0.0};  ///< A in a's frame, C in c's frame
    Vec2 pinAOnI{0.0, 0.0}, pinCOnJ{0.0, 0.0};          ///< A in i's frame, C in j's frame
    Vec2 pinBOnI{0.0, 0.0};                             ///< B in i's frame
    Vec2 unitAB{1.0, 0.0}, unitCB{1.0, 0.0};            ///< drawn unit directions A→B, C→B
    Vec2 BtoA{0.0, 0.0}, BtoC{0.0, 0.0};                ///< drawn A − B (on i), C − B (on j)
    double L1 = 1.0, L2 = 1.0;                          ///< |B−A|, |B−C|
    double L1sq = 1.0, L2sq = 1.0, invL1 = 1.0, invL2 = 1.0, invL1sq = 1.0, invL1L2 = 1.0;
    double degenerateSq = 0.0;  ///< |C−A|² at or below which the circles are concentric
    double sigma = 1.0;         ///< branch
    bool keepAngleI = true, keepAngleJ = true;
};

bool matchRRR(const ClosedFormLayout& layout);
RRRTerms compileRRR(const Mechanism& mechanism, const Plan& plan, const Group& group, const ClosedFormLayout& layout);
/// Stages up to `last`; stops at the first failure (positions untouched on cannotAssemble).
ForwardResult rrrForward(const RRRTerms& t, std::span<BodyState> bodies, Stage last);
/// False when the dyad's equilibrium is singular (the caller falls back to the numeric solve).
bool rrrBackward(const RRRTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions);

// ----- triad -----------------------------------------------------------------------------

/// One way to open the triad: binary `first`'s direction as the unknown, `second` closing
/// the circles with the ternary's side t_second − t_first, `third` the closure.
struct TriadOrder {
    std::uint32_t first = 0, second = 1, third = 2;
    Vec2 side{1.0, 0.0}, diagonal{1.0, 0.0};   ///< t_second − t_first, t_third − t_first (T's frame)
    double sideSq = 1.0, inverseSideSq = 1.0;  ///< |t_second − t_first|²
    double closureTolerance = 0.0;             ///< on |f| = ||B_third − A_third|² − L_third²|
};

struct TriadTerms {
    std::uint32_t ternary = 0;                ///< T, with the pins B1, B2, B3
    std::array<std::uint32_t, 3> binary{};    ///< binary k joins A_k (on known[k]) to B_k (on T)
    std::array<std::uint32_t, 3> known{};     ///< 0: ground
    std::array<std::uint32_t, 3> internal{};  ///< JointId index of B_k
    std::array<std::uint32_t, 3> external{};  ///< JointId index of A_k
    std::array<double, 3> internalSign{};     ///< +1 if B_k's links[1] is the binary
    std::array<double, 3> externalSign{};     ///< +1 if A_k's links[1] is the binary
    std::array<Vec2, 3> pinOnKnown{};         ///< A_k in its known body's frame (ground: global)
    std::array<Vec2, 3> pinAOnBinary{};       ///< A_k in the binary's frame
    std::array<Vec2, 3> pinBOnTernary{};      ///< B_k in T's frame (t_k)
    std::array<Vec2, 3> unitAB{};             ///< drawn unit directions A_k → B_k
    std::array<double, 3> L{}, Lsq{};         ///< |B_k − A_k|
    std::array<TriadOrder, 3> orders{};       ///< first = 0, 1, 2
    double size = 1.0;                        ///< the ternary's largest side
    double transmissionScale = 1.0;           ///< 1 / (L1·L2·L3·size)
};

/// A triad group (GroupKind::triad) of revolutes whose rows are its twelve pin rows.
bool matchTriad(const Mechanism& mechanism, const Plan& plan, const Group& group);
TriadTerms compileTriad(const Mechanism& mechanism, const Group& group);
/// Stages up to `last` from the previous configuration in `bodies`. False (bodies
/// untouched) when the warm-started Newton does not converge on the previous branch or the
/// configuration is near a singularity: the caller runs the numeric solve instead.
bool triadForward(const TriadTerms& t, std::span<BodyState> bodies, Stage last);
/// False when the triad's equilibrium is near singular (the caller falls back to the numeric solve).
bool triadBackward(const TriadTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                   std::span<JointReaction> reactions);

// ----- driven dyad ------------------------------------------------------------------------

struct DrivenDyadTerms {
    std::uint32_t p = 0, q = 0;    ///< the binary on A and R, the driven body (R and the slot's pin Q)
    std::uint32_t knownA = 0;      ///< the known body at A (0: ground)
    std::uint32_t slotHolder = 0;  ///< the known body holding the slot (0: ground)
    std::uint32_t reference = 0;   ///< the body q's angle is measured from (0: ground)
    std::uint32_t driver = 0;      ///< index of the driver in x, xd, xdd (and the efforts)
    double sign = 1.0;             ///< phi_q = phi_reference + sign·(x − offset)
    double offset = 0.0;
    double effortSign = 1.0;                           ///< +1 if q is the driver row's links[1]
    std::uint32_t jointA = 0, jointR = 0, jointQ = 0;  ///< JointId indices
    double signA = 1.0, signR = 1.0;                   ///< +1 if the joint's links[1] is p
    Vec2 pinAOnKnown{0.0, 0.0};                        ///< A in knownA's frame (ground: global)
    Vec2 pinAOnP{0.0, 0.0};                            ///< A in p's frame
    Vec2 pinROnQ{0.0, 0.0};                            ///< R in q's frame
    Vec2 RtoQ{0.0, 0.0};                               ///< Q − R as drawn (q's frame)
    Vec2 slotPoint{0.0, 0.0};                          ///< the slot's point in its holder's frame
    Vec2 normal{0.0, 1.0};                             ///< the slot's unit normal in its holder's frame
    Vec2 unitAR{1.0, 0.0};                             ///< drawn unit direction A → R
    double L = 1.0;                                    ///< |R − A|
};

/// The group's terms when it fits the pattern (read off its rows), else nothing.
std::optional<DrivenDyadTerms> matchDrivenDyad(const Mechanism& mechanism, const Plan& plan, const Group& group);
/// Stages up to `last`. False (bodies untouched) where p's transmission nearly vanishes or
/// the slot's line is out of reach: the caller runs the numeric solve instead.
bool drivenDyadForward(const DrivenDyadTerms& t, std::span<BodyState> bodies, double x, double xd, double xdd,
                       Stage last);
/// False when the equilibrium is near singular (the caller falls back to the numeric solve).
bool drivenDyadBackward(const DrivenDyadTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                        std::span<JointReaction> reactions, std::span<double> efforts);

}  // namespace dyad::patterns
