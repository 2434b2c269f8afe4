// The driven dyad kernel: a two-body group {p, q} holding a driver's row, q's orientation
// (or its angle to a known body) driven, p a binary on the revolutes A (to a known body)
// and R (to q), and a pin Q of q in a slot of a known body (the ping-pong table's
// {bar, wing}). With q's rotation known, R = A + L·e and Q = R + R_q·(Q − R) on the slot's
// line n·(Q − P0) = 0 give n·e = κ: e = κ n + σ √(1 − κ²) n⊥, σ kept from the previous
// configuration. Rates: the slot's row differentiated once and twice (one division each).
// Equilibrium: q's force balance and p's moment about A give the slot's normal force, the
// pin forces follow, and q's moment about R the driver's couple.
#include <algorithm>
#include <vector>

#include "dyad/assur/sweep.hpp"
#include "patterns.hpp"

namespace dyad::patterns {

namespace {

/// Below this sin² of the bar's angle to the slot's normal (where its transmission
/// vanishes) the kernel hands the configuration to the numeric solve, which tells a
/// singular configuration from a regular one exactly as the plan does.
constexpr double kFallbackSineSq = 1e-2;
/// rad: a larger turn of p or q from the previous configuration is a jump the numeric solve
/// (warm-started from there) may not follow; it decides (as the triad kernel's limit).
constexpr double kMaxTurn = 0.25;

}  // namespace

std::optional<DrivenDyadTerms> matchDrivenDyad(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    if (group.links.size() != 2 || group.rows.size() != 6) return std::nullopt;
    const Row* driver = nullptr;
    const Row* slot = nullptr;
    std::vector<JointId> pins;
    for (std::uint32_t r : group.rows) {
        const Row& row = plan.rows[r];
        switch (row.kind) {
        case RowKind::driveOrientation:
        case RowKind::driveAngle:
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
    if (!driver || !slot || pins.size() != 2 || driverIndex(plan, *driver) < 0) return std::nullopt;
    // q: the driven body (the driver's links[1]; for an angle, the end in the group).
    LinkId q = driver->links[1];
    LinkId reference = driver->kind == RowKind::driveAngle ? driver->links[0] : kGround;
    if (driver->kind == RowKind::driveAngle && !inGroup(group, q)) std::swap(q, reference);
    if (!inGroup(group, q) || inGroup(group, reference)) return std::nullopt;
    const LinkId p = group.links[0] == q ? group.links[1] : group.links[0];
    // The slot: held by a known body (links[0]), its pin on q.
    if (slot->links[1] != q || inGroup(group, slot->links[0])) return std::nullopt;
    // The revolutes: A between p and a known body, R between p and q.
    const Joint* jointA = nullptr;
    const Joint* jointR = nullptr;
    JointId idA{}, idR{};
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
    if (!((R - A).norm() > 1e-9 * mechanism.lengthScale())) return std::nullopt;

    DrivenDyadTerms t;
    const auto origin = [&](LinkId l) { return mechanism.links()[l.index()].origin; };
    t.p = p.index();
    t.q = q.index();
    t.knownA = knownA.index();
    t.slotHolder = slot->links[0].index();
    t.reference = reference.index();
    t.driver = static_cast<std::uint32_t>(driverIndex(plan, *driver));
    if (driver->kind == RowKind::driveOrientation) {
        t.sign = 1.0;
        t.offset = mechanism.link(q).theta0;
    }
    else {
        t.sign = driver->links[1] == q ? 1.0 : -1.0;
        t.offset = drawnCoordinate(mechanism, *driver->actuator);
    }
    t.effortSign = driver->links[1] == q ? 1.0 : -1.0;
    t.jointA = idA.index();
    t.jointR = idR.index();
    t.jointQ = slot->joint->index();
    t.signA = jointA->links[1] == p ? 1.0 : -1.0;
    t.signR = jointR->links[1] == p ? 1.0 : -1.0;
    t.pinAOnKnown = A - origin(knownA);
    t.pinAOnP = A - origin(p);
    t.pinROnQ = R - origin(q);
    t.RtoQ = Q - R;
    t.slotPoint = Q - origin(slot->links[0]);
    t.normal = perp(slotJoint.axis);
    t.L = (R - A).norm();
    t.unitAR = (R - A) / t.L;
    return t;
}

bool drivenDyadForward(const DrivenDyadTerms& t, std::span<BodyState> bodies, double x, double xd, double xdd,
                       Stage last)
{
    const BodyState& ref = bodies[t.reference];
    const BodyState& k1 = bodies[t.knownA];
    const BodyState& k3 = bodies[t.slotHolder];
    const bool groundA = t.knownA == 0, groundSlot = t.slotHolder == 0;
    const double phi = ref.phi + t.sign * (x - t.offset);
    const double cq = std::cos(phi), sq = std::sin(phi);
    const Vec2 armA = groundA ? t.pinAOnKnown : k1.turn(t.pinAOnKnown);  // A − r_knownA
    const Vec2 A = groundA ? armA : Vec2(k1.r + armA);
    const Vec2 armP0 = groundSlot ? t.slotPoint : k3.turn(t.slotPoint);  // P0 − r_slotHolder
    const Vec2 P0 = groundSlot ? armP0 : Vec2(k3.r + armP0);
    const Vec2 n = groundSlot ? t.normal : k3.turn(t.normal);
    const Vec2 toQ = rotate(t.RtoQ, cq, sq);  // Q − R
    const double kappa = n.dot(P0 - A - toQ) / t.L;
    const double sineSq = 1.0 - kappa * kappa;
    if (!(sineSq > kFallbackSineSq)) return false;
    const Vec2 along = perp(n);
    const Vec2 previous = bodies[t.p].turn(t.unitAR);  // p's previous direction A → R
    const double sigma = along.dot(previous) >= 0.0 ? 1.0 : -1.0;
    const Vec2 e = kappa * n + (sigma * std::sqrt(sineSq)) * along;
    if (!(e.dot(previous) > std::cos(kMaxTurn)) || !(std::abs(phi - bodies[t.q].phi) < kMaxTurn)) return false;
    const Vec2 r = t.L * e;  // R − A
    const Vec2 R = A + r;

    BodyState& p = bodies[t.p];
    BodyState& q = bodies[t.q];
    setRotation(p, t.unitAR.dot(e), cross(t.unitAR, e), true);
    q.phi = phi;
    q.c = cq;
    q.s = sq;
    const Vec2 armP = p.turn(t.pinAOnP);  // A − r_p
    const Vec2 armQ = q.turn(t.pinROnQ);  // R − r_q
    p.r = A - armP;
    q.r = R - armQ;
    if (last == Stage::position) return true;

    // d/dt n·(Q − P0) = 0 with Q = A + r + (Q − R).
    const double transmission = n.dot(perp(r));  // = −σ L √(1 − κ²)
    const Vec2 delta = R + toQ - P0;
    const double wq = ref.omega + t.sign * xd;
    const Vec2 vA = groundA ? Vec2(0.0, 0.0) : Vec2(k1.v + k1.omega * perp(armA));
    const Vec2 vP0 = groundSlot ? Vec2(0.0, 0.0) : Vec2(k3.v + k3.omega * perp(armP0));
    const Vec2 nDot = groundSlot ? Vec2(0.0, 0.0) : Vec2(k3.omega * perp(n));
    const double wp = -(nDot.dot(delta) + n.dot(vA + wq * perp(toQ) - vP0)) / transmission;
    const Vec2 vR = vA + wp * perp(r);
    p.omega = wp;
    q.omega = wq;
    p.v = vA - wp * perp(armP);
    q.v = vR - wq * perp(armQ);
    if (last == Stage::velocity) return true;

    const double aq = ref.alpha + t.sign * xdd;
    const Vec2 aA = groundA ? Vec2(0.0, 0.0) : Vec2(k1.a + k1.alpha * perp(armA) - (k1.omega * k1.omega) * armA);
    const Vec2 aP0 = groundSlot ? Vec2(0.0, 0.0) : Vec2(k3.a + k3.alpha * perp(armP0) - (k3.omega * k3.omega) * armP0);
    const Vec2 nDDot = groundSlot ? Vec2(0.0, 0.0) : Vec2(k3.alpha * perp(n) - (k3.omega * k3.omega) * n);
    const Vec2 deltaDot = vR + wq * perp(toQ) - vP0;
    const Vec2 known = aA - (wp * wp) * r + aq * perp(toQ) - (wq * wq) * toQ - aP0;  // Q̈ − P̈0 but α_p r⊥
    const double ap = -(nDDot.dot(delta) + 2.0 * nDot.dot(deltaDot) + n.dot(known)) / transmission;
    const Vec2 aR = aA + ap * perp(r) - (wp * wp) * r;
    p.alpha = ap;
    q.alpha = aq;
    p.a = aA - ap * perp(armP) + (wp * wp) * armP;
    q.a = aR - aq * perp(armQ) + (wq * wq) * armQ;
    return true;
}

bool drivenDyadBackward(const DrivenDyadTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                        std::span<JointReaction> reactions, std::span<double> efforts)
{
    const BodyState& p = bodies[t.p];
    const BodyState& q = bodies[t.q];
    const Vec2 A = p.r + p.turn(t.pinAOnP);
    const Vec2 R = q.r + q.turn(t.pinROnQ);
    const Vec2 r = R - A;
    const Vec2 toQ = q.turn(t.RtoQ);
    const Vec2 n = t.slotHolder == 0 ? t.normal : bodies[t.slotHolder].turn(t.normal);
    const double transmission = cross(r, n);
    if (!(transmission * transmission > kFallbackSineSq * t.L * t.L)) return false;
    const Wrench wp = effective[t.p];
    const Wrench wq = effective[t.q];
    // q: −g + N n + W_q.f = 0 (g: on p from q at R); p about A: r × g + M_p(A) = 0.
    const double momentPA = wp.moment + cross(p.r - A, wp.force);
    const double N = -(momentPA + cross(r, wq.force)) / transmission;
    const Vec2 slotForce = N * n;  // on q from the slot's holder, at Q
    const Vec2 g = slotForce + wq.force;
    const Vec2 fA = -wp.force - g;  // on p from its known body at A
    // q about R: (Q − R) × N n + τ + M_q(R) = 0.
    const double torque = -(wq.moment + cross(q.r - R, wq.force)) - cross(toQ, slotForce);
    reactions[t.jointA].force = t.signA * fA;
    reactions[t.jointR].force = t.signR * g;
    reactions[t.jointQ].force = slotForce;
    efforts[t.driver] = t.effortSign * torque;
    if (t.knownA != 0) {
        Wrench& w = effective[t.knownA];
        w.force -= fA;
        w.moment -= cross(A - bodies[t.knownA].r, fA);
    }
    if (t.slotHolder != 0) {
        Wrench& w = effective[t.slotHolder];
        w.force -= slotForce;
        w.moment -= cross(R + toQ - bodies[t.slotHolder].r, slotForce);
    }
    if (t.reference != 0) effective[t.reference].moment -= torque;
    return true;
}

}  // namespace dyad::patterns
