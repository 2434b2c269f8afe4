// The catalogue of a compiled program's closed-form kernels (dyad/dynamics/program.hpp),
// one unit per pattern:
//
// clang-format off
//   pattern           unit                   group                                  forward / backward
//   crank             crank.cpp              R + angle/orientation driver           one sincos / pin force, torque
//   slider            slider.cpp             P + slide driver                       one shift / normal, couple, force
//   revoluteDistance  revolute_distance.cpp  R + distance driver                    circle ∩ circle / moments about the pivot
//   revoluteSlot      revolute_slot.cpp      R + slot (pin on the body or slotted)  circle ∩ line, lever / moments about the pivot
//   prismaticSlot     prismatic_slot.cpp     P + slot                               two slides / two normals from the force
//   RRR               rrr.cpp                dyad: three revolutes                  one sqrt, two ÷ / two moment balances
//   RRP               rrp.cpp                dyad R–R–P (also PRR)                  circle ∩ line / along the guide, about B
//   RPR               rpr.cpp                dyad R–P–R                             lever through a point / about C, along the axis
//   PRP               prp.cpp                dyad P–R–P                             two slides / two normals, couples about B
//   RPP               rpp.cpp                dyad R–P–P (also PPR)                  two slides / two normals, couples about Z
//   triad             triad.cpp              class III: ternary + three binaries    Newton on f(θ1), rates by a 2×2 /
//                                            (all revolute)                         three moment balances, a 3×3 on the ternary
//   drivenDyad        driven_dyad.cpp        two bodies holding a driver's row      one sqrt, two ÷ / slot force, pins,
//                                            (q's orientation driven, p on R–R,     the driver's couple
//                                            q's pin in a known slot: ping-pong)
//   cylinderRRR       cylinder_rrr.cpp       three bodies on four revolutes, a          law of cosines, one sqrt, two ÷ /
//                                            distance driver across the middle ones'    two moment balances, the cylinder's
//                                            pin D (cylinder coupler–rocker)            force from m's moment about D
//   cylinderDyad      cylinder_dyad.cpp      two bodies on A and R, a distance driver   law of cosines, one sqrt, one ÷ per
//                                            across R, q's pin in a known slot          rate / slot force, the cylinder's
//                                            (ping-pong with a strut bar–wing)          force about R, pins
// clang-format on
//
// Each unit has `match` (does the group's layout, read off its rows, fit the pattern),
// `compile` (every term the kernel needs: body and joint indices, local vectors, lengths,
// branch), `forward` (positions, velocities and accelerations in one pass, reusing the
// direction cosines; the angle unwrapped only when asked) and `backward` (the group's
// equilibrium from the wrenches on its bodies: its joint reactions, its effort, and the
// reactions pushed onto the earlier bodies). The math is that of the plan's closed forms
// (dyad/assur/closed_form.hpp), with the same
// branch σ, failure statuses and measures. The numeric groups run through the local
// Newton solver (program.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <tuple>
#include <vector>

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

/// The driver values of one evaluation (by plan actuator).
struct Drivers {
    std::span<const double> x, xd, xdd;
};

/// The operands of one forward pass (a kernel's forward reads and writes only these).
struct MotionPass {
    std::span<BodyState> bodies;
    Drivers drivers;
};

/// The operands of one backward pass.
struct ForcePass {
    std::span<const BodyState> bodies;
    std::span<Wrench> effective;
    std::span<JointReaction> reactions;
    std::span<double> efforts;
};

/// A kernel's forward result: ok, or the finding and the stage that failed; or, for the
/// kernels that decline a configuration that is not clearly regular (triad, drivenDyad),
/// `handOver`: the bodies are untouched and the numeric solve decides.
struct ForwardResult {
    Finding finding;
    Stage stage = Stage::position;
    bool handOver = false;
};

/// Whether `link` is one of the group's bodies (the kernels matched from a group's rows).
inline bool inGroup(const Group& group, LinkId link)
{
    return std::find(group.links.begin(), group.links.end(), link) != group.links.end();
}

