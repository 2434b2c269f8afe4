// The crank kernel: one body on a revolute to a known body, turned by an angle or
// orientation driver (docs/numerics.md, "Closed forms" and "Reactions").
#include "patterns.hpp"

#include "dyad/assur/equations.hpp"

namespace dyad::patterns {

namespace {

std::uint32_t otherLink(const std::array<LinkId, 2>& links, std::uint32_t body)
{
    return links[0].index() == body ? links[1].index() : links[0].index();
}

}  // namespace

bool matchCrank(const ClosedFormLayout& layout)
{
    return layout.kind == GroupKind::crank && layout.hasDriver &&
           (layout.driverKind == RowKind::driveAngle || layout.driverKind == RowKind::driveOrientation);
}

CrankTerms compileCrank(const Mechanism& mechanism, const Plan& plan, const ClosedFormLayout& layout)
{
    const Row& driver = plan.rows[layout.driverRow];
    const std::uint32_t b = layout.bodies[0].index();
    const ClosedFormJoint& pin = layout.geometry[0];
    CrankTerms t;
    t.body = b;
    t.known = otherLink(pin.links, b);
    t.driver = static_cast<std::uint32_t>(layout.driverIndex);
    t.joint = layout.joints[0].index();
    t.offset = layout.driverOffset;
    if (driver.kind == RowKind::driveOrientation) {
        t.reference = 0;
        t.sign = 1.0;
    }
    else {
        t.reference = otherLink(driver.links, b);
        t.sign = driver.links[1].index() == b ? 1.0 : -1.0;
    }
    t.reactionSign = pin.links[1].index() == b ? 1.0 : -1.0;
    t.effortSign = driver.links[1].index() == b ? 1.0 : -1.0;
    t.pinOnKnown = pin.point - mechanism.links()[t.known].origin;
    t.pinOnBody = pin.point - mechanism.links()[b].origin;
    t.originAtPin = t.pinOnBody.isZero(0.0);
    return t;
}

void crankForward(const CrankTerms& t, std::span<BodyState> bodies, double x, double xd, double xdd, Stage last)
{
    BodyState& b = bodies[t.body];
    const BodyState& k = bodies[t.known];
    const BodyState& ref = bodies[t.reference];
    const double phi = ref.phi + t.sign * (x - t.offset);
    b.phi = phi;
    b.c = std::cos(phi);
    b.s = std::sin(phi);
    const bool onGround = t.known == 0;                                        // the pin fixed: O as drawn, at rest
    const Vec2 onKnown = onGround ? t.pinOnKnown : k.turn(t.pinOnKnown);       // O − r_k
    const Vec2 onBody = t.originAtPin ? Vec2(0.0, 0.0) : b.turn(t.pinOnBody);  // O − r_b
    const Vec2 O = onGround ? onKnown : Vec2(k.r + onKnown);
    b.r = t.originAtPin ? O : Vec2(O - onBody);
    if (last == Stage::position) return;
    const double omega = ref.omega + t.sign * xd;
    const Vec2 vO = onGround ? Vec2(0.0, 0.0) : Vec2(k.v + k.omega * perp(onKnown));
    b.omega = omega;
    b.v = t.originAtPin ? vO : Vec2(vO - omega * perp(onBody));
    if (last == Stage::velocity) return;
    const double alpha = ref.alpha + t.sign * xdd;
    const Vec2 aO = onGround ? Vec2(0.0, 0.0) : Vec2(k.a + k.alpha * perp(onKnown) - (k.omega * k.omega) * onKnown);
    b.alpha = alpha;
    b.a = t.originAtPin ? aO : Vec2(aO - alpha * perp(onBody) + (omega * omega) * onBody);
}

void crankBackward(const CrankTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                   std::span<JointReaction> reactions, std::span<double> efforts)
{
    const BodyState& b = bodies[t.body];
    const Wrench w = weighed(t.weight, b, effective[t.body]);
    const Vec2 onBody = t.originAtPin ? Vec2(0.0, 0.0) : b.turn(t.pinOnBody);  // O − r_b
    // Equilibrium of b: the pin's force −W.f, the driver's couple −M_W(O).
    const double torque = t.originAtPin ? -w.moment : cross(onBody, w.force) - w.moment;
    reactions[t.joint].force = -t.reactionSign * w.force;
    efforts[t.driver] = t.effortSign * torque;
    if (t.known != 0) {  // b pushes on k at O with W.f
        Wrench& k = effective[t.known];
        k.force += w.force;
        k.moment += cross(b.r + onBody - bodies[t.known].r, w.force);
    }
    if (t.reference != 0) effective[t.reference].moment -= torque;
}

}  // namespace dyad::patterns
