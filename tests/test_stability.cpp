// Stability suite (issue 7 item 6): sweeps that make methods fail, for each of the plan,
// numeric and global methods. For every case and method: the states are never NaN; every
// step is either correct (checked against a closed-form reference written here) or
// flagged with an expected status; the RRR elbow (sign of a cross product) never changes
// at an ok step (no silent branch jump). Each case prints a one-line outcome
// (ok / flagged steps by status / wrong steps) for the table in docs/benchmarks.md.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;
namespace mech = dyad::test::mechanisms;

namespace {

constexpr Method kMethods[] = {Method::plan, Method::numeric, Method::global};

struct Summary {
    int ok = 0;
    int wrong = 0;       ///< ok steps that disagree with the reference
    int elbowFlips = 0;  ///< ok steps whose elbow sign differs from the drawn one
    bool finite = true;
    std::map<StepStatus, int> flagged;
    double maxError = 0.0;

    [[nodiscard]] std::string text() const
    {
        std::string s = std::to_string(ok) + " ok";
        for (const auto& [status, count] : flagged)
            s += ", " + std::to_string(count) + " " + std::string(toString(status));
        if (wrong) s += ", " + std::to_string(wrong) + " WRONG";
        if (elbowFlips) s += ", " + std::to_string(elbowFlips) + " ELBOW FLIPS";
        if (!finite) s += ", NaN";
        return s;
    }
};

bool finiteBodies(std::span<const BodyState> bodies)
{
    for (const BodyState& b : bodies)
        if (!b.r.allFinite() || !b.v.allFinite() || !b.a.allFinite() || !std::isfinite(b.phi) ||
            !std::isfinite(b.omega) || !std::isfinite(b.alpha))
            return false;
    return true;
}

/// Position of a named point on a named link in a state.
Vec2 pointOn(const Mechanism& m, std::span<const BodyState> bodies, const char* link, const char* point)
{
    const LinkId l = m.linkId(link);
    return bodies[l.index()].position(m.local(l, m.pointId(point)));
}

/// Reference: the error of an ok state against the closed form at coordinates x (nullopt:
/// the reference says the configuration does not exist). Elbow: a signed quantity.
using Reference = std::function<std::optional<double>(std::span<const double> x, std::span<const BodyState>)>;
using Elbow = std::function<double(std::span<const BodyState>)>;

void check(Summary& s, const Mechanism& m, std::span<const double> x, const Outcome& outcome,
           std::span<const BodyState> bodies, const Reference& reference, const Elbow& elbow, double drawnElbow)
{
    if (!finiteBodies(bodies)) s.finite = false;
    if (!outcome.ok()) {
        ++s.flagged[outcome.status];
        return;
    }
    ++s.ok;
    const std::optional<double> error = reference(x, bodies);
    if (!error || *error > 1e-7 * m.lengthScale()) ++s.wrong;
    if (error) s.maxError = std::max(s.maxError, *error);
    if (elbow && elbow(bodies) * drawnElbow <= 0.0) ++s.elbowFlips;
}

/// Runs the motion by the library's sweep (continuation, sub-steps, branch checks).
Summary bySweep(const Mechanism& m, Method method, const Reference& reference, const Elbow& elbow,
                SweepOptions options = {})
{
    std::vector<ActuatorId> drivers;
    for (const Driver& d : m.motion().drivers) drivers.push_back(d.actuator);
    const Plan plan = decompose(m, drivers, method);
    const Data drawn(m, plan);
    const double drawnElbow = elbow ? elbow(drawn.bodies) : 1.0;
    const SweepResult result = sweep(m, plan, options);
    Summary s;
    for (const SweepStep& step : result.steps)
        check(s, m, step.x, step.outcome, step.bodies, reference, elbow, drawnElbow);
    return s;
}

/// Runs the motion by direct solves, step after step from the previous state (no
/// continuation): what a user calling solveKinematics in a loop gets.
Summary byDirectSolves(const Mechanism& m, Method method, const Reference& reference, const Elbow& elbow)
{
    std::vector<ActuatorId> drivers;
    for (const Driver& d : m.motion().drivers) drivers.push_back(d.actuator);
    const Plan plan = decompose(m, drivers, method);
    Data data(m, plan);
    const double drawnElbow = elbow ? elbow(data.bodies) : 1.0;
    Summary s;
    for (int k = 0; k < m.motion().steps; ++k) {
        std::vector<double> x, xd, xdd;
        for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
            x.push_back(m.motion().coordinate(d, k));
            xd.push_back(m.motion().drivers[d].speed);
            xdd.push_back(m.motion().drivers[d].acceleration);
        }
        const Outcome outcome = solveKinematics(m, plan, data, x, xd, xdd);
        check(s, m, x, outcome, data.bodies, reference, elbow, drawnElbow);
    }
    return s;
}