/// A body's gravity and inertia, added by its group's kernel: addMassWrench's terms fixed
/// per program (zero for a massless body, the inertial ones zero unless kinetostatic).
struct BodyWeight {
    Vec2 weight{0.0, 0.0};      ///< m·g (zero in kinematic mode)
    double inertialMass = 0.0;  ///< m in kinetostatic mode, else 0
    double inertia = 0.0;       ///< I_G in kinetostatic mode, else 0
    Vec2 com{0.0, 0.0};         ///< G − r in the body's frame
};

/// `wrench` with the body's gravity and inertia added: force m(g − a_G) at G and couple
/// −I·α, reduced to the frame origin (addMassWrench's sums, without its branches).
inline Wrench weighed(const BodyWeight& w, const BodyState& body, Wrench wrench)
{
    const Vec2 arm = body.turn(w.com);  // G − r
    const Vec2 force = w.weight - w.inertialMass * (body.a + body.alpha * perp(arm) - body.omega * body.omega * arm);
    wrench.force += force;
    wrench.moment += -w.inertia * body.alpha + cross(arm, force);
    return wrench;
}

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
    bool originAtPin = false;   ///< b's frame origin is the pin (pinOnBody zero)
    BodyWeight weight;          ///< b's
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
    bool iOriginAtA = false, jOriginAtC = false;  ///< the body's frame origin is its pin (no arm to turn)
    BodyWeight weightI, weightJ;
};

bool matchRRR(const ClosedFormLayout& layout);
RRRTerms compileRRR(const Mechanism& mechanism, const Plan& plan, const Group& group, const ClosedFormLayout& layout);
/// Stages up to `last`; stops at the first failure (positions untouched on cannotAssemble).
ForwardResult rrrForward(const RRRTerms& t, std::span<BodyState> bodies, Stage last);
/// False when the dyad's equilibrium is singular (the caller falls back to the numeric solve).
bool rrrBackward(const RRRTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions);

// ----- shared by the kernels below ---------------------------------------------------------

inline Vec2 velocityAt(const BodyState& body, const Vec2& point) { return body.v + body.omega * perp(point - body.r); }

inline Vec2 accelerationAt(const BodyState& body, const Vec2& point)
{
    const Vec2 d = point - body.r;
    return body.a + body.alpha * perp(d) - (body.omega * body.omega) * d;
}

inline void copyRotation(BodyState& body, const BodyState& like)
{
    body.phi = like.phi;
    body.c = like.c;
    body.s = like.s;
}

/// Rotates a body by the turn taking the drawn vector `from` onto the current `to` (both non-zero).
inline void setRotationBetween(BodyState& body, const Vec2& from, const Vec2& to, bool keepAngle)
{
    const double c = from.dot(to);
    const double s = cross(from, to);
    const double norm = std::sqrt(c * c + s * s);
    setRotation(body, c / norm, s / norm, keepAngle);
}

/// A body turning about `point` with the rate ω (its rotation and position set).
inline void moveAbout(BodyState& body, const Vec2& point, const Vec2& pointVelocity, double omega)
{
    body.omega = omega;
    body.v = pointVelocity + omega * perp(body.r - point);
}

inline void accelerateAbout(BodyState& body, const Vec2& point, const Vec2& pointAcceleration, double alpha)
{
    const Vec2 d = body.r - point;
    body.alpha = alpha;
    body.a = pointAcceleration + alpha * perp(d) - (body.omega * body.omega) * d;
}

/// A body that turns with `frame` and translates relative to it at `rate` (behind a prismatic joint).
inline void moveShifted(BodyState& body, const BodyState& frame, const Vec2& rate)
{
    body.omega = frame.omega;
    body.v = velocityAt(frame, body.r) + rate;
}

inline void accelerateShifted(BodyState& body, const BodyState& frame, const Vec2& rate, const Vec2& acceleration)
{
    body.alpha = frame.alpha;
    body.a = accelerationAt(frame, body.r) + acceleration + (2.0 * frame.omega) * perp(rate);
}

inline double ratioOrZero(double numerator, double denominator)
{
    return denominator > 0.0 ? numerator / denominator : 0.0;
}

inline bool singularSine(double sine) { return !(std::abs(sine) > kClosedFormSingularSine); }

inline ForwardResult cannotAssemble(double relative, Stage stage = Stage::position)
{
    return {Finding{StepStatus::cannotAssemble, "discriminant h²/L²", relative}, stage};
}

