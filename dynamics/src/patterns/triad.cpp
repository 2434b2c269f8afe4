// The class-III triad kernel (docs/program.md, docs/numerics.md "All assemblies of a
// triad"). Ternary T with pins B1, B2, B3 held by the binaries A_k–B_k (lengths L_k) on
// the known points A_k. With e1 the direction of B1 − A1 everything but the third pin is
// a closed form: B1 = A1 + L1·e1, B2 on the circles about B1 (|B2 − B1| = |t2 − t1|) and
// A2 (L2) on the branch σ, T turned onto B2 − B1, B3 = B1 + R_T(t3 − t1); the closure
// f = |B3 − A3|² − L3² is the assembly scan's f(θ1) (assur/src/assembly.cpp). Newton on
// the turn δ of e1 from the previous configuration, σ and the sign of f' kept from it.
// Which binary plays "1", "2" and "3" is chosen per configuration: the one whose circles
// intersect most steeply in the previous configuration (the sub-chain l1–T–l2 has toggles
// of its own, h = 0, where the triad is regular).
//
// Rates: the pins' velocities through l1 and T against l2 and l3, projected on B2 − A2
// and B3 − A3, leave a 2×2 system in ω1 and ω_T (its determinant vanishes where the three
// binaries' lines meet in one point: the triad's singularity); ω2, ω3 follow.
// Equilibrium: each binary's moment about A_k gives its pin force's normal part at B_k,
// the ternary's three balances the three axial parts (a 3×3 system, singular at the same
// configurations).
#include <algorithm>

#include "patterns.hpp"