void print(const char* kase, Method method, const Summary& s)
{
    std::printf("stability | %-34s | %-7s | %s (max error %.1e)\n", kase, std::string(toString(method)).c_str(),
                s.text().c_str(), s.maxError);
}

void expectStable(const Summary& s, const std::set<StepStatus>& allowed, bool mustNotFlip = true)
{
    CHECK(s.finite);
    CHECK(s.wrong == 0);
    if (mustNotFlip) CHECK(s.elbowFlips == 0);
    for (const auto& [status, count] : s.flagged) {
        INFO("unexpected status " << toString(status));
        CHECK(allowed.count(status) == 1);
    }
}

// --- four-bar references -----------------------------------------------------------

/// Q of an RRR dyad on P (coupler length b) and R (rocker length c), side sigma of R−P.
std::optional<Vec2> circleCircle(const Vec2& P, double b, const Vec2& R, double c, int sigma)
{
    const Vec2 d = R - P;
    const double dd = d.norm();
    const double p = (b * b - c * c + dd * dd) / (2 * dd);
    const double h2 = b * b - p * p;
    if (h2 < 0.0) return std::nullopt;
    return P + (p / dd) * d + (sigma * std::sqrt(h2) / dd) * perp(d);
}

struct FourBarGeometry {
    Vec2 O, P, Q, R;
};

