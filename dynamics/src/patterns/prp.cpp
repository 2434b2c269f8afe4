// The PRP dyad kernel: i slides on a, j slides on c, pinned together at B: B = a's line ∩
// c's line (two slides), each body turning with its guide; the equilibrium: the couples
// of both guides about B, their normal forces from the dyad's total force.
#include "patterns.hpp"

namespace dyad::patterns {

bool matchPRP(const ClosedFormLayout& layout) { return layout.kind == GroupKind::PRP; }

PRPTerms compilePRP(const Mechanism& mechanism, const Plan&, const Group&, const ClosedFormLayout& layout,
                    std::span<const char>)
{
    PRPTerms t;
    t.i = layout.bodies[0].index();
    t.j = layout.bodies[1].index();
    t.a = otherBody(layout, 0, t.i);
    t.c = otherBody(layout, 2, t.j);
    t.joints = {jointTerm(mechanism, layout, 0, t.i), jointTerm(mechanism, layout, 1, t.j),
                jointTerm(mechanism, layout, 2, t.j)};
    t.axis1 = layout.geometry[0].axis;
    t.axis2 = layout.geometry[2].axis;
    const Vec2 B0 = layout.geometry[1].point;
    t.pinBOnA = localPoint(mechanism, t.a, B0);
    t.pinBOnC = localPoint(mechanism, t.c, B0);
    t.pinBOnI = localPoint(mechanism, t.i, B0);
    t.originIOnA = localPoint(mechanism, t.a, mechanism.links()[t.i].origin);
    t.originJOnC = localPoint(mechanism, t.c, mechanism.links()[t.j].origin);
    return t;
}

ForwardResult prpForward(const PRPTerms& t, std::span<BodyState> bodies, const Drivers&, Stage last)
{
    BodyState& bi = bodies[t.i];
    BodyState& bj = bodies[t.j];
    const BodyState& ka = bodies[t.a];
    const BodyState& kc = bodies[t.c];
    const Vec2 u1 = ka.turn(t.axis1);
    const Vec2 u2 = kc.turn(t.axis2);
    // B = B_a + s1 u1 = B_c + s2 u2  ⇒  s1 u1 + (−s2) u2 = B_c − B_a
    const TwoSlides slides = twoSlides(kc.position(t.pinBOnC) - ka.position(t.pinBOnA), u1, u2);
    if (singularSine(slides.sine)) return singularAt(slides.sine, Stage::position);
    copyRotation(bi, ka);
    bi.r = ka.position(t.originIOnA) + slides.s1 * u1;
    copyRotation(bj, kc);
    bj.r = kc.position(t.originJOnC) - slides.s2 * u2;
    if (last == Stage::position) return {};
    const Vec2 B = bi.position(t.pinBOnI);
    // ṡ1 u1 − ṡ2 u2 = v^c_B − v^a_B (the same directions: no new singularity)
    const TwoSlides rates = twoSlides(velocityAt(kc, B) - velocityAt(ka, B), u1, u2);
    const Vec2 rate1 = rates.s1 * u1;
    const Vec2 rate2 = -rates.s2 * u2;
    moveShifted(bi, ka, rate1);
    moveShifted(bj, kc, rate2);
    if (last == Stage::velocity) return {};
    const Vec2 b = (accelerationAt(kc, B) + (2.0 * kc.omega) * perp(rate2)) -
                   (accelerationAt(ka, B) + (2.0 * ka.omega) * perp(rate1));
    const TwoSlides acc = twoSlides(b, u1, u2);
    accelerateShifted(bi, ka, rate1, acc.s1 * u1);
    accelerateShifted(bj, kc, rate2, -acc.s2 * u2);
    return {};
}

bool prpBackward(const PRPTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double>)
{
    const BodyState& bi = bodies[t.i];
    const BodyState& bj = bodies[t.j];
    const Wrench wi = effective[t.i];
    const Wrench wj = effective[t.j];
    const Vec2 B = bi.position(t.pinBOnI);
    const Vec2 n1 = normalOf(t.joints[0], bodies);
    const Vec2 n3 = normalOf(t.joints[2], bodies);
    const TwoSlides normals = twoSlides(-(wi.force + wj.force), n1, n3);  // ν1 n1 + ν3 n3 = −F
    if (singularSine(normals.sine)) return false;
    const Vec2 f1 = normals.s1 * n1;  // on i from a
    const Vec2 f3 = normals.s2 * n3;  // on j from c
    const double mu1 = -momentAbout(wi, bi, B);
    const double mu3 = -momentAbout(wj, bj, B);
    writePrismatic(reactions, bodies, t.joints[0], f1, mu1, B);
    writeForce(reactions, t.joints[1], -wj.force - f3);  // on j from i
    writePrismatic(reactions, bodies, t.joints[2], f3, mu3, B);
    push(effective, bodies, t.a, f1, mu1, B);
    push(effective, bodies, t.c, f3, mu3, B);
    return true;
}

}  // namespace dyad::patterns
