// The RRR dyad kernel (docs/numerics.md): B on the circles about A and C, the
// rates by Cramer's rule on the 2×2 system of the two links, the pin forces from the
// moment balances of both links about B.
#include "patterns.hpp"

#include <algorithm>

namespace dyad::patterns {

namespace {

std::uint32_t otherLink(const std::array<LinkId, 2>& links, std::uint32_t body)
{
    return links[0].index() == body ? links[1].index() : links[0].index();
}

ForwardResult fail(StepStatus status, std::string_view measureName, double measure, Stage stage)
{
    return {Finding{status, measureName, measure}, stage};
}

}  // namespace

bool matchRRR(const ClosedFormLayout& layout) { return layout.kind == GroupKind::RRR; }

RRRTerms compileRRR(const Mechanism& mechanism, const Plan&, const Group& group, const ClosedFormLayout& layout)
{
    RRRTerms t;
    t.i = layout.bodies[0].index();
    t.j = layout.bodies[1].index();
    const auto& g = layout.geometry;
    t.a = otherLink(g[0].links, t.i);
    t.c = otherLink(g[2].links, t.j);
    const Vec2 A0 = g[0].point, B0 = g[1].point, C0 = g[2].point;
    const auto origin = [&](std::uint32_t l) { return mechanism.links()[l].origin; };
    t.pinAOnKnown = A0 - origin(t.a);
    t.pinCOnKnown = C0 - origin(t.c);
    t.pinAOnI = A0 - origin(t.i);
    t.pinCOnJ = C0 - origin(t.j);
    t.pinBOnI = B0 - origin(t.i);
    t.iOriginAtA = t.pinAOnI.isZero(0.0);
    t.jOriginAtC = t.pinCOnJ.isZero(0.0);
    t.BtoA = A0 - B0;
    t.BtoC = C0 - B0;
    t.L1 = layout.lengths[0];
    t.L2 = layout.lengths[1];
    t.unitAB = (B0 - A0) / t.L1;
    t.unitCB = (B0 - C0) / t.L2;
    t.L1sq = t.L1 * t.L1;
    t.L2sq = t.L2 * t.L2;
    t.invL1 = 1.0 / t.L1;
    t.invL2 = 1.0 / t.L2;
    t.invL1sq = 1.0 / t.L1sq;
    t.invL1L2 = 1.0 / (t.L1 * t.L2);
    const double scale = 1e-14 * std::max(t.L1, t.L2);  // rrrPosition's concentric test
    t.degenerateSq = scale * scale;
    t.sigma = group.branch < 0 ? -1.0 : 1.0;
    const std::array<std::uint32_t, 3> on = {t.i, t.i, t.j};  // the dyad body each force is taken on
    for (int k = 0; k < 3; ++k) {
        t.joints[k] = layout.joints[k].index();
        t.reactionSign[k] = g[k].links[1].index() == on[k] ? 1.0 : -1.0;
    }
    return t;
}

ForwardResult rrrForward(const RRRTerms& t, std::span<BodyState> bodies, Stage last)
{
    const BodyState& ka = bodies[t.a];
    const BodyState& kc = bodies[t.c];
    const bool aGround = t.a == 0, cGround = t.c == 0;                   // a pin on ground: as drawn, at rest
    const Vec2 armA = aGround ? t.pinAOnKnown : ka.turn(t.pinAOnKnown);  // A − r_a
    const Vec2 armC = cGround ? t.pinCOnKnown : kc.turn(t.pinCOnKnown);  // C − r_c
    const Vec2 A = aGround ? armA : Vec2(ka.r + armA);
    const Vec2 C = cGround ? armC : Vec2(kc.r + armC);
    const Vec2 d = C - A;
    const double distanceSq = d.squaredNorm();
    if (!(distanceSq > t.degenerateSq)) {  // concentric circles: no single point
        const double relative = -(t.L1 - t.L2) * (t.L1 - t.L2) * t.invL1sq;
        if (relative < -kClosedFormEpsilon)
            return fail(StepStatus::cannotAssemble, "discriminant h²/L²", relative, Stage::position);
        return fail(StepStatus::singular, "transmission sine", 0.0, Stage::position);
    }
    // B = A + (p/|d|)·d + σ(h/|d|)·d⊥ with p = (L1² − L2² + |d|²)/(2|d|), h² = L1² − p²:
    // the ratios need 1/|d|² only, and h/|d| one square root.
    const double inverseSq = 1.0 / distanceSq;
    const double along = 0.5 * (t.L1sq - t.L2sq + distanceSq) * inverseSq;  // p/|d|
    const double heightSq = t.L1sq * inverseSq - along * along;             // h²/|d|²
    const double relative = heightSq * distanceSq * t.invL1sq;              // h²/L1²
    if (relative < -kClosedFormEpsilon)
        return fail(StepStatus::cannotAssemble, "discriminant h²/L²", relative, Stage::position);
    const double height = heightSq > 0.0 ? std::sqrt(heightSq) : 0.0;
    const Vec2 B = A + along * d + (t.sigma * height) * perp(d);
    const Vec2 r1 = B - A;
    const Vec2 r2 = B - C;
    const bool toggle = relative <= kClosedFormEpsilon;
    // Direction cosines of both links: the turn from the drawn direction to the current one.
    const Vec2 e1 = toggle ? Vec2(r1 / r1.norm()) : Vec2(r1 * t.invL1);  // at a toggle |r1| = |p| ≠ L1
    const Vec2 e2 = toggle ? Vec2(r2 / r2.norm()) : Vec2(r2 * t.invL2);
    BodyState& bi = bodies[t.i];
    BodyState& bj = bodies[t.j];
    setRotation(bi, t.unitAB.dot(e1), cross(t.unitAB, e1), t.keepAngleI);
    setRotation(bj, t.unitCB.dot(e2), cross(t.unitCB, e2), t.keepAngleJ);
    // A body whose frame origin is its pin (the usual choice) needs no arm: r, v, a are the pin's.
    const Vec2 armI = t.iOriginAtA ? Vec2(0.0, 0.0) : bi.turn(t.pinAOnI);  // A − r_i
    const Vec2 armJ = t.jOriginAtC ? Vec2(0.0, 0.0) : bj.turn(t.pinCOnJ);  // C − r_j
    bi.r = t.iOriginAtA ? A : Vec2(A - armI);
    bj.r = t.jOriginAtC ? C : Vec2(C - armJ);
    const double det = cross(r1, r2);
    if (toggle) return fail(StepStatus::singular, "transmission sine", det * t.invL1L2, Stage::position);
    if (last == Stage::position) return {};
    const double sine = det * t.invL1L2;
    if (!(std::abs(sine) > kClosedFormSingularSine))
        return fail(StepStatus::singular, "transmission sine", sine, Stage::velocity);
    // ω_i r1⊥ − ω_j r2⊥ = v_C − v_A (Cramer)
    const double inverseDet = 1.0 / det;
    const Vec2 vA = aGround ? Vec2(0.0, 0.0) : Vec2(ka.v + ka.omega * perp(armA));
    const Vec2 vC = cGround ? Vec2(0.0, 0.0) : Vec2(kc.v + kc.omega * perp(armC));
    const Vec2 b = vC - vA;
    const double wi = b.dot(r2) * inverseDet;
    const double wj = b.dot(r1) * inverseDet;
    bi.omega = wi;
    bj.omega = wj;
    bi.v = t.iOriginAtA ? vA : Vec2(vA - wi * perp(armI));
    bj.v = t.jOriginAtC ? vC : Vec2(vC - wj * perp(armJ));
    if (last == Stage::velocity) return {};
    const Vec2 aA = aGround ? Vec2(0.0, 0.0) : Vec2(ka.a + ka.alpha * perp(armA) - (ka.omega * ka.omega) * armA);
    const Vec2 aC = cGround ? Vec2(0.0, 0.0) : Vec2(kc.a + kc.alpha * perp(armC) - (kc.omega * kc.omega) * armC);
    const Vec2 e = (aC - (wj * wj) * r2) - (aA - (wi * wi) * r1);
    const double ai = e.dot(r2) * inverseDet;
    const double aj = e.dot(r1) * inverseDet;
    bi.alpha = ai;
    bj.alpha = aj;
    bi.a = t.iOriginAtA ? aA : Vec2(aA - ai * perp(armI) + (wi * wi) * armI);
    bj.a = t.jOriginAtC ? aC : Vec2(aC - aj * perp(armJ) + (wj * wj) * armJ);
    return {};
}

bool rrrBackward(const RRRTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions)
{
    const BodyState& bi = bodies[t.i];
    const BodyState& bj = bodies[t.j];
    const Vec2 B = bi.r + bi.turn(t.pinBOnI);
    // A − B and C − B: from the frame origins where they are the pins, else turned.
    const Vec2 ra = t.iOriginAtA ? Vec2(bi.r - B) : bi.turn(t.BtoA);
    const Vec2 rc = t.jOriginAtC ? Vec2(bj.r - B) : bj.turn(t.BtoC);
    const double det = cross(ra, rc);
    if (!(std::abs(det * t.invL1L2) > kClosedFormSingularSine)) return false;
    const Wrench wi = weighed(t.weightI, bi, effective[t.i]);
    const Wrench wj = weighed(t.weightJ, bj, effective[t.j]);
    const Vec2 F = wi.force + wj.force;
    // Moments about B: of i (fA and W_i), of j (fC = −F − fA and W_j).
    const double p = -(wi.moment + cross(bi.r - B, wi.force));
    const double q = wj.moment + cross(bj.r - B, wj.force) - cross(rc, F);
    const Vec2 fA = (p * rc - q * ra) / det;  // on i from a
    const Vec2 fB = -wi.force - fA;           // on i from j
    const Vec2 fC = -F - fA;                  // on j from c
    reactions[t.joints[0]].force = t.reactionSign[0] * fA;
    reactions[t.joints[1]].force = t.reactionSign[1] * fB;
    reactions[t.joints[2]].force = t.reactionSign[2] * fC;
    if (t.a != 0) {  // i pushes on a at A with −fA
        Wrench& w = effective[t.a];
        w.force -= fA;
        w.moment -= cross(B + ra - bodies[t.a].r, fA);
    }
    if (t.c != 0) {
        Wrench& w = effective[t.c];
        w.force -= fC;
        w.moment -= cross(B + rc - bodies[t.c].r, fC);
    }
    return true;
}

}  // namespace dyad::patterns