inline ForwardResult singularAt(double sine, Stage stage)
{
    return {Finding{StepStatus::singular, "transmission sine", sine}, stage};
}

/// One joint of a group as its kernel reports the reaction (exerted by links[0] on links[1]).
struct JointTerm {
    std::uint32_t index = 0;              ///< JointId index
    std::uint32_t first = 0, second = 0;  ///< links[0], links[1]
    double sign = 1.0;                    ///< +1 if links[1] is the body the kernel takes the force on
    Vec2 axis{1.0, 0.0};                  ///< prismatic/slot axis, in links[0]'s frame
    Vec2 atOnSecond{0.0, 0.0};            ///< the joint's point in links[1]'s frame
};

/// The term of the layout's joint k with the force taken on `body`.
JointTerm jointTerm(const Mechanism& mechanism, const ClosedFormLayout& layout, int k, std::uint32_t body);
/// The other link of the layout's joint k than `body`.
std::uint32_t otherBody(const ClosedFormLayout& layout, int k, std::uint32_t body);
/// A drawn point in link l's frame.
Vec2 localPoint(const Mechanism& mechanism, std::uint32_t l, const Vec2& drawn);

/// Current normal n = R_links[0]·axis⊥ and axis u of a prismatic/slot joint.
inline Vec2 normalOf(const JointTerm& j, std::span<const BodyState> bodies)
{
    return bodies[j.first].turn(perp(j.axis));
}
inline Vec2 axisOf(const JointTerm& j, std::span<const BodyState> bodies) { return bodies[j.first].turn(j.axis); }
/// Current position of the joint's point on links[1] (where a line joint's force acts).
inline Vec2 linePoint(const JointTerm& j, std::span<const BodyState> bodies)
{
    return bodies[j.second].position(j.atOnSecond);
}

/// A revolute or slot exerting `force` on the kernel's body.
inline void writeForce(std::span<JointReaction> reactions, const JointTerm& j, const Vec2& force)
{
    reactions[j.index] = JointReaction{j.sign * force, 0.0, 0.0};
}

/// A prismatic exerting on the kernel's body the force `force` and the moment `moment` about X;
/// the reported couple is about the joint's point on links[1].
inline void writePrismatic(std::span<JointReaction> reactions, std::span<const BodyState> bodies, const JointTerm& j,
                           const Vec2& force, double moment, const Vec2& X)
{
    const double couple = moment + cross(X - linePoint(j, bodies), force);
    reactions[j.index] = JointReaction{j.sign * force, 0.0, j.sign * couple};
}

/// The opposite of a wrench on the kernel's body (the force at X, the moment about X) onto
/// the earlier body k (nothing for ground).
inline void push(std::span<Wrench> effective, std::span<const BodyState> bodies, std::uint32_t k, const Vec2& force,
                 double moment, const Vec2& X)
{
    if (k == 0) return;
    Wrench& w = effective[k];
    w.force -= force;
    w.moment -= moment + cross(X - bodies[k].r, force);
}

/// Moment of W about the point X, W acting on `body`.
inline double momentAbout(const Wrench& w, const BodyState& body, const Vec2& X)
{
    return w.moment + cross(body.r - X, w.force);
}

/// The current axis u of a body's line at the signed offset e from its pivot O through the
/// known point P (slotted lever, RPR): P − O = ρu + e·u⊥, ρ of the branch's sign.
struct LeverPosition {
    ForwardResult failure;  ///< cannot assemble, or no direction (P on O): the body is not placed
    ForwardResult toggle;   ///< ok, or singular (ρ ≈ 0: the body is placed, then this is reported)
    Vec2 axis{1.0, 0.0};
};
LeverPosition leverPosition(double offset, const Vec2& O, const Vec2& P, int sigma);

// Every kernel below has the same shape:
//   bool matchP(const ClosedFormLayout&);
//   PTerms compileP(const Mechanism&, const Plan&, const Group&, const ClosedFormLayout&,
//                   std::span<const char> keepAngle);      // keepAngle by LinkId
//   ForwardResult pForward(const PTerms&, std::span<BodyState>, const Drivers&, Stage last);
//   bool pBackward(const PTerms&, std::span<const BodyState>, std::span<Wrench> effective,
//                  std::span<JointReaction>, std::span<double> efforts);  // false: singular