namespace dyad::patterns {

namespace {

std::uint32_t otherLink(const std::array<LinkId, 2>& links, std::uint32_t body)
{
    return links[0].index() == body ? links[1].index() : links[0].index();
}

/// Below this relative size of the closure's transmission (the 2×2 determinant over
/// L1·L2·L3·|T|) or of the B2 circles' h²/|t2 − t1|², the kernel hands the configuration
/// to the numeric solve, which tells a singular assembly from a regular one exactly as the
/// plan does (its rcond test is far below: this keeps the kernel off every borderline case).
constexpr double kFallbackMeasure = 1e-2;
constexpr int kMaxIterations = 12;
constexpr double kMaxTurn = 0.25;  ///< rad: a larger turn of e1 leaves the warm start's basin

/// The scan's configuration for the direction e1 of B1 − A1.
struct Closure {
    Vec2 B1, B2, B3, u, u3, w;  ///< u = B2 − B1, u3 = B3 − B1, w = B2 − A2
    double c = 1.0, s = 0.0;    ///< the ternary's rotation
    double heightSq = 0.0;      ///< h²/|t2 − t1|² of the B2 circles
    double f = 0.0, slope = 0.0;
};

bool close(const TriadTerms& t, const TriadOrder& o, const Vec2 (&A)[3], const Vec2& e1, double sigma, Closure& k)
{
    k.B1 = A[o.first] + t.L[o.first] * e1;
    const Vec2 d = A[o.second] - k.B1;
    const double distanceSq = d.squaredNorm();
    if (!(distanceSq > 0.0)) return false;
    const double inverseSq = 1.0 / distanceSq;
    const double along = 0.5 * (o.sideSq - t.Lsq[o.second] + distanceSq) * inverseSq;  // p/|d|
    const double heightSq = o.sideSq * inverseSq - along * along;                      // h²/|d|²
    k.heightSq = heightSq * distanceSq * o.inverseSideSq;
    if (!(k.heightSq > kFallbackMeasure)) return false;
    k.u = along * d + (sigma * std::sqrt(heightSq)) * perp(d);  // |u| = |t2 − t1|
    k.B2 = k.B1 + k.u;
    k.w = k.u - d;
    k.c = o.side.dot(k.u) * o.inverseSideSq;
    k.s = cross(o.side, k.u) * o.inverseSideSq;
    k.u3 = rotate(o.diagonal, k.c, k.s);
    k.B3 = k.B1 + k.u3;
    const Vec2 r3 = k.B3 - A[o.third];
    k.f = r3.squaredNorm() - t.Lsq[o.third];
    // df/dδ: B1 turns about A1; B2 keeps |B2 − B1| and |B2 − A2| (dB2 ⊥ w); T turns by
    // u × du / |u|²; B3 moves with T.
    const Vec2 dB1 = t.L[o.first] * perp(e1);
    const Vec2 dB2 = (k.u.dot(dB1) / cross(k.w, k.u)) * perp(k.w);
    const double dTurn = cross(k.u, dB2 - dB1) * o.inverseSideSq;
    k.slope = 2.0 * r3.dot(dB1 + dTurn * perp(k.u3));
    return std::isfinite(k.slope) && k.slope != 0.0;
}

}  // namespace

bool matchTriad(const Mechanism& mechanism, const Plan& plan, const Group& group)
{
    if (group.kind != GroupKind::triad || group.links.size() != 4 || group.internalJoints.size() != 3 ||
        group.externalJoints.size() != 3 || group.rows.size() != 12)
        return false;
    for (std::uint32_t r : group.rows) {
        const RowKind kind = plan.rows[r].kind;
        if (kind != RowKind::pinX && kind != RowKind::pinY) return false;
    }
    const LinkId ternary = group.links[0];
    const double degenerate = 1e-9 * mechanism.lengthScale();
    for (std::size_t k = 0; k < 3; ++k) {
        const Joint& internal = mechanism.joint(group.internalJoints[k]);
        const Joint& external = mechanism.joint(group.externalJoints[k]);
        const LinkId binary = group.links[k + 1];
        if (internal.type != JointType::revolute || external.type != JointType::revolute) return false;
        if (internal.links[0] != ternary && internal.links[1] != ternary) return false;
        if (internal.links[0] != binary && internal.links[1] != binary) return false;
        if (external.links[0] != binary && external.links[1] != binary) return false;
        if ((mechanism.point(internal.at).position - mechanism.point(external.at).position).norm() <= degenerate)
            return false;
    }
    for (std::size_t k = 0; k < 3; ++k) {  // the ternary's sides
        const Vec2 from = mechanism.point(mechanism.joint(group.internalJoints[k]).at).position;
        const Vec2 to = mechanism.point(mechanism.joint(group.internalJoints[(k + 1) % 3]).at).position;
        if ((to - from).norm() <= degenerate) return false;
    }
    return true;
}

TriadTerms compileTriad(const Mechanism& mechanism, const Group& group)
{
    TriadTerms t;
    t.ternary = group.links[0].index();
    const auto origin = [&](std::uint32_t l) { return mechanism.links()[l].origin; };
    for (std::size_t k = 0; k < 3; ++k) {
        const std::uint32_t binary = group.links[k + 1].index();
        const Joint& internal = mechanism.joint(group.internalJoints[k]);
        const Joint& external = mechanism.joint(group.externalJoints[k]);
        const Vec2 A = mechanism.point(external.at).position;
        const Vec2 B = mechanism.point(internal.at).position;
        t.binary[k] = binary;
        t.known[k] = otherLink(external.links, binary);
        t.internal[k] = group.internalJoints[k].index();
        t.external[k] = group.externalJoints[k].index();
        t.internalSign[k] = internal.links[1].index() == binary ? 1.0 : -1.0;
        t.externalSign[k] = external.links[1].index() == binary ? 1.0 : -1.0;
        t.pinOnKnown[k] = A - origin(t.known[k]);
        t.pinAOnBinary[k] = A - origin(binary);
        t.pinBOnTernary[k] = B - origin(t.ternary);
        t.L[k] = (B - A).norm();
        t.Lsq[k] = t.L[k] * t.L[k];
        t.unitAB[k] = (B - A) / t.L[k];
    }
    double scale = mechanism.lengthScale();
    for (const Point& p : mechanism.points()) scale = std::max(scale, p.position.cwiseAbs().maxCoeff());
    t.size = 0.0;
    for (std::uint32_t first = 0; first < 3; ++first) {
        TriadOrder& o = t.orders[first];
        o.first = first;
        o.second = (first + 1) % 3;
        o.third = (first + 2) % 3;
        o.side = t.pinBOnTernary[o.second] - t.pinBOnTernary[o.first];
        o.diagonal = t.pinBOnTernary[o.third] - t.pinBOnTernary[o.first];
        o.sideSq = o.side.squaredNorm();
        o.inverseSideSq = 1.0 / o.sideSq;
        // |f| / 2L_third: the third pin's gap, as the Newton solve's 1e-13·scale.
        o.closureTolerance = 2e-14 * scale * t.L[o.third];
        t.size = std::max(t.size, o.side.norm());
    }
    t.transmissionScale = 1.0 / (t.L[0] * t.L[1] * t.L[2] * t.size);
    return t;
}

bool triadForward(const TriadTerms& t, std::span<BodyState> bodies, Stage last)
{
    Vec2 arm[3], A[3];  // A_k − r_known, A_k
    for (int k = 0; k < 3; ++k) {
        const BodyState& known = bodies[t.known[k]];
        const bool ground = t.known[k] == 0;
        arm[k] = ground ? t.pinOnKnown[k] : known.turn(t.pinOnKnown[k]);
        A[k] = ground ? arm[k] : Vec2(known.r + arm[k]);
    }
    // The warm start: the previous configuration's pins; the order whose circles (about
    // B_first and A_second) cross most steeply there, the branch of B_second and the
    // direction of B_first − A_first.
    const BodyState& previousT = bodies[t.ternary];
    Vec2 previousB[3], previousW[3];  // B_k, unit B_k − A_k
    for (int i = 0; i < 3; ++i) {
        previousB[i] = previousT.r + previousT.turn(t.pinBOnTernary[i]);
        previousW[i] = bodies[t.binary[i]].turn(t.unitAB[i]);
    }
    const TriadOrder* order = &t.orders[0];
    double steepest = -1.0;  // h²/|d|²·|d|²/|u|² = sin² of the circles' crossing
    double sigma = 1.0;
    for (const TriadOrder& o : t.orders) {
        const double crossing = cross(previousB[o.second] - previousB[o.first], previousW[o.second]);
        const double steepness = crossing * crossing * o.inverseSideSq;
        if (steepness > steepest) {
            steepest = steepness;
            order = &o;
            sigma = crossing >= 0.0 ? 1.0 : -1.0;  // d × u = σ h |d|, d = A2 − B1 = u − w: −w × u = u × w
        }
    }
    const TriadOrder& o = *order;
    Vec2 e1 = previousW[o.first];

    Closure k;
    if (!close(t, o, A, e1, sigma, k)) return false;
    const bool rising = k.slope > 0.0;
    bool converged = false;
    double turned = 0.0;
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
        if (std::abs(k.f) <= o.closureTolerance) {
            converged = true;
            break;
        }
        const double turn = -k.f / k.slope;
        turned += turn;
        if (!(std::abs(turned) < kMaxTurn)) return false;
        e1 = rotate(e1, std::cos(turn), std::sin(turn));
        if (!close(t, o, A, e1, sigma, k)) return false;
        if (std::abs(turn) <= 1e-15) {  // round-off floor
            converged = std::abs(k.f) <= 1e3 * o.closureTolerance;
            break;
        }
    }
    if (!converged || (k.slope > 0.0) != rising) return false;

