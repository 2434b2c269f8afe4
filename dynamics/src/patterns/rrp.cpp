// The RRP dyad kernel (also PRR, its bodies reordered by the layout): the crank k turns
// about A, its pin B lies on the slider's guide line (circle ∩ line); the rates from the
// 2×2 system in ω_k and the slide; the equilibrium from the balance along the guide and
// the crank's moments about B, then the guide's normal force and couple.
#include "patterns.hpp"

namespace dyad::patterns {

bool matchRRP(const ClosedFormLayout& layout) { return layout.kind == GroupKind::RRP; }

RRPTerms compileRRP(const Mechanism& mechanism, const Plan&, const Group& group, const ClosedFormLayout& layout,
                    std::span<const char> keepAngle)
{
    RRPTerms t;
    t.crank = layout.bodies[0].index();
    t.slider = layout.bodies[1].index();
    t.a = otherBody(layout, 0, t.crank);
    t.guide = otherBody(layout, 2, t.slider);
    t.joints = {jointTerm(mechanism, layout, 0, t.crank), jointTerm(mechanism, layout, 1, t.crank),
                jointTerm(mechanism, layout, 2, t.slider)};
    t.axis = layout.geometry[2].axis;
    const Vec2 A0 = layout.geometry[0].point;
    const Vec2 B0 = layout.geometry[1].point;
    t.pinAOnKnown = localPoint(mechanism, t.a, A0);
    t.pinAOnCrank = localPoint(mechanism, t.crank, A0);
    t.pinBOnCrank = localPoint(mechanism, t.crank, B0);
    t.pinBOnGuide = localPoint(mechanism, t.guide, B0);
    t.sliderOnGuide = localPoint(mechanism, t.guide, mechanism.links()[t.slider].origin);
    t.drawnArm = B0 - A0;
    t.L1 = layout.lengths[0];
    t.invL1 = 1.0 / t.L1;
    t.invL1sq = t.invL1 * t.invL1;
    t.sigma = group.branch < 0 ? -1 : 1;
    t.keepAngle = keepAngle[t.crank] != 0;
    return t;
}

ForwardResult rrpForward(const RRPTerms& t, std::span<BodyState> bodies, const Drivers&, Stage last)
{
    BodyState& k = bodies[t.crank];
    BodyState& s = bodies[t.slider];
    const BodyState& m = bodies[t.a];
    const BodyState& g = bodies[t.guide];
    const Vec2 A = m.position(t.pinAOnKnown);
    const Vec2 u = g.turn(t.axis);  // the slider turns with its guide
    const CircleLine cl = rrpPosition(A, t.L1, g.position(t.pinBOnGuide), u, t.sigma);
    const double relative = cl.discriminant * t.invL1sq;
    if (relative < -kClosedFormEpsilon) return cannotAssemble(relative);
    copyRotation(s, g);
    s.r = g.position(t.sliderOnGuide) + cl.along * u;
    setRotationBetween(k, t.drawnArm, cl.point - A, t.keepAngle);
    k.r = A - k.turn(t.pinAOnCrank);
    if (relative <= kClosedFormEpsilon) return singularAt((cl.point - A).dot(u) * t.invL1, Stage::position);
    if (last == Stage::position) return {};
    const Vec2 B = k.position(t.pinBOnCrank);
    const Vec2 n = perp(u);
    const Vec2 r1 = B - A;
    const double den = r1.dot(u);
    const double sine = den * t.invL1;  // |r1| = L1
    if (singularSine(sine)) return singularAt(sine, Stage::velocity);
    const Vec2 vA = velocityAt(m, A);
    // ω_k r1⊥ − ṡ u = v^g_B − v_A
    const Vec2 b = velocityAt(g, B) - vA;
    const double omega = b.dot(n) / den;
    const double slide = omega * cross(r1, u) - b.dot(u);
    moveAbout(k, A, vA, omega);
    moveShifted(s, g, slide * u);
    if (last == Stage::velocity) return {};
    const Vec2 aA = accelerationAt(m, A);
    // α_k r1⊥ − s̈ u = a^g_B + 2ω_g ṡ n − a_A + ω_k² r1
    const Vec2 e = accelerationAt(g, B) + (2.0 * g.omega * slide) * n - aA + (omega * omega) * r1;
    const double alpha = e.dot(n) / den;
    const double slideAcceleration = alpha * cross(r1, u) - e.dot(u);
    accelerateAbout(k, A, aA, alpha);
    accelerateShifted(s, g, slide * u, slideAcceleration * u);
    return {};
}

bool rrpBackward(const RRPTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double>)
{
    const BodyState& k = bodies[t.crank];
    const BodyState& s = bodies[t.slider];
    const Wrench wk = effective[t.crank];
    const Wrench ws = effective[t.slider];
    const Vec2 A = k.position(t.pinAOnCrank);
    const Vec2 B = k.position(t.pinBOnCrank);
    const Vec2 u = axisOf(t.joints[2], bodies);
    const Vec2 n = perp(u);
    const Vec2 ra = A - B;
    const double sine = ratioOrZero(u.dot(ra), ra.norm());
    if (singularSine(sine)) return false;
    const Vec2 F = wk.force + ws.force;
    // u·f_A = −F·u ;  r_a×f_A = −M_k(B)  (f_A on k at A)
    const double b1 = -F.dot(u);
    const double b2 = -momentAbout(wk, k, B);
    const Vec2 a2 = perp(ra);
    const Vec2 fA = (b2 * perp(u) - b1 * perp(a2)) / cross(u, a2);
    const Vec2 fB = -wk.force - fA;  // on k from s
    const double nu = -(F + fA).dot(n);
    const double mu = -momentAbout(ws, s, B);  // the guide's couple on s about B
    writeForce(reactions, t.joints[0], fA);
    writeForce(reactions, t.joints[1], fB);
    writePrismatic(reactions, bodies, t.joints[2], nu * n, mu, B);
    push(effective, bodies, t.a, fA, 0.0, A);
    push(effective, bodies, t.guide, nu * n, mu, B);
    return true;
}

}  // namespace dyad::patterns
