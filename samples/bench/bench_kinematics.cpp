// Speed against accuracy (docs/benchmarks.md): time per configuration of full
// kinematics + kinetostatics (positions, velocities, accelerations, reactions of the
// motion plan) for six mechanisms (the sixth a four-bar driven by a cylinder) and the methods plan / numeric / global,
// the Newton methods at Newton tolerances 1e-4 … 1e-14 (SolveOptions::tolerance), and a hand-written closed-form
// four-bar in the same binary. Each benchmark reports
//   s_per_config   seconds per configuration
//   pos_err        max over the pass of |Δr|/L and |Δphi| against the reference
//   reaction_err   max |ΔF| of the joint reactions / max |F_ref|
// against the tightest solution (the library's global method at its own stopping rule).
// After the run, the ratios measured in this run are printed side by side.
//
//   bench_kinematics --benchmark_min_time=0.05 --benchmark_out=samples/bench/results/kinematics.json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <string>

#include "bench_support.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/program.hpp"
#include "fourbar.hpp"
#include "mechanisms.hpp"

using namespace dyad;
using dyad::bench::Pass;
using dyad::bench::Runner;
namespace mech = dyad::test::mechanisms;

namespace {

// A four-bar driven by a cylinder between coupler (E) and rocker (F), across their pin Q
// (the program's cylinderRRR kernel; the plan solves its one group numerically).
const char* const kCylinderFourBar = R"(
name: Four-bar driven by a cylinder between coupler and rocker
gravity: [0, -9.81]
points:
  O: [0, 0]
  P: [0.2, 0.3]
  Q: [0.9, 0.55]
  R: [1.0, 0]
  E: [0.6, 0.8]
  F: [0.97, 0.25]
links:
  ground: {points: [O, R]}
  crank: {points: [O, P], mass: 1.0}
  coupler: {points: [P, Q, E], mass: 2.0}
  rocker: {points: [R, Q, F], mass: 1.5}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  cylinder: {type: distance, points: [E, F], links: [coupler, rocker]}
motion: {by: cylinder, from: 0.63, to: 0.68, steps: 51, speed: 0.1, acceleration: -0.05}
analysis: kinetostatic
loads:
  - {type: force, link: rocker, at: Q, value: [0, -50]}
)";

struct Subject {
    std::string name;
    std::unique_ptr<Mechanism> mechanism;
    Pass pass;
    // reference (global method, library stopping rule), per configuration of the pass
    std::vector<std::vector<BodyState>> bodies;
    std::vector<std::vector<JointReaction>> reactions;
    double reactionScale = 1.0;
};

std::vector<Subject>& subjects()
{
    static std::vector<Subject> all = [] {
        std::vector<Subject> s;
        const auto add = [&](std::string name, Mechanism m) {
            Subject subject{std::move(name), std::make_unique<Mechanism>(std::move(m)), {}, {}, {}, 1.0};
            subject.pass = bench::motionPass(*subject.mechanism);
            Runner reference(*subject.mechanism, Method::global);
            double scale = 0.0;
            for (std::size_t k = 0; k < subject.pass.size(); ++k) {
                const Outcome o = reference.step(subject.pass.x[k], subject.pass.xd[k], subject.pass.xdd[k]);
                if (!o.ok())
                    std::fprintf(stderr, "reference %s step %zu: %s\n", subject.name.c_str(), k, describe(o).c_str());
                subject.bodies.push_back(reference.data.bodies);
                subject.reactions.emplace_back(reference.forceState.reactions().begin(),
                                               reference.forceState.reactions().end());
                for (const JointReaction& r : reference.forceState.reactions()) scale = std::max(scale, r.force.norm());
            }
            subject.reactionScale = scale > 0.0 ? scale : 1.0;
            s.push_back(std::move(subject));
        };
        add("fourbar", bench::grashofFourBar());
        add("slider-crank", mech::sliderCrank().build());
        add("stephensonIII", mech::stephensonIII().build());
        add("pingpong", mech::pingPongTable().build());
        // triadMechanism()'s own motion, start → start + 0.2 rad (the fixture was redrawn: it
        // assembles from start − 1.5 to start + 2.5 rad, tests/support/mechanisms.hpp).
        add("triad", mech::triadMechanism().build());
        add("cylinder", loadMechanismFromString(kCylinderFourBar, "cylinder four-bar"));
        return s;
    }();
    return all;
}

struct Errors {
    double position = 0.0, reaction = 0.0;
    int failures = 0;
};