    const std::uint32_t i1 = o.first, i2 = o.second, i3 = o.third;
    const Vec2 r1 = k.B1 - A[i1];
    const Vec2 w3 = k.B3 - A[i3];
    // ω1 r1⊥ + ω_T u⊥ − ω2 w⊥ = vA2 − vA1 and the same with u3, w3; dotted with w, w3.
    const double a11 = cross(r1, k.w), a12 = cross(k.u, k.w);
    const double a21 = cross(r1, w3), a22 = cross(k.u3, w3);
    const double det = a11 * a22 - a12 * a21;
    if (!(std::abs(det) * t.transmissionScale > kFallbackMeasure)) return false;

    // Poses: T onto B2 − B1, each binary onto B_k − A_k.
    Vec2 toB[3];
    toB[i1] = r1;
    toB[i2] = k.w;
    toB[i3] = w3;
    BodyState& T = bodies[t.ternary];
    setRotation(T, k.c, k.s, true);                 // from t_second − t_first as drawn onto u
    const Vec2 armT = T.turn(t.pinBOnTernary[i1]);  // B_first − r_T
    T.r = k.B1 - armT;
    Vec2 armB[3];  // A_k − r_binary
    for (int i = 0; i < 3; ++i) {
        BodyState& b = bodies[t.binary[i]];
        const Vec2 e = toB[i] / t.L[i];
        setRotation(b, t.unitAB[i].dot(e), cross(t.unitAB[i], e), true);
        armB[i] = b.turn(t.pinAOnBinary[i]);
        b.r = A[i] - armB[i];
    }
    if (last == Stage::position) return true;

