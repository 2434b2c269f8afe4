// The cylinder RRR kernel: a three-body group of four revolutes in a chain
// K_c –X_c– e –D– m –B– l –X_l– K_l (K_c, K_l known) holding a distance driver between e
// and m, the two bodies of the revolute D (a hydraulic cylinder between a four-bar's
// coupler and rocker, or crank and coupler). The driver sets the angle at D by the law of
// cosines in the triangle (E, D, F), E on e and F on m: with a = E − D, b = F − D,
// x² = |a|² + |b|² − 2|a||b| cos ψ, ψ the angle from a to b, its sign σ kept from the
// previous configuration. The pair {e, m} then turns as one body about X_c and the group
// is an RRR dyad on the circles |B − X_c| = |(D − X_c) + R_ψ(B − D)|, |B − X_l| = L_l,
// its side also kept from the previous configuration. Rates: ρ̇ = x ẋ / (a × b) and
// ρ̈ = (x ẍ + ẋ² − ρ̇² a·b) / (a × b) for the turn of m relative to e, then B's velocity
// and acceleration from both sides, a 2×2 by Cramer's rule. Equilibrium: l's moment about
// X_l and the pair's about X_c give B's pin force, m's moment about D the cylinder's
// force, the force balances the pins D, X_c, X_l.
#include <algorithm>
#include <vector>

#include "dyad/assur/sweep.hpp"
#include "patterns.hpp"

