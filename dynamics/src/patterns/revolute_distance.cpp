// The revolute + distance driver kernel: the body turns about its pivot O so that its point
// E lies at the driven distance x from the point F of another body (circle ∩ circle, as the
// RRR dyad); the rates from d/dt |E − F| = ẋ, the equilibrium from the moments about O.
#include "patterns.hpp"

namespace dyad::patterns {

bool matchRevoluteDistance(const ClosedFormLayout& layout)
{
    return layout.kind == GroupKind::revoluteDistance && layout.hasDriver &&
           layout.driverKind == RowKind::driveDistance;
}

RevoluteDistanceTerms compileRevoluteDistance(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                              const ClosedFormLayout& layout, std::span<const char> keepAngle)
{
    const Row& driver = plan.rows[layout.driverRow];
    RevoluteDistanceTerms t;
    t.body = layout.bodies[0].index();
    t.known = otherBody(layout, 0, t.body);
    t.driver = static_cast<std::uint32_t>(layout.driverIndex);
    t.pin = jointTerm(mechanism, layout, 0, t.body);
    const std::size_t side = driver.links[1].index() == t.body ? 1 : 0;
    t.far = driver.links[1 - side].index();
    const Vec2 O0 = layout.geometry[0].point;
    const Vec2 E0 = layout.driverPoints[side];
    t.pivotOnKnown = localPoint(mechanism, t.known, O0);
    t.pivotOnBody = localPoint(mechanism, t.body, O0);
    t.drivenOnBody = localPoint(mechanism, t.body, E0);
    t.farOnFar = localPoint(mechanism, t.far, layout.driverPoints[1 - side]);
    t.drawnArm = E0 - O0;
    t.L1 = t.drawnArm.norm();
    t.invL1sq = 1.0 / (t.L1 * t.L1);
    t.sigma = group.branch < 0 ? -1 : 1;
    t.keepAngle = keepAngle[t.body] != 0;
    return t;
}

ForwardResult revoluteDistanceForward(const RevoluteDistanceTerms& t, std::span<BodyState> bodies, const Drivers& d,
                                      Stage last)
{
    const double x = d.x[t.driver];
    if (!(x >= 0.0)) return {Finding{StepStatus::cannotAssemble, "distance", x}, Stage::position};
    BodyState& b = bodies[t.body];
    const BodyState& k = bodies[t.known];
    const BodyState& f = bodies[t.far];
    const Vec2 O = k.position(t.pivotOnKnown);
    const Vec2 F = f.position(t.farOnFar);
    const CircleCircle cc = rrrPosition(O, t.L1, F, x, t.sigma);
    const double relative = cc.discriminant * t.invL1sq;
    if (cc.degenerate)
        return relative < -kClosedFormEpsilon ? cannotAssemble(relative) : singularAt(0.0, Stage::position);
    if (relative < -kClosedFormEpsilon) return cannotAssemble(relative);
    setRotationBetween(b, t.drawnArm, cc.point - O, t.keepAngle);
    b.r = O - b.turn(t.pivotOnBody);
    if (relative <= kClosedFormEpsilon)
        return singularAt(ratioOrZero(cross(cc.point - O, cc.point - F), t.L1 * x), Stage::position);
    if (last == Stage::position) return {};
    // ω·(E−O)×e = ẋ − e·(v_O − v_F), e the unit vector F→E
    const Vec2 E = b.position(t.drivenOnBody);
    const Vec2 delta = E - F;
    const double length = delta.norm();
    const Vec2 arm = E - O;
    const Vec2 e = length > 0.0 ? Vec2(delta / length) : Vec2(0.0, 0.0);
    const double den = cross(arm, e);
    const double sine = ratioOrZero(den, arm.norm());
    if (!(length > 0.0) || singularSine(sine)) return singularAt(sine, Stage::velocity);
    const Vec2 vO = velocityAt(k, O);
    const Vec2 vF = velocityAt(f, F);
    const double omega = (d.xd[t.driver] - e.dot(vO - vF)) / den;
    moveAbout(b, O, vO, omega);
    if (last == Stage::velocity) return {};
    // ẍ = e·δ̈ + (|δ̇|² − (e·δ̇)²)/|δ|,  δ̈ = a_O + α(E−O)⊥ − ω²(E−O) − a_F
    const Vec2 deltaRate = vO + omega * perp(arm) - vF;
    const double along = e.dot(deltaRate);
    const Vec2 aO = accelerationAt(k, O);
    const Vec2 aF = accelerationAt(f, F);
    const double rhs =
        d.xdd[t.driver] - (deltaRate.squaredNorm() - along * along) / length - e.dot(aO - (omega * omega) * arm - aF);
    accelerateAbout(b, O, aO, rhs / den);
    return {};
}

bool revoluteDistanceBackward(const RevoluteDistanceTerms& t, std::span<const BodyState> bodies,
                              std::span<Wrench> effective, std::span<JointReaction> reactions,
                              std::span<double> efforts)
{
    const BodyState& b = bodies[t.body];
    const Wrench w = effective[t.body];
    const Vec2 E = b.position(t.drivenOnBody);
    const Vec2 F = bodies[t.far].position(t.farOnFar);
    const Vec2 O = b.position(t.pivotOnBody);
    const double length = (E - F).norm();
    if (!(length > 0.0)) return false;
    const Vec2 e = (E - F) / length;  // the effort pushes E away from F
    const double arm = cross(E - O, e);
    if (singularSine(ratioOrZero(arm, (E - O).norm()))) return false;
    // the driver's force κ·e at E; moments about the pivot O
    const double kappa = -momentAbout(w, b, O) / arm;
    const Vec2 pinForce = -w.force - kappa * e;
    writeForce(reactions, t.pin, pinForce);
    efforts[t.driver] = kappa;
    push(effective, bodies, t.known, pinForce, 0.0, O);
    push(effective, bodies, t.far, kappa * e, 0.0, F);
    return true;
}

}  // namespace dyad::patterns
