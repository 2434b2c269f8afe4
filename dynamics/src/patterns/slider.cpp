// The slider kernel: one body on a prismatic joint to a known body, driven along it
// (docs/numerics.md, "Closed forms"): the body turns with the known one and is shifted by
// the slide x along the axis; its equilibrium splits the applied force along the axis (the
// effort) and across it (the normal force), the couple about the joint's point.
#include "patterns.hpp"

namespace dyad::patterns {

bool matchSlider(const ClosedFormLayout& layout)
{
    return layout.kind == GroupKind::slider && layout.hasDriver && layout.driverKind == RowKind::driveSlide;
}

SliderTerms compileSlider(const Mechanism& mechanism, const Plan& plan, const Group&, const ClosedFormLayout& layout,
                          std::span<const char>)
{
    const Row& driver = plan.rows[layout.driverRow];
    SliderTerms t;
    t.body = layout.bodies[0].index();
    t.known = otherBody(layout, 0, t.body);
    t.driver = static_cast<std::uint32_t>(layout.driverIndex);
    t.joint = jointTerm(mechanism, layout, 0, t.body);
    t.sign = t.joint.second == t.body ? 1.0 : -1.0;
    t.effortSign = driver.links[1].index() == t.body ? 1.0 : -1.0;
    t.originOnKnown = localPoint(mechanism, t.known, mechanism.links()[t.body].origin);
    return t;
}

ForwardResult sliderForward(const SliderTerms& t, std::span<BodyState> bodies, const Drivers& d, Stage last)
{
    BodyState& b = bodies[t.body];
    const BodyState& k = bodies[t.known];
    const Vec2 u = k.turn(t.joint.axis);  // b and k turn together
    copyRotation(b, k);
    b.r = k.position(t.originOnKnown) + (t.sign * d.x[t.driver]) * u;
    if (last == Stage::position) return {};
    const Vec2 rate = (t.sign * d.xd[t.driver]) * u;
    moveShifted(b, k, rate);
    if (last == Stage::velocity) return {};
    accelerateShifted(b, k, rate, (t.sign * d.xdd[t.driver]) * u);
    return {};
}

bool sliderBackward(const SliderTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                    std::span<JointReaction> reactions, std::span<double> efforts)
{
    const BodyState& b = bodies[t.body];
    const Wrench w = effective[t.body];
    const Vec2 P = linePoint(t.joint, bodies);
    const Vec2 u = axisOf(t.joint, bodies);
    const Vec2 n = perp(u);
    // W + ν n + κ u = 0 (κ: the driver's force along u at P), the joint's couple μ about P.
    const double nu = -w.force.dot(n);
    const double kappa = -w.force.dot(u);
    const double mu = -momentAbout(w, b, P);
    writePrismatic(reactions, bodies, t.joint, nu * n, mu, P);
    efforts[t.driver] = t.effortSign * kappa;
    push(effective, bodies, t.known, -w.force, mu, P);
    return true;
}

}  // namespace dyad::patterns
