// The RPR dyad kernel (with an offset guide): i turns about A, j about C, and they slide
// along each other, so they turn together with i's line through C (a lever through a
// point); ω and α from d = C − A = ρu + e·u⊥; the equilibrium from j's moments about C
// (the prismatic's couple), then the balance along u and about C of the whole dyad.
#include "patterns.hpp"

namespace dyad::patterns {

bool matchRPR(const ClosedFormLayout& layout) { return layout.kind == GroupKind::RPR; }

RPRTerms compileRPR(const Mechanism& mechanism, const Plan&, const Group& group, const ClosedFormLayout& layout,
                    std::span<const char> keepAngle)
{
    RPRTerms t;
    t.i = layout.bodies[0].index();
    t.j = layout.bodies[1].index();
    t.a = otherBody(layout, 0, t.i);
    t.c = otherBody(layout, 2, t.j);
    t.joints = {jointTerm(mechanism, layout, 0, t.i), jointTerm(mechanism, layout, 1, t.j),
                jointTerm(mechanism, layout, 2, t.j)};
    t.axis = layout.geometry[1].axis;
    const Vec2 A0 = layout.geometry[0].point;
    const Vec2 C0 = layout.geometry[2].point;
    t.pinAOnKnown = localPoint(mechanism, t.a, A0);
    t.pinCOnKnown = localPoint(mechanism, t.c, C0);
    t.pinAOnI = localPoint(mechanism, t.i, A0);
    t.pinCOnJ = localPoint(mechanism, t.j, C0);
    t.offset = cross(t.axis, C0 - A0);
    t.sigma = group.branch < 0 ? -1 : 1;
    t.keepAngle = keepAngle[t.i] != 0 || keepAngle[t.j] != 0;
    return t;
}

ForwardResult rprForward(const RPRTerms& t, std::span<BodyState> bodies, const Drivers&, Stage last)
{
    BodyState& bi = bodies[t.i];
    BodyState& bj = bodies[t.j];
    const BodyState& ka = bodies[t.a];
    const BodyState& kc = bodies[t.c];
    const Vec2 A = ka.position(t.pinAOnKnown);
    const Vec2 C = kc.position(t.pinCOnKnown);
    const LeverPosition lever = leverPosition(t.offset, A, C, t.sigma);
    if (!lever.failure.finding.ok()) return lever.failure;
    setRotationBetween(bi, t.axis, lever.axis, t.keepAngle);
    bi.r = A - bi.turn(t.pinAOnI);
    copyRotation(bj, bi);
    bj.r = C - bj.turn(t.pinCOnJ);
    if (!lever.toggle.finding.ok()) return lever.toggle;
    if (last == Stage::position) return {};
    const Vec2 u = bi.turn(t.axis);
    const Vec2 n = perp(u);
    const Vec2 d = C - A;
    const double rho = d.dot(u);
    const double sine = ratioOrZero(rho, d.norm());
    if (singularSine(sine)) return singularAt(sine, Stage::velocity);
    const Vec2 vA = velocityAt(ka, A);
    const Vec2 vC = velocityAt(kc, C);
    const double omega = (vC - vA).dot(n) / rho;
    moveAbout(bi, A, vA, omega);
    moveAbout(bj, C, vC, omega);
    if (last == Stage::velocity) return {};
    const Vec2 aA = accelerationAt(ka, A);
    const Vec2 aC = accelerationAt(kc, C);
    const double e = d.dot(n);
    const double rhoRate = (vC - vA).dot(u) + e * omega;  // ρ̇ = b·u + eω
    // b'·n = ρα + 2ρ̇ω − eω²
    const double alpha = ((aC - aA).dot(n) - 2.0 * rhoRate * omega + e * omega * omega) / rho;
    accelerateAbout(bi, A, aA, alpha);
    accelerateAbout(bj, C, aC, alpha);
    return {};
}

bool rprBackward(const RPRTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double>)
{
    const BodyState& bi = bodies[t.i];
    const BodyState& bj = bodies[t.j];
    const Wrench wi = effective[t.i];
    const Wrench wj = effective[t.j];
    const Vec2 A = bi.position(t.pinAOnI);
    const Vec2 C = bj.position(t.pinCOnJ);
    const Vec2 u = axisOf(t.joints[1], bodies);
    const Vec2 n = perp(u);
    const Vec2 d = C - A;
    if (singularSine(ratioOrZero(u.dot(d), d.norm()))) return false;
    const double mj = momentAbout(wj, bj, C);
    const double mu = -mj;  // the prismatic's couple on j about C
    // u·f_A = −F_i·u ;  (A−C)×f_A = −(M_i(C) + M_j(C))  (f_A on i at A)
    const double b1 = -wi.force.dot(u);
    const double b2 = -(momentAbout(wi, bi, C) + mj);
    const Vec2 a2 = perp(A - C);
    const Vec2 fA = (b2 * perp(u) - b1 * perp(a2)) / cross(u, a2);
    const Vec2 fC = -wi.force - wj.force - fA;  // on j from c
    writeForce(reactions, t.joints[0], fA);
    writePrismatic(reactions, bodies, t.joints[1], (wi.force + fA).dot(n) * n, mu, C);
    writeForce(reactions, t.joints[2], fC);
    push(effective, bodies, t.a, fA, 0.0, A);
    push(effective, bodies, t.c, fC, 0.0, C);
    return true;
}

}  // namespace dyad::patterns