namespace dyad::patterns {

namespace {

/// Below this sin² of the dyad's transmission angle at B the kernel hands the
/// configuration to the numeric solve (as drivenDyad; the cylinder's angle at D:
/// kCylinderFallbackSineSq).
constexpr double kFallbackSineSq = 1e-2;
/// rad: a larger turn of a body from the previous configuration is a jump the warm-started
/// numeric solve may not follow; it decides (as the triad and drivenDyad kernels).
constexpr double kMaxTurn = 0.25;

bool joins(const Joint& joint, LinkId a, LinkId b)
{
    return (joint.links[0] == a && joint.links[1] == b) || (joint.links[0] == b && joint.links[1] == a);
}

bool touches(const Joint& joint, LinkId a) { return joint.links[0] == a || joint.links[1] == a; }

LinkId other(const Joint& joint, LinkId a) { return joint.links[0] == a ? joint.links[1] : joint.links[0]; }

bool smallTurn(const BodyState& body, double c, double s) { return c * body.c + s * body.s > std::cos(kMaxTurn); }

}  // namespace

std::optional<CylinderRRRTerms> matchCylinderRRR(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    if (group.links.size() != 3 || group.rows.size() != 9) return std::nullopt;
    const Row* driver = nullptr;
    std::vector<JointId> pins;
    for (std::uint32_t r : group.rows) {
        const Row& row = plan.rows[r];
        switch (row.kind) {
        case RowKind::driveDistance:
            if (driver) return std::nullopt;
            driver = &row;
            break;
        case RowKind::pinX:
            if (!row.joint || mechanism.joint(*row.joint).type != JointType::revolute) return std::nullopt;
            pins.push_back(*row.joint);
            break;
        case RowKind::pinY: break;
        default: return std::nullopt;
        }
    }
    if (!driver || pins.size() != 4 || driverIndex(plan, *driver) < 0 || !driver->actuator) return std::nullopt;
    const Actuator& actuator = mechanism.actuator(*driver->actuator);
    if (!inGroup(group, actuator.links[0]) || !inGroup(group, actuator.links[1])) return std::nullopt;
    // D: the revolute between the driver's two bodies; e the one of them on a known body.
    const auto find = [&](auto&& fits) -> const Joint* {
        const Joint* found = nullptr;
        for (JointId id : pins) {
            const Joint& joint = mechanism.joint(id);
            if (fits(joint)) {
                if (found) return nullptr;
                found = &joint;
            }
        }
        return found;
    };
    const auto idOf = [&](const Joint* joint) {
        for (JointId id : pins)
            if (&mechanism.joint(id) == joint) return id;
        return JointId{};
    };
    const Joint* jointD = find([&](const Joint& j) { return joins(j, actuator.links[0], actuator.links[1]); });
    if (!jointD) return std::nullopt;
    LinkId e = actuator.links[0];
    LinkId m = actuator.links[1];
    const auto external = [&](LinkId body) {
        return find([&](const Joint& j) { return touches(j, body) && !inGroup(group, other(j, body)); });
    };
    if (!external(e)) std::swap(e, m);
    const Joint* jointXc = external(e);
    if (!jointXc || external(m)) return std::nullopt;
    LinkId l{};
    for (LinkId body : group.links)
        if (body != e && body != m) l = body;
    const Joint* jointB = find([&](const Joint& j) { return joins(j, m, l); });
    const Joint* jointXl = external(l);
    if (!jointB || !jointXl) return std::nullopt;

    const auto at = [&](const Joint* joint) { return mechanism.point(joint->at).position; };
    const Vec2 D = at(jointD), B = at(jointB), Xc = at(jointXc), Xl = at(jointXl);
    const bool eFirst = actuator.links[0] == e;
    const Vec2 E = mechanism.point(actuator.points[eFirst ? 0 : 1]).position;
    const Vec2 F = mechanism.point(actuator.points[eFirst ? 1 : 0]).position;
    const double tiny = 1e-9 * mechanism.lengthScale();
    if (!((E - D).norm() > tiny) || !((F - D).norm() > tiny) || !((B - Xl).norm() > tiny)) return std::nullopt;

    CylinderRRRTerms t;
    const auto origin = [&](LinkId link) { return mechanism.links()[link.index()].origin; };
    const LinkId knownC = other(*jointXc, e);
    const LinkId knownL = other(*jointXl, l);
    t.e = e.index();
    t.m = m.index();
    t.l = l.index();
    t.knownC = knownC.index();
    t.knownL = knownL.index();
    t.driver = static_cast<std::uint32_t>(driverIndex(plan, *driver));
    t.jointD = idOf(jointD).index();
    t.jointB = idOf(jointB).index();
    t.jointXc = idOf(jointXc).index();
    t.jointXl = idOf(jointXl).index();
    t.signD = jointD->links[1] == m ? 1.0 : -1.0;
    t.signB = jointB->links[1] == m ? 1.0 : -1.0;
    t.signXc = jointXc->links[1] == e ? 1.0 : -1.0;
    t.signXl = jointXl->links[1] == l ? 1.0 : -1.0;
    t.pinXcOnKnown = Xc - origin(knownC);
    t.pinXcOnE = Xc - origin(e);
    t.pinDOnE = D - origin(e);
    t.pinDOnM = D - origin(m);
    t.pinBOnM = B - origin(m);
    t.pinXlOnKnown = Xl - origin(knownL);
    t.pinXlOnL = Xl - origin(l);
    t.pinBOnL = B - origin(l);
    t.endOnE = E - origin(e);
    t.endOnM = F - origin(m);
    t.XcToD = D - Xc;
    t.DToB = B - D;
    t.XlToB = B - Xl;
    t.Ll = t.XlToB.norm();
    t.triangle = cylinderTriangle(D, E, F);
    return t;
}

bool cylinderRRRForward(const CylinderRRRTerms& t, std::span<BodyState> bodies, double x, double xd, double xdd,
                        Stage last)
{
    BodyState& e = bodies[t.e];
    BodyState& m = bodies[t.m];
    BodyState& l = bodies[t.l];
    const BodyState& kc = bodies[t.knownC];
    const BodyState& kl = bodies[t.knownL];
    double cr = 1.0, sr = 0.0;  // the turn of m relative to e, on the triangle's previous side
    if (!cylinderTurn(t.triangle, x, cylinderSide(t.triangle, e, m), cr, sr)) return false;
    const Vec2 armC = t.XcToD + rotate(t.DToB, cr, sr);  // B − X_c in e's frame
    const double Lc = armC.norm();
    const Vec2 Xc = kc.position(t.pinXcOnKnown);
    const Vec2 Xl = kl.position(t.pinXlOnKnown);
    // The dyad's side as before: B of l's previous configuration against X_c → X_l.
    const Vec2 previousB = l.position(t.pinBOnL);
    const int side = cross(Xl - Xc, previousB - Xc) >= 0.0 ? 1 : -1;
    const CircleCircle cc = rrrPosition(Xc, Lc, Xl, t.Ll, side);
    if (cc.degenerate || !(cc.discriminant > 0.0)) return false;
    const Vec2 B = cc.point;
    const Vec2 r1 = B - Xc, r2 = B - Xl;
    const double det = cross(r1, r2);
    if (!(det * det > kFallbackSineSq * (Lc * Lc) * (t.Ll * t.Ll))) return false;
    // The rotations: e takes armC onto r1, m = e turned by ρ, l takes X_l → B onto r2.
    const double normE = std::hypot(armC.dot(r1), cross(armC, r1));
    const double normL = std::hypot(t.XlToB.dot(r2), cross(t.XlToB, r2));
    const double ce = armC.dot(r1) / normE, se = cross(armC, r1) / normE;
    const double cm = ce * cr - se * sr, sm = se * cr + ce * sr;
    const double cl = t.XlToB.dot(r2) / normL, sl = cross(t.XlToB, r2) / normL;
    if (!smallTurn(e, ce, se) || !smallTurn(m, cm, sm) || !smallTurn(l, cl, sl)) return false;
    setRotation(e, ce, se, true);
    setRotation(m, cm, sm, true);
    setRotation(l, cl, sl, true);
    e.r = Xc - e.turn(t.pinXcOnE);
    const Vec2 D = e.position(t.pinDOnE);
    m.r = D - m.turn(t.pinDOnM);
    l.r = Xl - l.turn(t.pinXlOnL);
    if (last == Stage::position) return true;

    // the cylinder: x ẋ = −d/dt (a·b) = ρ̇ a × b, a = E − D, b = F − D
    const Vec2 a = e.position(t.endOnE) - D;
    const Vec2 b = m.position(t.endOnM) - D;
    const double axb = cross(a, b);
    const double rho = x * xd / axb;
    // B from both sides: v_Xc + ω_e r1⊥ + ρ̇ (B − D)⊥ = v_Xl + ω_l r2⊥
    const Vec2 DB = B - D;
    const Vec2 vXc = velocityAt(kc, Xc);
    const Vec2 vXl = velocityAt(kl, Xl);
    const Vec2 w = vXl - vXc - rho * perp(DB);
    const double we = r2.dot(w) / det;
    const double wl = r1.dot(w) / det;
    const double wm = we + rho;
    moveAbout(e, Xc, vXc, we);
    moveAbout(m, D, velocityAt(e, D), wm);
    moveAbout(l, Xl, vXl, wl);
    if (last == Stage::velocity) return true;

    // x ẍ + ẋ² = ρ̈ a × b + ρ̇ d/dt (a × b) = ρ̈ a × b + ρ̇² a·b
    const double rhoRate = (x * xdd + xd * xd - rho * rho * a.dot(b)) / axb;
    // a_Xc + α_e r1⊥ + ρ̈ (B − D)⊥ − ω_e²(D − X_c) − ω_m²(B − D) = a_Xl + α_l r2⊥ − ω_l² r2
    const Vec2 aXc = accelerationAt(kc, Xc);
    const Vec2 aXl = accelerationAt(kl, Xl);
    const Vec2 q = aXl - (wl * wl) * r2 - aXc - rhoRate * perp(DB) + (we * we) * (D - Xc) + (wm * wm) * DB;
    const double ae = r2.dot(q) / det;
    const double al = r1.dot(q) / det;
    accelerateAbout(e, Xc, aXc, ae);
    accelerateAbout(m, D, accelerationAt(e, D), ae + rhoRate);
    accelerateAbout(l, Xl, aXl, al);
    return true;
}

bool cylinderRRRBackward(const CylinderRRRTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                         std::span<JointReaction> reactions, std::span<double> efforts)
{
    const BodyState& e = bodies[t.e];
    const BodyState& m = bodies[t.m];
    const BodyState& l = bodies[t.l];
    const Vec2 Xc = e.position(t.pinXcOnE);
    const Vec2 D = e.position(t.pinDOnE);
    const Vec2 B = m.position(t.pinBOnM);
    const Vec2 Xl = l.position(t.pinXlOnL);
    const Vec2 E = e.position(t.endOnE);
    const Vec2 F = m.position(t.endOnM);
    const Vec2 r1 = B - Xc, r2 = B - Xl;
    const double det = cross(r1, r2);
    if (!(det * det > kFallbackSineSq * r1.squaredNorm() * r2.squaredNorm())) return false;
    const double length = (F - E).norm();
    if (!(length > 0.0)) return false;
    const Vec2 u = (F - E) / length;  // the cylinder's force κu on m at F (−κu on e at E)
    const double lever = cross(F - D, u);
    if (!(lever * lever > kCylinderFallbackSineSq * (F - D).squaredNorm())) return false;
    const Wrench we = effective[t.e];
    const Wrench wm = effective[t.m];
    const Wrench wl = effective[t.l];
    // g: on m from l at B. l about X_l: r2 × g = M_l(X_l); the pair about X_c: r1 × g = −M_e(X_c) − M_m(X_c).
    const double c1 = -(momentAbout(we, e, Xc) + momentAbout(wm, m, Xc));
    const double c2 = momentAbout(wl, l, Xl);
    const Vec2 g = (c1 * r2 - c2 * r1) / det;
    // m about D: (B − D) × g + (F − D) × κu + M_m(D) = 0
    const double kappa = -(cross(B - D, g) + momentAbout(wm, m, D)) / lever;
    const Vec2 fD = -(g + kappa * u + wm.force);  // on m from e at D
    const Vec2 fXc = fD + kappa * u - we.force;   // on e from its known body at X_c
    const Vec2 fXl = g - wl.force;                // on l from its known body at X_l
    reactions[t.jointD] = JointReaction{t.signD * fD, 0.0, 0.0};
    reactions[t.jointB] = JointReaction{t.signB * g, 0.0, 0.0};
    reactions[t.jointXc] = JointReaction{t.signXc * fXc, 0.0, 0.0};
    reactions[t.jointXl] = JointReaction{t.signXl * fXl, 0.0, 0.0};
    efforts[t.driver] = kappa;
    push(effective, bodies, t.knownC, fXc, 0.0, Xc);
    push(effective, bodies, t.knownL, fXl, 0.0, Xl);
    return true;
}

}  // namespace dyad::patterns