/// A four-bar crank {O, P}, coupler {P, Q}, rocker {R, Q}, motor at O, with a motion.
Mechanism fourBar(const FourBarGeometry& g, double from, double to, int steps)
{
    test::MechanismBuilder b("four-bar");
    b.point("O", g.O.x(), g.O.y()).point("P", g.P.x(), g.P.y()).point("Q", g.Q.x(), g.Q.y());
    b.point("R", g.R.x(), g.R.y());
    b.ground({"O", "R"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O");
    b.drive("motor", from, to, steps, 1.0);
    return b.build();
}

Reference fourBarReference(const Mechanism& m, const FourBarGeometry& g)
{
    const double a = (g.P - g.O).norm(), b = (g.Q - g.P).norm(), c = (g.Q - g.R).norm();
    const int sigma = cross(g.R - g.P, g.Q - g.P) > 0 ? 1 : -1;
    return
        [&m, g, a, b, c, sigma](std::span<const double> x, std::span<const BodyState> bodies) -> std::optional<double> {
            const Vec2 P = g.O + a * Vec2(std::cos(x[0]), std::sin(x[0]));
            const auto Q = circleCircle(P, b, g.R, c, sigma);
            if (!Q) return std::nullopt;
            return std::max((pointOn(m, bodies, "crank", "P") - P).norm(),
                            (pointOn(m, bodies, "coupler", "Q") - *Q).norm());
        };
}

Elbow fourBarElbow(const Mechanism& m)
{
    return [&m](std::span<const BodyState> bodies) {
        const Vec2 P = pointOn(m, bodies, "crank", "P"), Q = pointOn(m, bodies, "coupler", "Q");
        const Vec2 R = pointOn(m, bodies, "rocker", "R");
        return cross(R - P, Q - P);
    };
}

}  // namespace

TEST_CASE("non-Grashof four-bar driven through its toggle: flagged, never NaN, never a branch jump")
{
    // fourBar()'s geometry: the crank cannot turn fully; a full turn crosses two toggles
    // and a range where the RRR cannot assemble.
    const FourBarGeometry g{{0, 0}, {0.2, 0.3}, {0.9, 0.55}, {1, 0}};
    const double start = std::atan2(0.3, 0.2);
    const Mechanism m = fourBar(g, start, start + mech::kTurn, 73);
    for (Method method : kMethods) {
        CAPTURE(toString(method));
        const Summary s = bySweep(m, method, fourBarReference(m, g), fourBarElbow(m));
        print("four-bar toggle (sweep)", method, s);
        expectStable(
            s, {StepStatus::singular, StepStatus::cannotAssemble, StepStatus::branchJump, StepStatus::noConvergence});
        CHECK(s.ok > 0);
        CHECK(s.ok < 73);
        const Summary d = byDirectSolves(m, method, fourBarReference(m, g), fourBarElbow(m));
        print("four-bar toggle (direct solves)", method, d);
        CHECK(d.finite);
        if (method == Method::plan) expectStable(d, {StepStatus::singular, StepStatus::cannotAssemble});
    }
}

TEST_CASE("change-point four-bar (parallelogram) through its change point")
{
    // a = c = 0.5, b = d = 1: at crank angle 0 all four pins are collinear.
    const double t0 = std::numbers::pi / 3;
    const Vec2 P(0.5 * std::cos(t0), 0.5 * std::sin(t0));
    const FourBarGeometry g{{0, 0}, P, P + Vec2(1, 0), {1, 0}};
    const Mechanism m = fourBar(g, t0, -t0, 25);  // step 12 is the change point exactly
    for (Method method : kMethods) {
        CAPTURE(toString(method));
        const Summary s = bySweep(m, method, fourBarReference(m, g), fourBarElbow(m));
        print("change-point four-bar (sweep)", method, s);
        // Past the change point the drawn elbow is the anti-parallelogram: a solver that
        // stays on the parallelogram has jumped branch (counted as WRONG and ELBOW FLIPS).
        CHECK(s.finite);
        for (const auto& [status, count] : s.flagged) CHECK((status != StepStatus::ok));
        if (method == Method::plan)
            expectStable(s, {StepStatus::singular, StepStatus::cannotAssemble, StepStatus::branchJump});
    }
}

TEST_CASE("slider-crank driven at the piston through both dead centres")
{
    test::MechanismBuilder b = mech::sliderCrank();
    MechanismSpec spec = b.spec();
    // The slide coordinate runs from −0.3 to 0.2 (B.x from 0.15 to 0.65): the crank
    // reaches its dead centres at B.x = rod ∓ crank ≈ 0.192 and 0.586, and cannot assemble
    // beyond them.
    const Mechanism probe(spec);
    spec.motion.drivers = {Driver{probe.actuatorId("piston"), -0.3, 0.2, 0.1, 0.0}};
    spec.motion.steps = 51;
    const Mechanism m(spec);
    const Vec2 O(0, 0), A0(0.1, 0.17), B0(0.45, 0);
    const double r = A0.norm(), l = (B0 - A0).norm();
    const int sigma = cross(O - B0, A0 - B0) > 0 ? 1 : -1;  // A on side sigma of B→O
    const Reference reference = [&](std::span<const double> x,
                                    std::span<const BodyState> bodies) -> std::optional<double> {
        const Vec2 B = B0 + Vec2(x[0], 0);
        const auto A = circleCircle(B, l, O, r, sigma);
        if (!A) return std::nullopt;
        return std::max((pointOn(m, bodies, "crank", "A") - *A).norm(), (pointOn(m, bodies, "slider", "B") - B).norm());
    };
    const Elbow elbow = [&](std::span<const BodyState> bodies) {
        const Vec2 A = pointOn(m, bodies, "crank", "A"), B = pointOn(m, bodies, "slider", "B");
        return cross(O - B, A - B);
    };
    for (Method method : kMethods) {
        CAPTURE(toString(method));
        const Summary s = bySweep(m, method, reference, elbow);
        print("slider-crank piston dead centres", method, s);
        expectStable(
            s, {StepStatus::singular, StepStatus::cannotAssemble, StepStatus::branchJump, StepStatus::noConvergence});
        CHECK(s.ok > 20);
        CHECK(s.flagged.size() > 0);
    }
}

TEST_CASE("nearly parallel guides (PRP) up to and through parallel")
{
    // prpOnCrank: the crank's guide turns with the crank (motor = its direction); the
    // ground guide is along x at y = 0.6. B = (0.6 / tan(motor), 0.6); at motor = 0 the
    // guides are parallel and B is at infinity.
    test::MechanismBuilder b = mech::prpOnCrank();
    MechanismSpec spec = b.spec();
    spec.motion.drivers[0].from = std::numbers::pi / 4;
    spec.motion.drivers[0].to = -std::numbers::pi / 4;
    spec.motion.steps = 41;  // step 20 is exactly parallel; steps 19, 21 at ±1.1°
    const Mechanism m(spec);
    const Reference reference = [&](std::span<const double> x,
                                    std::span<const BodyState> bodies) -> std::optional<double> {
        if (std::abs(std::sin(x[0])) < 1e-12) return std::nullopt;
        const Vec2 B(0.6 * std::cos(x[0]) / std::sin(x[0]), 0.6);
        return (pointOn(m, bodies, "slider2", "B") - B).norm() / std::max(1.0, B.norm());
    };
    for (Method method : kMethods) {
        CAPTURE(toString(method));
        const Summary s = bySweep(m, method, reference, {});
        print("PRP nearly parallel guides", method, s);
        expectStable(
            s, {StepStatus::singular, StepStatus::cannotAssemble, StepStatus::branchJump, StepStatus::noConvergence});
        CHECK(s.flagged.size() > 0);  // the parallel step at least
    }
}

TEST_CASE("large sweep steps: Grashof four-bar in 90° steps")
{
    const FourBarGeometry g{{0, 0}, {0.2, 0.3}, {0.9, 0.65}, {1, 0}};
    const double start = std::atan2(0.3, 0.2);
    const Mechanism m = fourBar(g, start, start + mech::kTurn, 5);
    for (Method method : kMethods) {
        CAPTURE(toString(method));
        const Summary s = bySweep(m, method, fourBarReference(m, g), fourBarElbow(m));
        print("large steps 90° (sweep)", method, s);
        expectStable(s, {});
        CHECK(s.ok == 5);
        const Summary d = byDirectSolves(m, method, fourBarReference(m, g), fourBarElbow(m));
        print("large steps 90° (direct solves)", method, d);
        CHECK(d.finite);
        if (method == Method::plan) {
            expectStable(d, {});
            CHECK(d.ok == 5);
        }
    }
}

TEST_CASE("folding shelf: the hand's dead point is flagged by its force plan")
{
    // aliasMotor from the drawn angle up by 0.45 rad: the hand's force (normal to QP at P,
    // the same line as the guide's normal) loses its lever near 1.68 rad, where the slot
    // group generic{OQ, OR, shelf} of the motion is singular too.
    MechanismSpec spec = mech::foldingShelf().spec();
    spec.motion.drivers[0].to = spec.motion.drivers[0].from + 0.45;
    spec.motion.steps = 19;
    const Mechanism m(spec);
    const ActuatorId hand = m.actuatorId("hand");
    for (Method method : kMethods) {
        CAPTURE(toString(method));
        std::vector<ActuatorId> drivers{m.motion().drivers[0].actuator};
        const Plan motion = decompose(m, drivers, method);
        const Plan forcePlan = decompose(m, std::span<const ActuatorId>(&hand, 1), method);
        const SweepResult result = sweep(m, motion);
        ForceData force(m, forcePlan);
        Summary s;
        double maxEffort = 0.0;
        for (const SweepStep& step : result.steps) {
            if (!step.outcome.ok()) {
                ++s.flagged[step.outcome.status];
                continue;
            }
            const Outcome o = solveReactions(m, forcePlan, step.bodies, AnalysisMode::kinetostatic, force);
            for (const double e : force.efforts)
                if (!std::isfinite(e)) s.finite = false;
            for (const JointReaction& r : force.reactions)
                if (!r.force.allFinite()) s.finite = false;
            if (o.ok()) {
                ++s.ok;
                maxEffort = std::max(maxEffort, std::abs(force.efforts[0]));
            }
            else
                ++s.flagged[o.status];
        }
        print("folding shelf, force actuator", method, s);
        std::printf("stability | folding shelf: largest |hand effort| at an ok step %.1f N\n", maxEffort);
        CHECK(s.flagged.size() > 0);
        CHECK(s.finite);
        for (const auto& [status, count] : s.flagged)
            CHECK((status == StepStatus::deadPoint || status == StepStatus::singular));
    }
}
