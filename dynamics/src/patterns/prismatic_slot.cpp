// The prismatic + slot kernel (e.g. the yoke of a Scotch yoke): the body turns with the
// known body k and slides along the guide until the slot holds. Pin on the body: the pin's
// line meets m's slot; slot in the body: two slides. The equilibrium: both normal forces
// from the applied force, the guide's couple about the pin.
#include "patterns.hpp"

namespace dyad::patterns {

bool matchPrismaticSlot(const ClosedFormLayout& layout) { return layout.kind == GroupKind::prismaticSlot; }

PrismaticSlotTerms compilePrismaticSlot(const Mechanism& mechanism, const Plan&, const Group&,
                                        const ClosedFormLayout& layout, std::span<const char>)
{
    PrismaticSlotTerms t;
    t.body = layout.bodies[0].index();
    t.known = otherBody(layout, 0, t.body);
    t.other = otherBody(layout, 1, t.body);
    t.guide = jointTerm(mechanism, layout, 0, t.body);
    t.slot = jointTerm(mechanism, layout, 1, t.body);
    t.pinOnBody = t.slot.second == t.body;
    t.guideAxis = layout.geometry[0].axis;
    t.slotAxis = layout.geometry[1].axis;
    const Vec2 P0 = layout.geometry[1].point;
    t.originOnKnown = localPoint(mechanism, t.known, mechanism.links()[t.body].origin);
    t.slotPointOnKnown = localPoint(mechanism, t.known, P0);
    t.slotPointOnOther = localPoint(mechanism, t.other, P0);
    t.slotPointOnBody = localPoint(mechanism, t.body, P0);
    return t;
}

ForwardResult prismaticSlotForward(const PrismaticSlotTerms& t, std::span<BodyState> bodies, const Drivers&, Stage last)
{
    BodyState& b = bodies[t.body];
    const BodyState& k = bodies[t.known];
    const BodyState& m = bodies[t.other];
    const Vec2 uJ = k.turn(t.guideAxis);
    const Vec2 pinAtRest = k.position(t.slotPointOnKnown);   // where b's point P would be at zero slide
    const Vec2 uS = (t.pinOnBody ? m : k).turn(t.slotAxis);  // a slot in b turns with k
    const Vec2 nS = perp(uS);
    double slide = 0.0;
    if (t.pinOnBody) {
        const double den = cross(uS, uJ);  // nS·uJ
        if (singularSine(den)) return singularAt(den, Stage::position);
        slide = nS.dot(m.position(t.slotPointOnOther) - pinAtRest) / den;
    }
    else {
        const TwoSlides slides = twoSlides(m.position(t.slotPointOnOther) - pinAtRest, uJ, uS);
        if (singularSine(slides.sine)) return singularAt(slides.sine, Stage::position);
        slide = slides.s1;
    }
    copyRotation(b, k);
    b.r = k.position(t.originOnKnown) + slide * uJ;
    if (last == Stage::position) return {};
    const Vec2 P = t.pinOnBody ? b.position(t.slotPointOnBody) : m.position(t.slotPointOnOther);
    const Vec2 vPk = velocityAt(k, P);
    const Vec2 vPm = velocityAt(m, P);
    if (t.pinOnBody) {
        // nS·(v_P(b) − v^m_P) = 0 with v_P(b) = v^k_P + ṡ uJ
        const double den = nS.dot(uJ);
        const double rate = nS.dot(vPm - vPk) / den;
        moveShifted(b, k, rate * uJ);
        if (last == Stage::velocity) return {};
        const double along = (velocityAt(b, P) - vPm).dot(uS);  // the pin in the slot
        // nS·(a_P(b) − a^m_P) = 2 ω_m (v_P − v^m_P)·uS
        const double slideAcceleration =
            (2.0 * m.omega * along -
             nS.dot(accelerationAt(k, P) + (2.0 * k.omega * rate) * perp(uJ) - accelerationAt(m, P))) /
            den;
        accelerateShifted(b, k, rate * uJ, slideAcceleration * uJ);
        return {};
    }
    const TwoSlides rates = twoSlides(vPm - vPk, uJ, uS);
    moveShifted(b, k, rates.s1 * uJ);
    if (last == Stage::velocity) return {};
    const double along = (vPm - velocityAt(b, P)).dot(uS);  // the pin along b's slot
    const Vec2 rhs = accelerationAt(m, P) - accelerationAt(k, P) - (2.0 * k.omega) * perp(rates.s1 * uJ + along * uS);
    const TwoSlides acc = twoSlides(rhs, uJ, uS);
    accelerateShifted(b, k, rates.s1 * uJ, acc.s1 * uJ);
    return {};
}

bool prismaticSlotBackward(const PrismaticSlotTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                           std::span<JointReaction> reactions, std::span<double>)
{
    const BodyState& b = bodies[t.body];
    const Wrench w = effective[t.body];
    const Vec2 P = linePoint(t.slot, bodies);
    const Vec2 nJ = normalOf(t.guide, bodies);
    const Vec2 nS = normalOf(t.slot, bodies);
    // W + ν nJ + κ nS = 0; the guide's couple about the pin P
    const TwoSlides normals = twoSlides(-w.force, nJ, nS);
    if (singularSine(normals.sine)) return false;
    const double mu = -momentAbout(w, b, P);
    writePrismatic(reactions, bodies, t.guide, normals.s1 * nJ, mu, P);
    writeForce(reactions, t.slot, normals.s2 * nS);
    push(effective, bodies, t.known, normals.s1 * nJ, mu, P);
    push(effective, bodies, t.other, normals.s2 * nS, 0.0, P);
    return true;
}

}  // namespace dyad::patterns