// ----- slider: b on a prismatic to k, driven along it --------------------------------------

struct SliderTerms {
    std::uint32_t body = 0, known = 0, driver = 0;
    JointTerm joint;
    double sign = 1.0;         ///< the slide of b along the axis is sign·x
    double effortSign = 1.0;   ///< +1 if b is the driver row's links[1]
    Vec2 originOnKnown{0, 0};  ///< b's frame origin as drawn, in k's frame
};

bool matchSlider(const ClosedFormLayout& layout);
SliderTerms compileSlider(const Mechanism& mechanism, const Plan& plan, const Group& group,
                          const ClosedFormLayout& layout, std::span<const char> keepAngle);
ForwardResult sliderForward(const SliderTerms& t, std::span<BodyState> bodies, const Drivers& d, Stage last);
bool sliderBackward(const SliderTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                    std::span<JointReaction> reactions, std::span<double> efforts);

// ----- revoluteDistance: b pinned at O to k, its point E at the distance x from F on f ----

struct RevoluteDistanceTerms {
    std::uint32_t body = 0, known = 0, far = 0, driver = 0;
    JointTerm pin;
    Vec2 pivotOnKnown{0, 0}, pivotOnBody{0, 0};  ///< O in k's and b's frames
    Vec2 drivenOnBody{0, 0}, farOnFar{0, 0};     ///< E in b's frame, F in f's frame
    Vec2 drawnArm{1, 0};                         ///< E − O as drawn
    double L1 = 1.0, invL1sq = 1.0;              ///< |E − O|
    double effortSign = 1.0;
    int sigma = 1;
    bool keepAngle = true;
};

bool matchRevoluteDistance(const ClosedFormLayout& layout);
RevoluteDistanceTerms compileRevoluteDistance(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                              const ClosedFormLayout& layout, std::span<const char> keepAngle);
ForwardResult revoluteDistanceForward(const RevoluteDistanceTerms& t, std::span<BodyState> bodies, const Drivers& d,
                                      Stage last);
bool revoluteDistanceBackward(const RevoluteDistanceTerms& t, std::span<const BodyState> bodies,
                              std::span<Wrench> effective, std::span<JointReaction> reactions,
                              std::span<double> efforts);

// ----- revoluteSlot: b pinned at O to k, a slot between b and m ------------------------------

struct RevoluteSlotTerms {
    std::uint32_t body = 0, known = 0, other = 0;  ///< b, k, m
    JointTerm pin, slot;
    bool pinOnBody = true;                       ///< b carries the pin P (the line is in m); else the slot is in b
    Vec2 pivotOnKnown{0, 0}, pivotOnBody{0, 0};  ///< O in k's and b's frames
    Vec2 slotPointOnBody{0, 0}, slotPointOnOther{0, 0};  ///< P in b's and m's frames
    Vec2 drawnArm{1, 0};                                 ///< P − O as drawn
    double L1 = 1.0, invL1 = 1.0;                        ///< |P − O| (pin on the body)
    double offset = 0.0;                                 ///< signed offset of the slot's line from O (slot in b)
    int sigma = 1;
    bool keepAngle = true;
};

bool matchRevoluteSlot(const ClosedFormLayout& layout);
RevoluteSlotTerms compileRevoluteSlot(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                      const ClosedFormLayout& layout, std::span<const char> keepAngle);
ForwardResult revoluteSlotForward(const RevoluteSlotTerms& t, std::span<BodyState> bodies, const Drivers& d,
                                  Stage last);
bool revoluteSlotBackward(const RevoluteSlotTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                          std::span<JointReaction> reactions, std::span<double> efforts);

// ----- prismaticSlot: b on a prismatic to k, a slot between b and m --------------------------

struct PrismaticSlotTerms {
    std::uint32_t body = 0, known = 0, other = 0;  ///< b, k, m
    JointTerm guide, slot;
    bool pinOnBody = true;
    Vec2 guideAxis{1, 0};      ///< the prismatic's axis (turns with k)
    Vec2 slotAxis{1, 0};       ///< the slot's axis (in its links[0]'s frame)
    Vec2 originOnKnown{0, 0};  ///< b's origin as drawn, in k's frame
    Vec2 slotPointOnKnown{0, 0}, slotPointOnOther{0, 0}, slotPointOnBody{0, 0};  ///< P
};