    const double inverseDet = 1.0 / det;
    Vec2 vA[3];
    for (int i = 0; i < 3; ++i) {
        const BodyState& known = bodies[t.known[i]];
        vA[i] = t.known[i] == 0 ? Vec2(0.0, 0.0) : Vec2(known.v + known.omega * perp(arm[i]));
    }
    const double b1 = k.w.dot(vA[i2] - vA[i1]), b2 = w3.dot(vA[i3] - vA[i1]);
    const double w1 = (b1 * a22 - a12 * b2) * inverseDet;
    const double wT = (a11 * b2 - a21 * b1) * inverseDet;
    const Vec2 vB1 = vA[i1] + w1 * perp(r1);
    const double w2 = cross(k.w, vB1 + wT * perp(k.u) - vA[i2]) / t.Lsq[i2];
    const double w3rate = cross(w3, vB1 + wT * perp(k.u3) - vA[i3]) / w3.squaredNorm();
    double omega[3];
    omega[i1] = w1;
    omega[i2] = w2;
    omega[i3] = w3rate;
    T.omega = wT;
    T.v = vB1 - wT * perp(armT);
    for (int i = 0; i < 3; ++i) {
        BodyState& b = bodies[t.binary[i]];
        b.omega = omega[i];
        b.v = vA[i] - omega[i] * perp(armB[i]);
    }
    if (last == Stage::velocity) return true;

    Vec2 aA[3];
    for (int i = 0; i < 3; ++i) {
        const BodyState& known = bodies[t.known[i]];
        aA[i] = t.known[i] == 0 ? Vec2(0.0, 0.0)
                                : Vec2(known.a + known.alpha * perp(arm[i]) - (known.omega * known.omega) * arm[i]);
    }
    const Vec2 chain = (w1 * w1) * r1 - aA[i1];  // −(aB1 − α1 r1⊥)
    const double c1 = k.w.dot(aA[i2] + chain + (wT * wT) * k.u) - (w2 * w2) * t.Lsq[i2];
    const double c2 = w3.dot(aA[i3] + chain + (wT * wT) * k.u3) - (w3rate * w3rate) * w3.squaredNorm();
    const double al1 = (c1 * a22 - a12 * c2) * inverseDet;
    const double alT = (a11 * c2 - a21 * c1) * inverseDet;
    const Vec2 aB1 = aA[i1] + al1 * perp(r1) - (w1 * w1) * r1;
    const Vec2 aB2 = aB1 + alT * perp(k.u) - (wT * wT) * k.u;
    const Vec2 aB3 = aB1 + alT * perp(k.u3) - (wT * wT) * k.u3;
    double alpha[3];
    alpha[i1] = al1;
    alpha[i2] = cross(k.w, aB2 - aA[i2]) / t.Lsq[i2];
    alpha[i3] = cross(w3, aB3 - aA[i3]) / w3.squaredNorm();
    T.alpha = alT;
    T.a = aB1 - alT * perp(armT) + (wT * wT) * armT;
    for (int i = 0; i < 3; ++i) {
        BodyState& b = bodies[t.binary[i]];
        b.alpha = alpha[i];
        b.a = aA[i] - alpha[i] * perp(armB[i]) + (omega[i] * omega[i]) * armB[i];
    }
    return true;
}

