// The RPP dyad kernel (also PPR, its bodies reordered by the layout): X is pinned at Z to
// m and slides on Y, Y slides on K; both turn with K, so Z = Z_K + s_Y u_K + s_X u_XY
// (two slides); the equilibrium: both normal forces from Y's force balance, the couples
// about Z.
#include "patterns.hpp"

namespace dyad::patterns {

bool matchRPP(const ClosedFormLayout& layout) { return layout.kind == GroupKind::RPP; }

RPPTerms compileRPP(const Mechanism& mechanism, const Plan&, const Group&, const ClosedFormLayout& layout,
                    std::span<const char>)
{
    RPPTerms t;
    t.X = layout.bodies[0].index();
    t.Y = layout.bodies[1].index();
    t.m = otherBody(layout, 0, t.X);
    t.K = otherBody(layout, 2, t.Y);
    t.joints = {jointTerm(mechanism, layout, 0, t.X), jointTerm(mechanism, layout, 1, t.X),
                jointTerm(mechanism, layout, 2, t.Y)};
    t.axisXY = layout.geometry[1].axis;
    t.axisYK = layout.geometry[2].axis;
    const Vec2 Z0 = layout.geometry[0].point;
    t.pinOnKnown = localPoint(mechanism, t.m, Z0);
    t.pinOnK = localPoint(mechanism, t.K, Z0);
    t.pinOnX = localPoint(mechanism, t.X, Z0);
    t.originXOnK = localPoint(mechanism, t.K, mechanism.links()[t.X].origin);
    t.originYOnK = localPoint(mechanism, t.K, mechanism.links()[t.Y].origin);
    return t;
}

ForwardResult rppForward(const RPPTerms& t, std::span<BodyState> bodies, const Drivers&, Stage last)
{
    BodyState& x = bodies[t.X];
    BodyState& y = bodies[t.Y];
    const BodyState& m = bodies[t.m];
    const BodyState& K = bodies[t.K];
    const Vec2 uXY = K.turn(t.axisXY);
    const Vec2 uK = K.turn(t.axisYK);
    const Vec2 Z = m.position(t.pinOnKnown);
    const TwoSlides slides = twoSlides(Z - K.position(t.pinOnK), uXY, uK);
    if (singularSine(slides.sine)) return singularAt(slides.sine, Stage::position);
    copyRotation(y, K);
    y.r = K.position(t.originYOnK) + slides.s2 * uK;
    copyRotation(x, K);
    x.r = K.position(t.originXOnK) + (slides.s2 * uK + slides.s1 * uXY);
    if (last == Stage::position) return {};
    // the same directions: no new singularity
    const TwoSlides rates = twoSlides(velocityAt(m, Z) - velocityAt(K, Z), uXY, uK);
    const Vec2 rateY = rates.s2 * uK;
    const Vec2 rateX = rateY + rates.s1 * uXY;  // X relative to K
    moveShifted(y, K, rateY);
    moveShifted(x, K, rateX);
    if (last == Stage::velocity) return {};
    // a_Z = a^K_Z + s̈Y uK + s̈X uXY + 2ω_K (ṡY uK + ṡX uXY)⊥
    const Vec2 b = accelerationAt(m, Z) - accelerationAt(K, Z) - (2.0 * K.omega) * perp(rateX);
    const TwoSlides acc = twoSlides(b, uXY, uK);
    accelerateShifted(y, K, rateY, acc.s2 * uK);
    accelerateShifted(x, K, rateX, acc.s2 * uK + acc.s1 * uXY);
    return {};
}

bool rppBackward(const RPPTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double>)
{
    const BodyState& x = bodies[t.X];
    const BodyState& y = bodies[t.Y];
    const Wrench wx = effective[t.X];
    const Wrench wy = effective[t.Y];
    const Vec2 Z = x.position(t.pinOnX);
    const Vec2 nXY = normalOf(t.joints[1], bodies);
    const Vec2 nK = normalOf(t.joints[2], bodies);
    // on Y: −νX nXY + νY nK = −F_Y  (νX nXY: the force of Y on X)
    const TwoSlides normals = twoSlides(-wy.force, nXY, nK);
    if (singularSine(normals.sine)) return false;
    const Vec2 onX = -normals.s1 * nXY;  // of Y on X
    const Vec2 onY = normals.s2 * nK;    // of K on Y
    const double muX = -momentAbout(wx, x, Z);
    const double muY = muX - momentAbout(wy, y, Z);
    const Vec2 pinForce = -wx.force - onX;
    writeForce(reactions, t.joints[0], pinForce);
    writePrismatic(reactions, bodies, t.joints[1], onX, muX, Z);
    writePrismatic(reactions, bodies, t.joints[2], onY, muY, Z);
    push(effective, bodies, t.m, pinForce, 0.0, Z);
    push(effective, bodies, t.K, onY, muY, Z);
    return true;
}

}  // namespace dyad::patterns