bool matchPrismaticSlot(const ClosedFormLayout& layout);
PrismaticSlotTerms compilePrismaticSlot(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                        const ClosedFormLayout& layout, std::span<const char> keepAngle);
ForwardResult prismaticSlotForward(const PrismaticSlotTerms& t, std::span<BodyState> bodies, const Drivers& d,
                                   Stage last);
bool prismaticSlotBackward(const PrismaticSlotTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                           std::span<JointReaction> reactions, std::span<double> efforts);

// ----- RRP: crank k pinned at A to m, B to the slider s, s on a prismatic to g ------------

struct RRPTerms {
    std::uint32_t crank = 0, slider = 0, a = 0, guide = 0;  ///< k, s, m, g
    std::array<JointTerm, 3> joints;                        ///< A, B (forces on k), P (on s)
    Vec2 axis{1, 0};                                        ///< the prismatic's axis (turns with g)
    Vec2 pinAOnKnown{0, 0}, pinAOnCrank{0, 0}, pinBOnCrank{0, 0}, pinBOnGuide{0, 0};
    Vec2 sliderOnGuide{0, 0};  ///< s's origin as drawn, in g's frame
    Vec2 drawnArm{1, 0};       ///< B − A as drawn
    double L1 = 1.0, invL1 = 1.0, invL1sq = 1.0;
    int sigma = 1;
    bool keepAngle = true;
};

bool matchRRP(const ClosedFormLayout& layout);
RRPTerms compileRRP(const Mechanism& mechanism, const Plan& plan, const Group& group, const ClosedFormLayout& layout,
                    std::span<const char> keepAngle);
ForwardResult rrpForward(const RRPTerms& t, std::span<BodyState> bodies, const Drivers& d, Stage last);
bool rrpBackward(const RRPTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double> efforts);

// ----- RPR: i pinned at A to a, j pinned at C to c, a prismatic between i and j -----------

struct RPRTerms {
    std::uint32_t i = 0, j = 0, a = 0, c = 0;
    std::array<JointTerm, 3> joints;  ///< A (force on i), P (on j), C (on j)
    Vec2 axis{1, 0};                  ///< the prismatic's drawn axis
    Vec2 pinAOnKnown{0, 0}, pinCOnKnown{0, 0}, pinAOnI{0, 0}, pinCOnJ{0, 0};
    double offset = 0.0;  ///< signed offset of C's line from A: axis × (C − A) as drawn
    int sigma = 1;
    bool keepAngle = true;  ///< of i (j copies i's rotation)
};

bool matchRPR(const ClosedFormLayout& layout);
RPRTerms compileRPR(const Mechanism& mechanism, const Plan& plan, const Group& group, const ClosedFormLayout& layout,
                    std::span<const char> keepAngle);
ForwardResult rprForward(const RPRTerms& t, std::span<BodyState> bodies, const Drivers& d, Stage last);
bool rprBackward(const RPRTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double> efforts);

// ----- PRP: i slides on a, j slides on c, pinned together at B -----------------------------

struct PRPTerms {
    std::uint32_t i = 0, j = 0, a = 0, c = 0;
    std::array<JointTerm, 3> joints;  ///< P1 (force on i), B (on j), P2 (on j)
    Vec2 axis1{1, 0}, axis2{1, 0};    ///< turn with a, with c
    Vec2 pinBOnA{0, 0}, pinBOnC{0, 0}, pinBOnI{0, 0};
    Vec2 originIOnA{0, 0}, originJOnC{0, 0};
};

bool matchPRP(const ClosedFormLayout& layout);
PRPTerms compilePRP(const Mechanism& mechanism, const Plan& plan, const Group& group, const ClosedFormLayout& layout,
                    std::span<const char> keepAngle);
ForwardResult prpForward(const PRPTerms& t, std::span<BodyState> bodies, const Drivers& d, Stage last);
bool prpBackward(const PRPTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double> efforts);

// ----- RPP: X pinned at Z to m, slides on Y, Y slides on K ---------------------------------