bool triadBackward(const TriadTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                   std::span<JointReaction> reactions)
{
    const BodyState& T = bodies[t.ternary];
    Vec2 A[3], B[3], unit[3], normal[3];  // normal[k]: the normal part ν_k r̂_k⊥ of g_k
    for (int k = 0; k < 3; ++k) {
        const BodyState& b = bodies[t.binary[k]];
        A[k] = b.r + b.turn(t.pinAOnBinary[k]);
        B[k] = T.r + T.turn(t.pinBOnTernary[k]);
        unit[k] = b.turn(t.unitAB[k]);
        // The binary's moment about A_k: L_k ν_k + M_k(A_k) = 0 for g_k, the force on it at B_k.
        const Wrench& W = effective[t.binary[k]];
        const double moment = W.moment + cross(b.r - A[k], W.force);
        normal[k] = (-moment / t.L[k]) * perp(unit[k]);
    }
    // The ternary: Σ μ_k r̂_k = W_T.f − Σ ν_k r̂_k⊥ and, about B1, Σ μ_k (B_k − B1) × r̂_k = M_T(B1) − Σ (B_k − B1) × ν_k
    // r̂_k⊥.
    const Wrench& WT = effective[t.ternary];
    Vec2 force = WT.force;
    double moment = WT.moment + cross(T.r - B[0], WT.force);
    double arm[3] = {0.0, 0.0, 0.0};
    for (int k = 0; k < 3; ++k) {
        const Vec2 p = B[k] - B[0];
        force -= normal[k];
        moment -= cross(p, normal[k]);
        arm[k] = cross(p, unit[k]);
    }
    // Cramer on the columns (r̂_k, arm_k).
    const auto det3 = [](const Vec2& x, double xm, const Vec2& y, double ym, const Vec2& z, double zm) {
        return x.x() * (y.y() * zm - ym * z.y()) - y.x() * (x.y() * zm - xm * z.y()) +
               z.x() * (x.y() * ym - xm * y.y());
    };
    const double det = det3(unit[0], arm[0], unit[1], arm[1], unit[2], arm[2]);
    if (!(std::abs(det) / t.size > kFallbackMeasure)) return false;
    const double inverseDet = 1.0 / det;
    const double mu[3] = {det3(force, moment, unit[1], arm[1], unit[2], arm[2]) * inverseDet,
                          det3(unit[0], arm[0], force, moment, unit[2], arm[2]) * inverseDet,
                          det3(unit[0], arm[0], unit[1], arm[1], force, moment) * inverseDet};
    for (int k = 0; k < 3; ++k) {
        const Vec2 g = mu[k] * unit[k] + normal[k];         // on binary k from T at B_k
        const Vec2 fA = -effective[t.binary[k]].force - g;  // on binary k from its known body at A_k
        reactions[t.internal[k]].force = t.internalSign[k] * g;
        reactions[t.external[k]].force = t.externalSign[k] * fA;
        if (t.known[k] != 0) {  // binary k pushes on its known body at A_k with −fA
            Wrench& w = effective[t.known[k]];
            w.force -= fA;
            w.moment -= cross(A[k] - bodies[t.known[k]].r, fA);
        }
    }
    return true;
}

}  // namespace dyad::patterns
