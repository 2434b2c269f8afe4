// The cylinder dyad kernel: a two-body group {p, q}, p on the revolutes A (to a known
// body) and R (to q), a distance driver (a cylinder, a gas spring) between E on p and F on
// q across R, and a pin Q of q in a slot of a known body (the ping-pong table's
// {bar, wing} closed by a strut between bar and wing). The cylinder sets the angle at R by
// the law of cosines (CylinderTriangle); p and q then turn as one body about A whose point
// Q lies on the slot's line n·(Q − P0) = 0: with Q − A = ℓ·u (ℓ = |(R − A) + R_ρ(Q − R)|),
// n·u = κ = n·(P0 − A)/ℓ gives u = κ n + σ √(1 − κ²) n⊥, σ kept from the previous
// configuration. Rates: ρ̇ = x ẋ / (a × b) as in cylinderRRR, then the slot's row
// differentiated once and twice (one division each). Equilibrium: the pair's moment about
// A gives the slot's normal force, q's moment about R the cylinder's force, the force
// balances the pins.
#include <algorithm>
#include <vector>

#include "dyad/assur/sweep.hpp"
#include "patterns.hpp"

namespace dyad::patterns {

namespace {

/// Below this sin² of the angle between A → Q and the slot's normal (where the pair's
/// transmission to the slot vanishes) the kernel hands the configuration to the numeric
/// solve (as drivenDyad).
constexpr double kFallbackSineSq = 1e-2;
/// rad: a larger turn of p or q from the previous configuration is a jump the numeric solve
/// (warm-started from there) may not follow; it decides (as the drivenDyad kernel).
constexpr double kMaxTurn = 0.25;

bool smallTurn(const BodyState& body, double c, double s) { return c * body.c + s * body.s > std::cos(kMaxTurn); }

}  // namespace

std::optional<CylinderDyadTerms> matchCylinderDyad(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    if (group.links.size() != 2 || group.rows.size() != 6) return std::nullopt;
    const Row* driver = nullptr;
    const Row* slot = nullptr;
    std::vector<JointId> pins;
    for (std::uint32_t r : group.rows) {
        const Row& row = plan.rows[r];
        switch (row.kind) {
        case RowKind::driveDistance:
            if (driver) return std::nullopt;
            driver = &row;
            break;
        case RowKind::onLine:
            if (slot || !row.joint || mechanism.joint(*row.joint).type != JointType::slot) return std::nullopt;
            slot = &row;
            break;
        case RowKind::pinX:
            if (!row.joint || mechanism.joint(*row.joint).type != JointType::revolute) return std::nullopt;
            pins.push_back(*row.joint);
            break;
        case RowKind::pinY: break;
        default: return std::nullopt;
        }
    }
    if (!driver || !slot || !driver->actuator || pins.size() != 2 || driverIndex(plan, *driver) < 0)
        return std::nullopt;
    const Actuator& actuator = mechanism.actuator(*driver->actuator);
    if (!inGroup(group, actuator.links[0]) || !inGroup(group, actuator.links[1])) return std::nullopt;
    // q: the body with the slot's pin (the slot held by a known body); p the other.
    const LinkId q = slot->links[1];
    if (!inGroup(group, q) || inGroup(group, slot->links[0])) return std::nullopt;
    const LinkId p = group.links[0] == q ? group.links[1] : group.links[0];
    JointId idA{}, idR{};
    const Joint* jointA = nullptr;
    const Joint* jointR = nullptr;
    for (JointId id : pins) {
        const Joint& joint = mechanism.joint(id);
        const bool onP = joint.links[0] == p || joint.links[1] == p;
        const bool onQ = joint.links[0] == q || joint.links[1] == q;
        if (onP && onQ) {
            jointR = &joint;
            idR = id;
        }
        else if (onP) {
            jointA = &joint;
            idA = id;
        }
    }
    if (!jointA || !jointR) return std::nullopt;
    const LinkId knownA = jointA->links[0] == p ? jointA->links[1] : jointA->links[0];
    if (inGroup(group, knownA)) return std::nullopt;
    const Joint& slotJoint = mechanism.joint(*slot->joint);
    const Vec2 A = mechanism.point(jointA->at).position;
    const Vec2 R = mechanism.point(jointR->at).position;
    const Vec2 Q = mechanism.point(slotJoint.at).position;
    const bool pFirst = actuator.links[0] == p;
    const Vec2 E = mechanism.point(actuator.points[pFirst ? 0 : 1]).position;
    const Vec2 F = mechanism.point(actuator.points[pFirst ? 1 : 0]).position;
    const double tiny = 1e-9 * mechanism.lengthScale();
    if (!((E - R).norm() > tiny) || !((F - R).norm() > tiny)) return std::nullopt;

    CylinderDyadTerms t;
    const auto origin = [&](LinkId l) { return mechanism.links()[l.index()].origin; };
    t.p = p.index();
    t.q = q.index();
    t.knownA = knownA.index();
    t.slotHolder = slot->links[0].index();
    t.driver = static_cast<std::uint32_t>(driverIndex(plan, *driver));
    t.jointA = idA.index();
    t.jointR = idR.index();
    t.jointQ = slot->joint->index();
    t.signA = jointA->links[1] == p ? 1.0 : -1.0;
    t.signR = jointR->links[1] == q ? 1.0 : -1.0;
    t.pinAOnKnown = A - origin(knownA);
    t.pinAOnP = A - origin(p);
    t.pinROnP = R - origin(p);
    t.pinROnQ = R - origin(q);
    t.pinQOnQ = Q - origin(q);
    t.endOnP = E - origin(p);
    t.endOnQ = F - origin(q);
    t.AtoR = R - A;
    t.RtoQ = Q - R;
    t.slotPoint = Q - origin(slot->links[0]);
    t.normal = perp(slotJoint.axis);
    t.triangle = cylinderTriangle(R, E, F);
    return t;
}

bool cylinderDyadForward(const CylinderDyadTerms& t, std::span<BodyState> bodies, double x, double xd, double xdd,
                         Stage last)
{
    BodyState& p = bodies[t.p];
    BodyState& q = bodies[t.q];
    const BodyState& known = bodies[t.knownA];
    const BodyState& holder = bodies[t.slotHolder];
    double cr = 1.0, sr = 0.0;  // the turn of q relative to p, on the triangle's previous side
    if (!cylinderTurn(t.triangle, x, cylinderSide(t.triangle, p, q), cr, sr)) return false;
    const Vec2 armQ = t.AtoR + rotate(t.RtoQ, cr, sr);  // Q − A in p's frame
    const double length = armQ.norm();
    const Vec2 A = known.position(t.pinAOnKnown);
    const Vec2 P0 = holder.position(t.slotPoint);
    const Vec2 n = holder.turn(t.normal);
    const double kappa = n.dot(P0 - A) / length;
    const double sineSq = 1.0 - kappa * kappa;
    if (!(sineSq > kFallbackSineSq)) return false;
    const Vec2 along = perp(n);
    const double sigma = along.dot(q.position(t.pinQOnQ) - A) >= 0.0 ? 1.0 : -1.0;
    const Vec2 u = kappa * n + (sigma * std::sqrt(sineSq)) * along;  // (Q − A)/ℓ
    // p takes armQ onto u; q is p turned by ρ
    const double cp = armQ.dot(u) / length, sp = cross(armQ, u) / length;
    const double cq = cp * cr - sp * sr, sq = sp * cr + cp * sr;
    if (!smallTurn(p, cp, sp) || !smallTurn(q, cq, sq)) return false;
    setRotation(p, cp, sp, true);
    setRotation(q, cq, sq, true);
    p.r = A - p.turn(t.pinAOnP);
    const Vec2 R = p.position(t.pinROnP);
    q.r = R - q.turn(t.pinROnQ);
    if (last == Stage::position) return true;

    const Vec2 Q = A + length * u;
    const Vec2 a = p.position(t.endOnP) - R;
    const Vec2 b = q.position(t.endOnQ) - R;
    const double axb = cross(a, b);
    const double rho = x * xd / axb;  // x ẋ = ρ̇ a × b
    // d/dt n·(Q − P0) = 0, v_Q = v_A + ω_p (Q − A)⊥ + ρ̇ (Q − R)⊥
    const Vec2 AQ = Q - A, RQ = Q - R, AR = R - A;
    const double transmission = cross(AQ, n);  // n·(Q − A)⊥
    const Vec2 delta = Q - P0;
    const Vec2 vA = velocityAt(known, A);
    const Vec2 vP0 = velocityAt(holder, P0);
    const Vec2 nDot = holder.omega * perp(n);
    const double wp = -(nDot.dot(delta) + n.dot(vA + rho * perp(RQ) - vP0)) / transmission;
    const double wq = wp + rho;
    moveAbout(p, A, vA, wp);
    moveAbout(q, R, velocityAt(p, R), wq);
    if (last == Stage::velocity) return true;

    const double rhoRate = (x * xdd + xd * xd - rho * rho * a.dot(b)) / axb;
    const Vec2 aA = accelerationAt(known, A);
    const Vec2 aP0 = accelerationAt(holder, P0);
    const Vec2 nDDot = holder.alpha * perp(n) - (holder.omega * holder.omega) * n;
    const Vec2 deltaDot = vA + wp * perp(AQ) + rho * perp(RQ) - vP0;
    // a_Q − a_P0 but α_p (Q − A)⊥
    const Vec2 known2 = aA + rhoRate * perp(RQ) - (wp * wp) * AR - (wq * wq) * RQ - aP0;
    const double ap = -(nDDot.dot(delta) + 2.0 * nDot.dot(deltaDot) + n.dot(known2)) / transmission;
    accelerateAbout(p, A, aA, ap);
    accelerateAbout(q, R, accelerationAt(p, R), ap + rhoRate);
    return true;
}

bool cylinderDyadBackward(const CylinderDyadTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                          std::span<JointReaction> reactions, std::span<double> efforts)
{
    const BodyState& p = bodies[t.p];
    const BodyState& q = bodies[t.q];
    const Vec2 A = p.position(t.pinAOnP);
    const Vec2 R = q.position(t.pinROnQ);
    const Vec2 Q = q.position(t.pinQOnQ);
    const Vec2 E = p.position(t.endOnP);
    const Vec2 F = q.position(t.endOnQ);
    const Vec2 n = bodies[t.slotHolder].turn(t.normal);
    const double transmission = cross(Q - A, n);
    if (!(transmission * transmission > kFallbackSineSq * (Q - A).squaredNorm())) return false;
    const double length = (F - E).norm();
    if (!(length > 0.0)) return false;
    const Vec2 u = (F - E) / length;  // the cylinder's force κu on q at F (−κu on p at E)
    const double lever = cross(F - R, u);
    if (!(lever * lever > kCylinderFallbackSineSq * (F - R).squaredNorm())) return false;
    const Wrench wp = effective[t.p];
    const Wrench wq = effective[t.q];
    // the pair about A: (Q − A) × N n + M_p(A) + M_q(A) = 0
    const double N = -(momentAbout(wp, p, A) + momentAbout(wq, q, A)) / transmission;
    const Vec2 slotForce = N * n;  // on q from the slot's holder, at Q
    // q about R: (Q − R) × N n + (F − R) × κu + M_q(R) = 0
    const double kappa = -(cross(Q - R, slotForce) + momentAbout(wq, q, R)) / lever;
    const Vec2 g = -(slotForce + kappa * u + wq.force);  // on q from p at R
    const Vec2 fA = g + kappa * u - wp.force;            // on p from its known body at A
    reactions[t.jointA] = JointReaction{t.signA * fA, 0.0, 0.0};
    reactions[t.jointR] = JointReaction{t.signR * g, 0.0, 0.0};
    reactions[t.jointQ].force = slotForce;
    efforts[t.driver] = kappa;
    push(effective, bodies, t.knownA, fA, 0.0, A);
    push(effective, bodies, t.slotHolder, slotForce, 0.0, Q);
    return true;
}

}  // namespace dyad::patterns