struct RPPTerms {
    std::uint32_t X = 0, Y = 0, m = 0, K = 0;
    std::array<JointTerm, 3> joints;                    ///< R at Z (force on X), P X–Y (on X), P Y–K (on Y)
    Vec2 axisXY{1, 0}, axisYK{1, 0};                    ///< both turn with K
    Vec2 pinOnKnown{0, 0}, pinOnK{0, 0}, pinOnX{0, 0};  ///< Z in m's, K's and X's frames
    Vec2 originXOnK{0, 0}, originYOnK{0, 0};
};

bool matchRPP(const ClosedFormLayout& layout);
RPPTerms compileRPP(const Mechanism& mechanism, const Plan& plan, const Group& group, const ClosedFormLayout& layout,
                    std::span<const char> keepAngle);
ForwardResult rppForward(const RPPTerms& t, std::span<BodyState> bodies, const Drivers& d, Stage last);
bool rppBackward(const RPPTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double> efforts);

/// A program's compiled terms, one vector per kernel.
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

// ----- a cylinder across a pin (cylinderRRR, cylinderDyad) ---------------------------------

/// A distance driver x between E on e and F on m, two bodies of the revolute D: with
/// a = E − D, b = F − D, x² = |a|² + |b|² − 2|a||b| cos ψ (ψ from a to b) sets the turn of m
/// relative to e.
struct CylinderTriangle {
    Vec2 unitA{1, 0}, unitB{1, 0};          ///< drawn unit directions D → E, D → F
    double aSq = 1.0, bSq = 1.0, ab = 1.0;  ///< |E − D|², |F − D|², their lengths' product
};

/// Below this sin² of ψ (the cylinder in line with its pin: an extreme of x) the cylinder
/// kernels hand the configuration to the numeric solve.
inline constexpr double kCylinderFallbackSineSq = 1e-2;

inline CylinderTriangle cylinderTriangle(const Vec2& D, const Vec2& E, const Vec2& F)
{
    CylinderTriangle t;
    t.aSq = (E - D).squaredNorm();
    t.bSq = (F - D).squaredNorm();
    t.ab = std::sqrt(t.aSq * t.bSq);
    t.unitA = (E - D) / std::sqrt(t.aSq);
    t.unitB = (F - D) / std::sqrt(t.bSq);
    return t;
}

/// The side of the triangle in the bodies' current rotations: the sign of a × R_ρ b,
/// R_ρ = R_eᵀR_m.
inline double cylinderSide(const CylinderTriangle& t, const BodyState& e, const BodyState& m)
{
    const double c = e.c * m.c + e.s * m.s, s = e.c * m.s - e.s * m.c;
    return cross(t.unitA, rotate(t.unitB, c, s)) >= 0.0 ? 1.0 : -1.0;
}

/// The turn (c, s) of m relative to e for the length x on the side σ; false when the
/// triangle is not clearly regular there (sin²ψ ≤ kCylinderFallbackSineSq, or x out of reach).
inline bool cylinderTurn(const CylinderTriangle& t, double x, double sigma, double& c, double& s)
{
    if (!(x >= 0.0)) return false;
    const double cosine = (t.aSq + t.bSq - x * x) / (2.0 * t.ab);
    const double sineSq = 1.0 - cosine * cosine;
    if (!(sineSq > kCylinderFallbackSineSq)) return false;
    // the unit direction of R_ρ b (e's frame) is a/|a| turned by ψ; R_ρ takes b onto it
    const Vec2 target = rotate(t.unitA, cosine, sigma * std::sqrt(sineSq));
    c = t.unitB.dot(target);
    s = cross(t.unitB, target);
    return true;
}

// ----- cylinder RRR -----------------------------------------------------------------------