void accumulate(Errors& e, const Subject& s, std::size_t k, std::span<const BodyState> bodies,
                std::span<const JointReaction> reactions)
{
    const double length = s.mechanism->lengthScale();
    for (std::size_t l = 1; l < bodies.size(); ++l) {
        const BodyState& a = bodies[l];
        const BodyState& b = s.bodies[k][l];
        e.position = std::max(e.position, (a.r - b.r).norm() / length);
        e.position = std::max(e.position, std::abs(std::remainder(a.phi - b.phi, 2.0 * std::numbers::pi)));
    }
    for (std::size_t j = 0; j < reactions.size(); ++j)
        e.reaction = std::max(e.reaction, (reactions[j].force - s.reactions[k][j].force).norm() / s.reactionScale);
}

void report(benchmark::State& state, const Subject& s, const Errors& e, double tolerance)
{
    state.counters["s_per_config"] =
        benchmark::Counter(static_cast<double>(s.pass.size()),
                           benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["pos_err"] = e.position;
    state.counters["reaction_err"] = e.reaction;
    state.counters["tolerance"] = tolerance;
    state.counters["failures"] = e.failures;
}

void runMethod(benchmark::State& state, std::size_t subject, Method method, double tolerance)
{
    Subject& s = subjects()[subject];
    Runner runner(*s.mechanism, method, tolerance);
    // Accuracy pass (untimed).
    Errors e;
    for (std::size_t k = 0; k < s.pass.size(); ++k) {
        if (!runner.step(s.pass.x[k], s.pass.xd[k], s.pass.xdd[k]).ok()) ++e.failures;
        accumulate(e, s, k, runner.data.bodies, runner.forceState.reactions());
    }
    for (auto _ : state) {
        for (std::size_t k = 0; k < s.pass.size(); ++k) {
            Outcome o = runner.step(s.pass.x[k], s.pass.xd[k], s.pass.xdd[k]);
            benchmark::DoNotOptimize(o);
        }
        benchmark::ClobberMemory();
    }
    report(state, s, e, tolerance);
}

// ---------------------------------------------------------------------------------------
// The hand-written closed-form four-bar (crank + RRR), written plainly: positions,
// velocities, accelerations, then the joint reactions by the equilibrium of rocker and
// coupler about their pins. Same geometry, masses and gravity as grashofFourBar().

struct HandFourBar {
    Vec2 O{0, 0}, R{1, 0}, P0{0.2, 0.3}, Q0{0.9, 0.65};
    double a = 0, b = 0, c = 0;  // crank, coupler, rocker lengths
    double m1 = 1.0, m2 = 2.0, m3 = 1.5, I1 = 0, I2 = 0, I3 = 0;
    int sigma = 1;
    Vec2 g{0.0, -9.81};
    HandFourBar()
    {
        a = (P0 - O).norm();
        b = (Q0 - P0).norm();
        c = (Q0 - R).norm();
        I1 = m1 * a * a / 12;
        I2 = m2 * b * b / 12;
        I3 = m3 * c * c / 12;
        sigma = cross(R - P0, Q0 - P0) > 0 ? 1 : -1;
    }
    struct Out {
        Vec2 P, Q;
        double omega2, omega3, alpha2, alpha3;
        Vec2 FO, FP, FQ, FR;  // exerted by: ground on crank, crank on coupler, coupler on rocker, ground on rocker
        double torque;
    };
    void solve(double theta, double omega, double alpha, Out& o) const
    {
        const Vec2 u(std::cos(theta), std::sin(theta));
        const Vec2 P = O + a * u;
        const Vec2 d = R - P;
        const double dd = d.norm();
        const double p = (b * b - c * c + dd * dd) / (2 * dd);
        const double h = std::sqrt(std::max(b * b - p * p, 0.0));
        const Vec2 Q = P + (p / dd) * d + (sigma * h / dd) * perp(d);
        const Vec2 PQ = Q - P, RQ = Q - R, OP = P - O;
        // velocities: vP + w2 (Q−P)⊥ = w3 (Q−R)⊥
        const Vec2 vP = omega * perp(OP);
        const Vec2 e1 = perp(PQ), e2 = -perp(RQ);
        const double det = cross(e1, e2);
        const double w2 = cross(-vP, e2) / det, w3 = cross(e1, -vP) / det;
        // accelerations: a2 (Q−P)⊥ − a3 (Q−R)⊥ = −aP + w2²(Q−P) − w3²(Q−R)
        const Vec2 aP = alpha * perp(OP) - omega * omega * OP;
        const Vec2 rhs = -aP + w2 * w2 * PQ - w3 * w3 * RQ;
        const double al2 = cross(rhs, e2) / det, al3 = cross(e1, rhs) / det;
        // centres of mass and their accelerations
        const Vec2 G1 = O + 0.5 * OP, G2 = P + 0.5 * PQ, G3 = R + 0.5 * RQ;
        const Vec2 aG1 = alpha * perp(G1 - O) - omega * omega * (G1 - O);
        const Vec2 aG2 = aP + al2 * perp(G2 - P) - w2 * w2 * (G2 - P);
        const Vec2 aG3 = al3 * perp(G3 - R) - w3 * w3 * (G3 - R);
        const Vec2 W1 = m1 * (g - aG1), W2 = m2 * (g - aG2), W3 = m3 * (g - aG3);
        const double M1 = -I1 * alpha, M2 = -I2 * al2, M3 = -I3 * al3;
        // F = force of the coupler on the rocker at Q:
        //   rocker about R: (Q−R)×F + (G3−R)×W3 + M3 = 0
        //   coupler about P: (Q−P)×(−F) + (G2−P)×W2 + M2 = 0
        const double k3 = -(cross(G3 - R, W3) + M3), k2 = cross(G2 - P, W2) + M2;
        // u×F = u.x F.y − u.y F.x
        const double A11 = -RQ.y(), A12 = RQ.x(), A21 = -PQ.y(), A22 = PQ.x();
        const double D = A11 * A22 - A12 * A21;
        const Vec2 F((k3 * A22 - A12 * k2) / D, (A11 * k2 - A21 * k3) / D);
        o.P = P;
        o.Q = Q;
        o.omega2 = w2;
        o.omega3 = w3;
        o.alpha2 = al2;
        o.alpha3 = al3;
        o.FQ = F;
        o.FP = F - W2;
        o.FR = -F - W3;
        o.FO = o.FP - W1;
        o.torque = cross(OP, o.FP) - cross(G1 - O, W1) - M1;
    }
};

/// The four-bar as lean as hand code gets: direction cosines, one sincos, one square root,
/// two divisions (1/|d|² for the circle intersection, 1/det for Cramer's rule, reused by the
/// statics), the coupler–rocker pin force from the two links' moment balances, then the
/// crank. Outputs: the crank torque, the four pin forces, ω and α of coupler and rocker.
struct LeanFourBar {
    HandFourBar base;
    double bb = 0, cc = 0;
    LeanFourBar()
    {
        bb = base.b * base.b;
        cc = base.c * base.c;
    }
    struct Out {
        double omega2, omega3, alpha2, alpha3;
        Vec2 FO, FP, FQ, FR;  // exerted by: ground on crank, crank on coupler, coupler on rocker, ground on rocker
        double torque;
    };
    void solve(double theta, double omega, double alpha, Out& o) const
    {
        const HandFourBar& h = base;
        const Vec2 OP = h.a * Vec2(std::cos(theta), std::sin(theta));  // O at the origin
        const Vec2 d = h.R - OP;
        const double inverseSq = 1.0 / d.squaredNorm();
        const double along = 0.5 * (bb - cc + d.squaredNorm()) * inverseSq;
        const double height = std::sqrt(std::max(bb * inverseSq - along * along, 0.0));
        const Vec2 PQ = along * d + (h.sigma * height) * perp(d);  // Q − P
        const Vec2 RQ = OP + PQ - h.R;                             // Q − R
        const double inverseDet = 1.0 / cross(PQ, RQ);
        // ω2 (Q−P)⊥ − ω3 (Q−R)⊥ = −v_P
        const Vec2 vP = omega * perp(OP);
        const double w2 = -vP.dot(RQ) * inverseDet, w3 = -vP.dot(PQ) * inverseDet;
        const Vec2 aP = alpha * perp(OP) - (omega * omega) * OP;
        const Vec2 e = (w2 * w2) * PQ - (w3 * w3) * RQ - aP;
        const double al2 = e.dot(RQ) * inverseDet, al3 = e.dot(PQ) * inverseDet;
        // gravity and d'Alembert forces at the centres of mass (midway along each bar)
        const Vec2 W2 = h.m2 * (h.g - aP - 0.5 * (al2 * perp(PQ) - (w2 * w2) * PQ));
        const Vec2 W3 = h.m3 * (h.g - 0.5 * (al3 * perp(RQ) - (w3 * w3) * RQ));
        // F of the coupler on the rocker at Q: rocker about R, (Q−R)×F = −(½(Q−R)×W3 − I3α3);
        // coupler about P, (Q−P)×F = ½(Q−P)×W2 − I2α2 (Cramer with the same 1/det)
        const double k3 = h.I3 * al3 - 0.5 * cross(RQ, W3), k2 = 0.5 * cross(PQ, W2) - h.I2 * al2;
        const Vec2 F = (k2 * RQ - k3 * PQ) * inverseDet;
        const Vec2 W1 = h.m1 * (h.g - 0.5 * (alpha * perp(OP) - (omega * omega) * OP));
        o.omega2 = w2;
        o.omega3 = w3;
        o.alpha2 = al2;
        o.alpha3 = al3;
        o.FQ = F;
        o.FP = F - W2;
        o.FR = -F - W3;
        o.FO = o.FP - W1;
        o.torque = cross(OP, o.FP) - 0.5 * cross(OP, W1) + h.I1 * alpha;
    }
};

/// The same four-bar written by hand with the plan's outputs and checks (the "equal
/// outputs" row of docs/benchmarks.md): every body frame's full state (r, unwrapped φ by
/// one atan2 per turned body as the plan does, c, s, v, ω, a, α), the body wrenches at the
/// frame origins, the 9 row multipliers (4 pins × 2 + the motor), the 4 joint reactions and
/// the effort; the discriminant tested for cannot-assemble and the transmission sine for
/// singular. Frames as in the library: each link's origin is its first point (crank O,
/// coupler P, rocker R), φ = 0 as drawn.
struct HandFourBarFull {
    HandFourBar base;
    double theta0 = 0.0;     // the crank's drawn angle
    Vec2 coupler0, rocker0;  // drawn Q − P and Q − R
    struct Out {
        std::array<BodyState, 4> bodies{};  // ground, crank, coupler, rocker
        std::array<Wrench, 4> wrenches{};
        std::array<double, 9> multipliers{};
        std::array<JointReaction, 4> reactions{};  // O, P, Q, R
        double effort = 0.0;
        int status = 0;  // 0 ok, 1 cannot assemble, 2 singular
    };
    HandFourBarFull()
    {
        theta0 = std::atan2(base.P0.y() - base.O.y(), base.P0.x() - base.O.x());
        coupler0 = base.Q0 - base.P0;
        rocker0 = base.Q0 - base.R;
    }
    static void turnTo(BodyState& b, const Vec2& from, const Vec2& to)
    {
        double c = from.dot(to), s = cross(from, to);
        const double n = std::sqrt(c * c + s * s);
        c /= n;
        s /= n;
        b.phi += std::atan2(s * b.c - c * b.s, c * b.c + s * b.s);
        b.c = c;
        b.s = s;
    }
    void solve(double theta, double omega, double alpha, Out& o) const
    {
        const HandFourBar& h = base;
        const Vec2 u(std::cos(theta), std::sin(theta));
        const Vec2 P = h.O + h.a * u;
        const Vec2 d = h.R - P;
        const double dd = d.norm();
        const double p = (h.b * h.b - h.c * h.c + dd * dd) / (2 * dd);
        const double h2 = h.b * h.b - p * p;
        if (h2 < -1e-10 * h.b * h.b) {
            o.status = 1;
            return;
        }
        const Vec2 Q = P + (p / dd) * d + (h.sigma * std::sqrt(std::max(h2, 0.0)) / dd) * perp(d);
        const Vec2 PQ = Q - P, RQ = Q - h.R, OP = P - h.O;
        BodyState& crank = o.bodies[1];
        BodyState& coupler = o.bodies[2];
        BodyState& rocker = o.bodies[3];
        crank.phi = theta - theta0;
        crank.c = std::cos(crank.phi);
        crank.s = std::sin(crank.phi);
        crank.r = h.O;
        turnTo(coupler, coupler0, PQ);
        coupler.r = P;
        turnTo(rocker, rocker0, RQ);
        rocker.r = h.R;
        // velocities
        const Vec2 vP = omega * perp(OP);
        const Vec2 e1 = perp(PQ), e2 = -perp(RQ);
        const double det = cross(e1, e2);
        if (!(std::abs(det / (h.b * h.c)) > 1e-8)) {
            o.status = 2;
            return;
        }
        const double w2 = cross(-vP, e2) / det, w3 = cross(e1, -vP) / det;
        crank.omega = omega;
        crank.v = Vec2(0, 0);
        coupler.omega = w2;
        coupler.v = vP;
        rocker.omega = w3;
        rocker.v = Vec2(0, 0);
        // accelerations
        const Vec2 aP = alpha * perp(OP) - omega * omega * OP;
        const Vec2 rhs = -aP + w2 * w2 * PQ - w3 * w3 * RQ;
        const double al2 = cross(rhs, e2) / det, al3 = cross(e1, rhs) / det;
        crank.alpha = alpha;
        crank.a = Vec2(0, 0);
        coupler.alpha = al2;
        coupler.a = aP;
        rocker.alpha = al3;
        rocker.a = Vec2(0, 0);
        // wrenches at the frame origins (gravity + d'Alembert inertia, centres of mass midway)
        const Vec2 G1 = 0.5 * OP, G2 = 0.5 * PQ, G3 = 0.5 * RQ;  // arms from the origins
        const Vec2 aG1 = alpha * perp(G1) - omega * omega * G1;
        const Vec2 aG2 = aP + al2 * perp(G2) - w2 * w2 * G2;
        const Vec2 aG3 = al3 * perp(G3) - w3 * w3 * G3;
        const Vec2 W1 = h.m1 * (h.g - aG1), W2 = h.m2 * (h.g - aG2), W3 = h.m3 * (h.g - aG3);
        const double M1 = -h.I1 * alpha, M2 = -h.I2 * al2, M3 = -h.I3 * al3;
        o.wrenches[1] = {W1, M1 + cross(G1, W1)};
        o.wrenches[2] = {W2, M2 + cross(G2, W2)};
        o.wrenches[3] = {W3, M3 + cross(G3, W3)};
        // reactions: the force F of the coupler on the rocker at Q from the two moment balances
        const double k3 = -(cross(G3, W3) + M3), k2 = cross(G2, W2) + M2;
        const double A11 = -RQ.y(), A12 = RQ.x(), A21 = -PQ.y(), A22 = PQ.x();
        const double D = A11 * A22 - A12 * A21;
        const Vec2 F((k3 * A22 - A12 * k2) / D, (A11 * k2 - A21 * k3) / D);
        const Vec2 FP = F - W2, FR = -F - W3, FO = FP - W1;  // on the coupler, rocker, crank
        o.reactions[0].force = FO;
        o.reactions[1].force = FP;
        o.reactions[2].force = F;
        o.reactions[3].force = FR;
        o.effort = cross(OP, FP) - cross(G1, W1) - M1;
        // multipliers: a pin row's λ is the force of its links[0] on links[1] along its axis
        for (int j = 0; j < 4; ++j) {
            o.multipliers[2 * j] = o.reactions[j].force.x();
            o.multipliers[2 * j + 1] = o.reactions[j].force.y();
        }
        o.multipliers[8] = -o.effort;
        o.status = 0;
    }
};

/// The timed loop of a hand-written four-bar over the subject's pass.
template <typename Hand, typename Out>
void timeHand(benchmark::State& state, const Subject& s, const Hand& hand, Out& out)
{
    for (auto _ : state) {
        for (std::size_t k = 0; k < s.pass.size(); ++k) {
            hand.solve(s.pass.x[k][0], s.pass.xd[k][0], s.pass.xdd[k][0], out);
            benchmark::DoNotOptimize(out);
        }
        benchmark::ClobberMemory();
    }
}

void runHandFull(benchmark::State& state)
{
    Subject& s = subjects()[0];
    const HandFourBarFull hand;
    HandFourBarFull::Out out{};
    Errors e;
    const Mechanism& m = *s.mechanism;
    const JointId O = m.jointId("O"), P = m.jointId("P"), Q = m.jointId("Q"), R = m.jointId("R");
    for (std::size_t k = 0; k < s.pass.size(); ++k) {
        hand.solve(s.pass.x[k][0], s.pass.xd[k][0], s.pass.xdd[k][0], out);
        for (std::uint32_t l = 1; l < 4; ++l) {
            const BodyState& ref = s.bodies[k][l];
            const BodyState& b = out.bodies[l];
            e.position = std::max({e.position, (b.r - ref.r).norm() / m.lengthScale(), std::abs(b.phi - ref.phi),
                                   (b.v - ref.v).norm() / (1.0 + ref.v.norm()),
                                   std::abs(b.omega - ref.omega) / (1.0 + std::abs(ref.omega)),
                                   (b.a - ref.a).norm() / (1.0 + ref.a.norm()),
                                   std::abs(b.alpha - ref.alpha) / (1.0 + std::abs(ref.alpha))});
        }
        const auto& r = s.reactions[k];
        int j = 0;
        for (JointId joint : {O, P, Q, R})
            e.reaction =
                std::max(e.reaction, (out.reactions[j++].force - r[joint.index()].force).norm() / s.reactionScale);
    }
    timeHand(state, s, hand, out);
    report(state, s, e, 0.0);
}

void runHand(benchmark::State& state)
{
    Subject& s = subjects()[0];
    const HandFourBar hand;
    HandFourBar::Out out{};
    Errors e;
    const Mechanism& m = *s.mechanism;
    const JointId O = m.jointId("O"), P = m.jointId("P"), Q = m.jointId("Q"), R = m.jointId("R");
    const LinkId coupler = m.linkId("coupler");
    for (std::size_t k = 0; k < s.pass.size(); ++k) {
        hand.solve(s.pass.x[k][0], s.pass.xd[k][0], s.pass.xdd[k][0], out);
        const BodyState& ref = s.bodies[k][coupler.index()];
        e.position = std::max(e.position, (out.P - ref.r).norm() / m.lengthScale());
        const auto& r = s.reactions[k];
        for (auto [joint, force] : {std::pair{O, out.FO}, {P, out.FP}, {Q, out.FQ}, {R, out.FR}})
            e.reaction = std::max(e.reaction, (force - r[joint.index()].force).norm() / s.reactionScale);
    }
    timeHand(state, s, hand, out);
    report(state, s, e, 0.0);
}

/// The errors of a lean four-bar's outputs against the subject's reference.
Errors leanErrors(const Subject& s, const std::function<void(std::size_t, LeanFourBar::Out&)>& solve)
{
    Errors e;
    const Mechanism& m = *s.mechanism;
    const JointId O = m.jointId("O"), P = m.jointId("P"), Q = m.jointId("Q"), R = m.jointId("R");
    const LinkId coupler = m.linkId("coupler"), rocker = m.linkId("rocker");
    for (std::size_t k = 0; k < s.pass.size(); ++k) {
        LeanFourBar::Out out{};
        solve(k, out);
        const BodyState& c = s.bodies[k][coupler.index()];
        const BodyState& r = s.bodies[k][rocker.index()];
        e.position = std::max({e.position, std::abs(out.omega2 - c.omega) / (1.0 + std::abs(c.omega)),
                               std::abs(out.omega3 - r.omega) / (1.0 + std::abs(r.omega)),
                               std::abs(out.alpha2 - c.alpha) / (1.0 + std::abs(c.alpha)),
                               std::abs(out.alpha3 - r.alpha) / (1.0 + std::abs(r.alpha))});
        const auto& ref = s.reactions[k];
        for (auto [joint, force] : {std::pair{O, out.FO}, {P, out.FP}, {Q, out.FQ}, {R, out.FR}})
            e.reaction = std::max(e.reaction, (force - ref[joint.index()].force).norm() / s.reactionScale);
    }
    return e;
}

void runLean(benchmark::State& state)
{
    Subject& s = subjects()[0];
    const LeanFourBar lean;
    Errors e = leanErrors(s, [&](std::size_t k, LeanFourBar::Out& out) {
        lean.solve(s.pass.x[k][0], s.pass.xd[k][0], s.pass.xdd[k][0], out);
    });
    // The torque against the plan's (the global reference keeps no efforts).
    Runner plan(*s.mechanism, Method::plan);
    for (std::size_t k = 0; k < s.pass.size(); ++k) {
        LeanFourBar::Out out{};
        lean.solve(s.pass.x[k][0], s.pass.xd[k][0], s.pass.xdd[k][0], out);
        (void)plan.step(s.pass.x[k], s.pass.xd[k], s.pass.xdd[k]);
        e.reaction = std::max(e.reaction, std::abs(out.torque - plan.forceState.efforts()[0]) /
                                              (s.reactionScale * s.mechanism->lengthScale()));
    }
    if (!(e.position < 1e-9 && e.reaction < 1e-9))
        state.SkipWithError("the lean four-bar disagrees with the reference");
    LeanFourBar::Out out{};
    timeHand(state, s, lean, out);
    report(state, s, e, 0.0);
}

/// The compiled program on the four-bar: `lean` asks for the lean form's outputs only
/// (efforts, the four reactions, the motion of coupler and rocker without angles), else
/// everything analyze writes.
void runProgram(benchmark::State& state, bool lean)
{
    Subject& s = subjects()[0];
    const Mechanism& m = *s.mechanism;
    const Plan plan = decompose(m, bench::motionActuators(m));
    Outputs outputs;
    if (lean) {
        outputs.allMotion = false;
        outputs.motionOf = {m.linkId("coupler"), m.linkId("rocker")};
        outputs.angles = false;
    }
    const Program program = compile(m, plan, outputs);
    ProgramState st(program);
    Errors e;
    for (std::size_t k = 0; k < s.pass.size(); ++k) {
        if (!evaluate(program, st, s.pass.x[k], s.pass.xd[k], s.pass.xdd[k]).ok()) ++e.failures;
        std::vector<BodyState> bodies(st.bodies().begin(), st.bodies().end());
        if (lean)  // only the requested bodies' rates are compared (the rest is not asked for)
            for (std::size_t l = 0; l < bodies.size(); ++l) bodies[l].phi = s.bodies[k][l].phi;
        accumulate(e, s, k, bodies, st.reactions());
    }
    if (!(e.position < 1e-9 && e.reaction < 1e-9)) state.SkipWithError("the program disagrees with the reference");
    for (auto _ : state) {
        for (std::size_t k = 0; k < s.pass.size(); ++k) {
            Outcome o = evaluate(program, st, s.pass.x[k], s.pass.xd[k], s.pass.xdd[k]);
            benchmark::DoNotOptimize(o);
        }
        benchmark::ClobberMemory();
    }
    report(state, s, e, 0.0);
}

/// The compiled program (everything) of any subject, of its plan or of the numeric method's
/// (every group by the local Newton solve).
void runProgramOf(benchmark::State& state, std::size_t subject, Method method)
{
    Subject& s = subjects()[subject];
    const Program program =
        compile(*s.mechanism, decompose(*s.mechanism, bench::motionActuators(*s.mechanism), method));
    ProgramState st(program);
    Errors e;
    for (std::size_t k = 0; k < s.pass.size(); ++k) {
        if (!evaluate(program, st, s.pass.x[k], s.pass.xd[k], s.pass.xdd[k]).ok()) ++e.failures;
        accumulate(e, s, k, st.bodies(), st.reactions());
    }
    for (auto _ : state) {
        for (std::size_t k = 0; k < s.pass.size(); ++k) {
            Outcome o = evaluate(program, st, s.pass.x[k], s.pass.xd[k], s.pass.xdd[k]);
            benchmark::DoNotOptimize(o);
        }
        benchmark::ClobberMemory();
    }
    report(state, s, e, 0.0);
}

/// Collects every run's time per configuration for the ratio table.
/// With --benchmark_repetitions the median of the repetitions is used (with
/// --benchmark_enable_random_interleaving=true the repetitions of all benchmarks are
/// interleaved, so slow phases of a shared machine spread over every method alike).
class RatioReporter : public benchmark::ConsoleReporter {
public:
    std::map<std::string, double> perConfig;
    void ReportRuns(const std::vector<Run>& runs) override
    {
        for (const Run& run : runs) {
            const auto it = run.counters.find("s_per_config");
            if (it == run.counters.end()) continue;
            const std::string name = run.run_name.function_name;  // without the aggregate suffix
            if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median") {
                perConfig[name] = it->second.value;
                medians.insert(name);
            }
            else if (run.run_type == Run::RT_Iteration && !medians.count(name))
                perConfig[name] = it->second.value;
        }
        ConsoleReporter::ReportRuns(runs);
    }

private:
    std::set<std::string> medians;
};

}  // namespace

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    const double tolerances[] = {1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14};
    std::vector<std::string> names;
    for (std::size_t i = 0; i < subjects().size(); ++i) {
        const std::string base = "kinematics/" + subjects()[i].name + "/";
        benchmark::RegisterBenchmark((base + "plan").c_str(), runMethod, i, Method::plan, 0.0);
        benchmark::RegisterBenchmark((base + "numeric").c_str(), runMethod, i, Method::numeric, 0.0);
        benchmark::RegisterBenchmark((base + "global").c_str(), runMethod, i, Method::global, 0.0);
        for (const double t : tolerances)
            for (const Method method : {Method::numeric, Method::global}) {
                char name[64];
                std::snprintf(name, sizeof name, "%s/tol:%.0e", std::string(toString(method)).c_str(), t);
                benchmark::RegisterBenchmark((base + name).c_str(), runMethod, i, method, t);
            }
        if (i == 0) benchmark::RegisterBenchmark("kinematics/fourbar/hand", runHand);
        if (i == 0) benchmark::RegisterBenchmark("kinematics/fourbar/hand-full", runHandFull);
        if (i == 0) benchmark::RegisterBenchmark("kinematics/fourbar/lean", runLean);
        if (i == 0) benchmark::RegisterBenchmark("kinematics/fourbar/program-lean", runProgram, true);
        benchmark::RegisterBenchmark((base + "program").c_str(), runProgramOf, i, Method::plan);
        if (subjects()[i].name == "cylinder")
            benchmark::RegisterBenchmark((base + "program-numeric").c_str(), runProgramOf, i, Method::numeric);
        names.push_back(subjects()[i].name);
    }
    RatioReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);

    // The ratios of this run, side by side. Only benchmarks that ran in this invocation
    // have a time: a mechanism filtered out (--benchmark_filter) is left out of the table
    // and a missing entry prints as "-" (never a NaN ratio).
    const auto& t = reporter.perConfig;
    const auto get = [&](const std::string& n) -> std::optional<double> {
        const auto it = t.find(n);
        if (it == t.end() || !std::isfinite(it->second)) return std::nullopt;
        return it->second;
    };
    const auto cell = [](std::optional<double> value, double factor, const char* format) {
        char text[32];
        if (!value) return std::string("-");
        std::snprintf(text, sizeof text, format, *value * factor);
        return std::string(text);
    };
    const auto ratio = [](std::optional<double> a, std::optional<double> b) -> std::optional<double> {
        if (!a || !b) return std::nullopt;
        return *a / *b;
    };
    std::printf("\n%-14s %12s %12s %12s %14s %14s\n", "mechanism", "plan [ns]", "numeric [ns]", "global [ns]",
                "global/plan", "numeric/plan");
    for (const std::string& n : names) {
        const auto plan = get("kinematics/" + n + "/plan"), numeric = get("kinematics/" + n + "/numeric"),
                   global = get("kinematics/" + n + "/global");
        if (!plan && !numeric && !global) continue;
        std::printf("%-14s %12s %12s %12s %14s %14s\n", n.c_str(), cell(plan, 1e9, "%.0f").c_str(),
                    cell(numeric, 1e9, "%.0f").c_str(), cell(global, 1e9, "%.0f").c_str(),
                    cell(ratio(global, plan), 1.0, "%.2f").c_str(), cell(ratio(numeric, plan), 1.0, "%.2f").c_str());
    }
    const auto hand = get("kinematics/fourbar/hand"), plan = get("kinematics/fourbar/plan");
    const auto global12 = get("kinematics/fourbar/global/tol:1e-12");
    if (hand || plan)
        std::printf("\nfour-bar: hand-written closed form %s ns, plan %s ns: plan/hand = %s; global(1e-12)/plan = %s\n",
                    cell(hand, 1e9, "%.0f").c_str(), cell(plan, 1e9, "%.0f").c_str(),
                    cell(ratio(plan, hand), 1.0, "%.2f").c_str(), cell(ratio(global12, plan), 1.0, "%.2f").c_str());
    const auto handFull = get("kinematics/fourbar/hand-full");
    if (handFull && plan)
        std::printf("four-bar: hand-written with the plan's outputs and checks %s ns: plan/hand-full = %s\n",
                    cell(handFull, 1e9, "%.0f").c_str(), cell(ratio(plan, handFull), 1.0, "%.2f").c_str());
    const auto lean = get("kinematics/fourbar/lean"), programLean = get("kinematics/fourbar/program-lean"),
               program = get("kinematics/fourbar/program"), global = get("kinematics/fourbar/global");
    if (lean && programLean)
        std::printf("four-bar: lean hand form %s ns, program with its outputs %s ns: program-lean/lean = %s\n",
                    cell(lean, 1e9, "%.1f").c_str(), cell(programLean, 1e9, "%.1f").c_str(),
                    cell(ratio(programLean, lean), 1.0, "%.2f").c_str());
    if (handFull && program)
        std::printf(
            "four-bar: program (everything analyze writes) %s ns: program/hand-full = %s, plan/program = %s, "
            "global/program = %s\n",
            cell(program, 1e9, "%.1f").c_str(), cell(ratio(program, handFull), 1.0, "%.2f").c_str(),
            cell(ratio(plan, program), 1.0, "%.2f").c_str(), cell(ratio(global, program), 1.0, "%.1f").c_str());
    for (const std::string& n : names) {
        const auto p = get("kinematics/" + n + "/program"), p4 = get("kinematics/fourbar/program");
        if (p && p4)
            std::printf("%-14s program %8s ns, /four-bar program = %s\n", n.c_str(), cell(p, 1e9, "%.0f").c_str(),
                        cell(ratio(p, p4), 1.0, "%.2f").c_str());
    }
    const auto cylinder = get("kinematics/cylinder/program"),
               cylinderNumeric = get("kinematics/cylinder/program-numeric");
    if (cylinder && cylinderNumeric)
        std::printf(
            "cylinder four-bar: program (cylinderRRR kernel) %s ns, numeric method's program %s ns: "
            "numeric/kernel = %s\n",
            cell(cylinder, 1e9, "%.0f").c_str(), cell(cylinderNumeric, 1e9, "%.0f").c_str(),
            cell(ratio(cylinderNumeric, cylinder), 1.0, "%.2f").c_str());
    benchmark::Shutdown();
    return 0;
}
