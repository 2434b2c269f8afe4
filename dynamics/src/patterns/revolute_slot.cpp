// The revolute + slot kernel: the body turns about its pivot O and a slot joins it to a
// known body m. Pin on the body: the pin's circle about O meets m's line (as RRP); slot in
// the body: the body's line passes through m's pin (a slotted lever, as RPR). The
// equilibrium: the slot's normal force from the moments about O, then the pivot's force.
#include "patterns.hpp"

namespace dyad::patterns {

bool matchRevoluteSlot(const ClosedFormLayout& layout) { return layout.kind == GroupKind::revoluteSlot; }

RevoluteSlotTerms compileRevoluteSlot(const Mechanism& mechanism, const Plan&, const Group& group,
                                      const ClosedFormLayout& layout, std::span<const char> keepAngle)
{
    RevoluteSlotTerms t;
    t.body = layout.bodies[0].index();
    t.known = otherBody(layout, 0, t.body);
    t.other = otherBody(layout, 1, t.body);
    t.pin = jointTerm(mechanism, layout, 0, t.body);
    t.slot = jointTerm(mechanism, layout, 1, t.body);
    t.pinOnBody = t.slot.second == t.body;
    const Vec2 O0 = layout.geometry[0].point;
    const Vec2 P0 = layout.geometry[1].point;
    t.pivotOnKnown = localPoint(mechanism, t.known, O0);
    t.pivotOnBody = localPoint(mechanism, t.body, O0);
    t.slotPointOnBody = localPoint(mechanism, t.body, P0);
    t.slotPointOnOther = localPoint(mechanism, t.other, P0);
    t.drawnArm = P0 - O0;
    t.L1 = t.drawnArm.norm();
    t.invL1 = t.L1 > 0.0 ? 1.0 / t.L1 : 0.0;
    t.offset = cross(t.slot.axis, P0 - O0);
    t.sigma = group.branch < 0 ? -1 : 1;
    t.keepAngle = keepAngle[t.body] != 0;
    return t;
}

ForwardResult revoluteSlotForward(const RevoluteSlotTerms& t, std::span<BodyState> bodies, const Drivers&, Stage last)
{
    BodyState& b = bodies[t.body];
    const BodyState& k = bodies[t.known];
    const BodyState& m = bodies[t.other];
    const Vec2 O = k.position(t.pivotOnKnown);
    if (t.pinOnBody) {
        const Vec2 u = m.turn(t.slot.axis);
        const CircleLine cl = rrpPosition(O, t.L1, m.position(t.slotPointOnOther), u, t.sigma);
        const double relative = cl.discriminant * (t.invL1 * t.invL1);
        if (relative < -kClosedFormEpsilon) return cannotAssemble(relative);
        setRotationBetween(b, t.drawnArm, cl.point - O, t.keepAngle);
        b.r = O - b.turn(t.pivotOnBody);
        if (relative <= kClosedFormEpsilon) return singularAt((cl.point - O).dot(u) * t.invL1, Stage::position);
        if (last == Stage::position) return {};
        const Vec2 P = b.position(t.slotPointOnBody);
        const Vec2 n = perp(u);
        const Vec2 r1 = P - O;
        const double den = r1.dot(u);
        const double sine = ratioOrZero(den, r1.norm());
        if (singularSine(sine)) return singularAt(sine, Stage::velocity);
        const Vec2 vO = velocityAt(k, O);
        const Vec2 vP = velocityAt(m, P);
        const double omega = (vP - vO).dot(n) / den;
        moveAbout(b, O, vO, omega);
        if (last == Stage::velocity) return {};
        const Vec2 aO = accelerationAt(k, O);
        const double slide = (vO + omega * perp(r1) - vP).dot(u);  // the pin along the slot
        const Vec2 rhs = accelerationAt(m, P) + (2.0 * m.omega * slide) * n - aO + (omega * omega) * r1;
        accelerateAbout(b, O, aO, rhs.dot(n) / den);
        return {};
    }
    const Vec2 P = m.position(t.slotPointOnOther);
    const LeverPosition lever = leverPosition(t.offset, O, P, t.sigma);
    if (!lever.failure.finding.ok()) return lever.failure;
    setRotationBetween(b, t.slot.axis, lever.axis, t.keepAngle);
    b.r = O - b.turn(t.pivotOnBody);
    if (!lever.toggle.finding.ok()) return lever.toggle;
    if (last == Stage::position) return {};
    // d = P − O = ρu + e·u⊥: ω = (v_P − v_O)·n/ρ
    const Vec2 u = b.turn(t.slot.axis);
    const Vec2 n = perp(u);
    const Vec2 d = P - O;
    const double rho = d.dot(u);
    const double sine = ratioOrZero(rho, d.norm());
    if (singularSine(sine)) return singularAt(sine, Stage::velocity);
    const Vec2 vO = velocityAt(k, O);
    const Vec2 relativeVelocity = velocityAt(m, P) - vO;
    const double omega = relativeVelocity.dot(n) / rho;
    moveAbout(b, O, vO, omega);
    if (last == Stage::velocity) return {};
    const Vec2 aO = accelerationAt(k, O);
    const double e = d.dot(n);
    const double rhoRate = relativeVelocity.dot(u) + e * omega;  // ρ̇ = b·u + eω
    // b'·n = ρα + 2ρ̇ω − eω²
    const double alpha = ((accelerationAt(m, P) - aO).dot(n) - 2.0 * rhoRate * omega + e * omega * omega) / rho;
    accelerateAbout(b, O, aO, alpha);
    return {};
}

bool revoluteSlotBackward(const RevoluteSlotTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                          std::span<JointReaction> reactions, std::span<double>)
{
    const BodyState& b = bodies[t.body];
    const Wrench w = effective[t.body];
    const Vec2 O = b.position(t.pivotOnBody);
    const Vec2 P = linePoint(t.slot, bodies);
    const Vec2 n = normalOf(t.slot, bodies);
    const double arm = cross(P - O, n);
    if (singularSine(ratioOrZero(arm, (P - O).norm()))) return false;
    const double nu = -momentAbout(w, b, O) / arm;  // the slot's normal force ν·n on b at P
    const Vec2 pinForce = -w.force - nu * n;
    writeForce(reactions, t.slot, nu * n);
    writeForce(reactions, t.pin, pinForce);
    push(effective, bodies, t.known, pinForce, 0.0, O);
    push(effective, bodies, t.other, nu * n, 0.0, P);
    return true;
}

}  // namespace dyad::patterns