struct CylinderRRRTerms {
    std::uint32_t e = 0, m = 0, l = 0;     ///< the cylinder's bodies (e on X_c, m on B), the binary l
    std::uint32_t knownC = 0, knownL = 0;  ///< the known bodies at X_c and X_l (0: ground)
    std::uint32_t driver = 0;              ///< index of the driver in x, xd, xdd (and the efforts)
    std::uint32_t jointD = 0, jointB = 0, jointXc = 0, jointXl = 0;  ///< JointId indices
    double signD = 1.0, signB = 1.0;                                 ///< +1 if the joint's links[1] is m
    double signXc = 1.0, signXl = 1.0;                               ///< +1 if the joint's links[1] is e, l
    Vec2 pinXcOnKnown{0, 0}, pinXcOnE{0, 0}, pinDOnE{0, 0}, pinDOnM{0, 0}, pinBOnM{0, 0};
    Vec2 pinXlOnKnown{0, 0}, pinXlOnL{0, 0}, pinBOnL{0, 0};
    Vec2 endOnE{0, 0}, endOnM{0, 0};            ///< the cylinder's ends E (on e) and F (on m)
    Vec2 XcToD{0, 0}, DToB{0, 0}, XlToB{1, 0};  ///< as drawn
    double Ll = 1.0;                            ///< |B − X_l|
    CylinderTriangle triangle;                  ///< E, D, F
};

/// The group's terms when it fits the pattern (read off its rows), else nothing.
std::optional<CylinderRRRTerms> matchCylinderRRR(const Mechanism& mechanism, const Plan& plan, const Group& group);
/// Stages up to `last`. False (bodies untouched) where the cylinder's angle at D or the
/// dyad's transmission nearly vanishes, or a body would turn far from its previous
/// configuration: the caller runs the numeric solve instead.
bool cylinderRRRForward(const CylinderRRRTerms& t, std::span<BodyState> bodies, double x, double xd, double xdd,
                        Stage last);
/// False when the equilibrium is near singular (the caller falls back to the numeric solve).
bool cylinderRRRBackward(const CylinderRRRTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                         std::span<JointReaction> reactions, std::span<double> efforts);

// ----- cylinder dyad ----------------------------------------------------------------------

struct CylinderDyadTerms {
    std::uint32_t p = 0, q = 0;                        ///< the body on A and R, the body with the slot's pin Q
    std::uint32_t knownA = 0;                          ///< the known body at A (0: ground)
    std::uint32_t slotHolder = 0;                      ///< the known body holding the slot (0: ground)
    std::uint32_t driver = 0;                          ///< index of the driver in x, xd, xdd (and the efforts)
    std::uint32_t jointA = 0, jointR = 0, jointQ = 0;  ///< JointId indices
    double signA = 1.0, signR = 1.0;                   ///< +1 if the joint's links[1] is p (A), q (R)
    Vec2 pinAOnKnown{0, 0}, pinAOnP{0, 0}, pinROnP{0, 0}, pinROnQ{0, 0}, pinQOnQ{0, 0};
    Vec2 endOnP{0, 0}, endOnQ{0, 0};  ///< the cylinder's ends E (on p) and F (on q)
    Vec2 AtoR{1, 0}, RtoQ{0, 0};      ///< as drawn
    Vec2 slotPoint{0, 0};             ///< the slot's point in its holder's frame
    Vec2 normal{0, 1};                ///< the slot's unit normal in its holder's frame
    CylinderTriangle triangle;        ///< E, R, F
};

/// The group's terms when it fits the pattern (read off its rows), else nothing.
std::optional<CylinderDyadTerms> matchCylinderDyad(const Mechanism& mechanism, const Plan& plan, const Group& group);
/// Stages up to `last`. False (bodies untouched) where the cylinder's angle at R or the
/// pair's transmission to the slot nearly vanishes, the slot's line is out of reach, or a
/// body would turn far from its previous configuration: the caller runs the numeric solve.
bool cylinderDyadForward(const CylinderDyadTerms& t, std::span<BodyState> bodies, double x, double xd, double xdd,
                         Stage last);
/// False when the equilibrium is near singular (the caller falls back to the numeric solve).
bool cylinderDyadBackward(const CylinderDyadTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                          std::span<JointReaction> reactions, std::span<double> efforts);

using TermStore = std::tuple<std::vector<CrankTerms>, std::vector<SliderTerms>, std::vector<RevoluteDistanceTerms>,
                             std::vector<RevoluteSlotTerms>, std::vector<PrismaticSlotTerms>, std::vector<RRRTerms>,
                             std::vector<RRPTerms>, std::vector<RPRTerms>, std::vector<PRPTerms>, std::vector<RPPTerms>,
                             std::vector<TriadTerms>, std::vector<DrivenDyadTerms>, std::vector<CylinderRRRTerms>,
                             std::vector<CylinderDyadTerms>>;

}  // namespace dyad::patterns
