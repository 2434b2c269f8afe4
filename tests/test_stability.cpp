// Stability suite (docs/benchmarks.md): sweeps that make methods fail, for each of the plan,
// numeric and global methods. For every case and method: the states are never NaN; every
// step is either correct (checked against a closed-form reference written here) or
// flagged with an expected status; the RRR elbow (sign of a cross product) never changes
// at an ok step (no silent branch jump). Each case prints a one-line outcome
// (ok / flagged steps by status / wrong steps) for the table in docs/benchmarks.md.
// The cannot-assemble case checks every step's status against the closed form's existence
// and every ok step's positions, velocities and accelerations; the folding-shelf case
// checks the force plan's reactions and effort against a closed-form equilibrium.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>

#include <fmt/format.h>

#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/load.hpp"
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
Mechanism fourBar(const FourBarGeometry& g, double from, double to, int steps, double acceleration = 0.0)
{
    test::MechanismBuilder b("four-bar");
    b.point("O", g.O.x(), g.O.y()).point("P", g.P.x(), g.P.y()).point("Q", g.Q.x(), g.Q.y());
    b.point("R", g.R.x(), g.R.y());
    b.ground({"O", "R"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O");
    b.drive("motor", from, to, steps, 1.0, acceleration);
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
        // Every method, at every ok step: the drawn elbow sign and the closed form on it.
        expectStable(s, {StepStatus::singular, StepStatus::cannotAssemble, StepStatus::branchJump});
        CHECK(s.ok >= 12);  // at least the steps up to the change point
        // Direct solves (no continuation): printed for the table; only the plan must keep
        // its elbow (the numeric solvers converge from the previous state, whichever branch).
        const Summary d = byDirectSolves(m, method, fourBarReference(m, g), fourBarElbow(m));
        print("change-point four-bar (direct)", method, d);
        CHECK(d.finite);
        if (method == Method::plan)
            expectStable(d, {StepStatus::singular, StepStatus::cannotAssemble, StepStatus::branchJump});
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

namespace {

/// Closed-form equilibrium of the folding shelf under the hand's force plan, written here
/// independently of the library. OQ and OR are massless two-force members: the reactions
/// on the shelf at Q and R lie along O→Q and O'→R. The alias linkage is massless and has no
/// actuator in this force plan, so it carries nothing through the guide (all its reactions
/// and the guide's are zero). The shelf's equilibrium — forces, and moments about Q — under
/// gravity, d'Alembert inertia (−m·a_G, −I·α) and the hand's force F·e at P (e = Q→P turned
/// +90°, the README's Conventions) gives the three unknowns λQ, λR and F.
struct ShelfEquilibrium {
    Vec2 atQ, atR;  ///< by OQ / OR on the shelf (= by ground on OQ / OR)
    double hand = 0.0;
};

ShelfEquilibrium shelfEquilibrium(const Mechanism& m, std::span<const BodyState> bodies)
{
    const LinkId shelf = m.linkId("shelf");
    const BodyState& body = bodies[shelf.index()];
    const MassProperties& mass = *m.link(shelf).mass;
    const Vec2 O = pointOn(m, bodies, "OQ", "O"), O2 = pointOn(m, bodies, "OR", "O'");
    const Vec2 Q = pointOn(m, bodies, "shelf", "Q"), R = pointOn(m, bodies, "shelf", "R");
    const Vec2 P = pointOn(m, bodies, "shelf", "P");
    const Vec2 localG = mass.com - m.link(shelf).origin;
    const Vec2 load = mass.mass * (m.gravity() - body.acceleration(localG));
    const double loadMoment = cross(body.position(localG) - Q, load) - mass.inertia * body.alpha;  // about Q
    const Vec2 uQ = (Q - O).normalized(), uR = (R - O2).normalized(), e = perp((P - Q).normalized());
    Eigen::Matrix3d A;
    A << uQ.x(), uR.x(), e.x(), uQ.y(), uR.y(), e.y(), 0.0, cross(R - Q, uR), cross(P - Q, e);
    const Eigen::Vector3d lambda = A.fullPivLu().solve(Eigen::Vector3d(-load.x(), -load.y(), -loadMoment));
    return {lambda[0] * uQ, lambda[1] * uR, lambda[2]};
}

/// Largest difference between the force plan's reactions and effort and the closed form,
/// relative to the largest force of the closed form (at least the shelf's weight).
double shelfReactionError(const Mechanism& m, std::span<const BodyState> bodies, const Reactions& force)
{
    const ShelfEquilibrium ref = shelfEquilibrium(m, bodies);
    const double weight = m.link(m.linkId("shelf")).mass->mass * m.gravity().norm();
    const double scale = std::max({weight, std::abs(ref.hand), ref.atQ.norm(), ref.atR.norm()});
    const auto reaction = [&](const char* joint) { return force.reactions[m.jointId(joint).index()]; };
    double error = std::abs(force.efforts[0] - ref.hand);
    error = std::max(error, (reaction("Q").force - ref.atQ).norm());
    error = std::max(error, (reaction("O").force - ref.atQ).norm());
    error = std::max(error, (reaction("R").force - ref.atR).norm());
    error = std::max(error, (reaction("O'").force - ref.atR).norm());
    for (const char* alias : {"Oa", "O'a", "Qa", "Ra", "guideP"})
        error = std::max({error, reaction(alias).force.norm(), std::abs(reaction(alias).normal)});
    return error / scale;
}

}  // namespace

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
        Reactions force;
        Summary s;
        double maxEffort = 0.0;
        for (const SweepStep& step : result.steps) {
            if (!step.outcome.ok()) {
                ++s.flagged[step.outcome.status];
                continue;
            }
            force = solveReactions(m, forcePlan, step.bodies, AnalysisMode::kinetostatic);
            const Outcome o = force.outcome;
            for (const double e : force.efforts)
                if (!std::isfinite(e)) s.finite = false;
            for (const JointReaction& r : force.reactions)
                if (!r.force.allFinite()) s.finite = false;
            if (o.ok()) {
                ++s.ok;
                maxEffort = std::max(maxEffort, std::abs(force.efforts[0]));
                const double error = shelfReactionError(m, step.bodies, force);
                s.maxError = std::max(s.maxError, error);
                if (error > 1e-7) ++s.wrong;
            }
            else
                ++s.flagged[o.status];
        }
        print("folding shelf, force actuator", method, s);
        std::printf("stability | folding shelf: largest |hand effort| at an ok step %.1f N\n", maxEffort);
        CHECK(s.flagged.size() > 0);
        CHECK(s.finite);
        CHECK(s.ok >= 11);
        CHECK(s.wrong == 0);  // reactions and effort at every ok step against shelfEquilibrium()
        for (const auto& [status, count] : s.flagged)
            CHECK((status == StepStatus::deadPoint || status == StepStatus::singular));
    }
}

namespace {

// --- a range where the mechanism cannot assemble -------------------------------------

/// One step of a motion, however it was solved.
struct StepRecord {
    double x = 0.0, xd = 0.0, xdd = 0.0;  ///< the (single) driver's coordinate and rates
    StepStatus status = StepStatus::ok;
    std::vector<BodyState> bodies;
};

std::vector<StepRecord> sweepRecords(const Mechanism& m, Method method)
{
    const ActuatorId driver = m.motion().drivers[0].actuator;
    const Plan plan = decompose(m, std::span<const ActuatorId>(&driver, 1), method);
    std::vector<StepRecord> records;
    for (const SweepStep& step : sweep(m, plan).steps)
        records.push_back(StepRecord{step.x[0], step.xd[0], step.xdd[0], step.outcome.status, step.bodies});
    return records;
}

/// solveKinematics step after step from the previous state (no continuation).
std::vector<StepRecord> directRecords(const Mechanism& m, Method method)
{
    const Driver& driver = m.motion().drivers[0];
    const Plan plan = decompose(m, std::span<const ActuatorId>(&driver.actuator, 1), method);
    Data data(m, plan);
    std::vector<StepRecord> records;
    for (int k = 0; k < m.motion().steps; ++k) {
        const double x = m.motion().coordinate(0, k);
        const Outcome o =
            solveKinematics(m, plan, data, std::span<const double>(&x, 1), std::span<const double>(&driver.speed, 1),
                            std::span<const double>(&driver.acceleration, 1));
        records.push_back(StepRecord{x, driver.speed, driver.acceleration, o.status, data.bodies});
    }
    return records;
}

/// Closed-form position, velocity and acceleration of one point.
struct PointMotion {
    Vec2 r, v, a;
};

/// The closed form of a point `point` on link `link` (by name) to compare the state with.
struct PointCheck {
    const char* link;
    const char* point;
    PointMotion motion;
};

struct KinematicErrors {
    double position = 0.0;      ///< largest |Δr| / L
    double velocity = 0.0;      ///< largest |Δv| / max(1, |v|)
    double acceleration = 0.0;  ///< largest |Δa| / max(1, |a|)
};

KinematicErrors compare(const Mechanism& m, std::span<const BodyState> bodies, std::span<const PointCheck> points)
{
    KinematicErrors e;
    for (const PointCheck& p : points) {
        const LinkId l = m.linkId(p.link);
        const Vec2 local = m.local(l, m.pointId(p.point));
        const BodyState& b = bodies[l.index()];
        e.position = std::max(e.position, (b.position(local) - p.motion.r).norm() / m.lengthScale());
        e.velocity = std::max(e.velocity, (b.velocity(local) - p.motion.v).norm() / std::max(1.0, p.motion.v.norm()));
        e.acceleration =
            std::max(e.acceleration, (b.acceleration(local) - p.motion.a).norm() / std::max(1.0, p.motion.a.norm()));
    }
    return e;
}

/// Solves [u; w]·z = (p, q) for z (rows u, w): the rate equations of a dyad's point.
Vec2 solveRows(const Vec2& u, const Vec2& w, double p, double q)
{
    const double det = cross(u, w);
    return Vec2(p * w.y() - q * u.y(), q * u.x() - p * w.x()) / det;
}

/// A crank of length `a` on O at angle x with rates xd, xdd: its end point.
PointMotion crankEnd(const Vec2& O, double a, double x, double xd, double xdd)
{
    const Vec2 u(std::cos(x), std::sin(x));
    return {O + a * u, a * xd * perp(u), a * xdd * perp(u) - a * xd * xd * u};
}

/// The mechanism of a "cannot assemble" range with its closed form (written here,
/// independently of the library): the points to compare at x (nullopt: no assembly), the
/// coordinates where the assembly ends (|x − boundary| is measured modulo 2π) and the
/// branch (elbow sign) of a state.
struct RangeCase {
    const char* name;
    Mechanism mechanism;
    /// sigma = +1: the drawn branch, −1: the other one.
    std::function<std::optional<std::vector<PointCheck>>(double x, double xd, double xdd, int sigma)> reference;
    std::vector<double> boundaries;
    std::function<double(const Mechanism&, std::span<const BodyState>)> branch;
};

/// Four-bar O (0, 0), R (1, 0), crank a = 0.5, coupler b = 0.8, rocker c = 0.6, drawn at
/// 60° with Q above P→R: |PR| exceeds b + c (the coupler and rocker cannot reach) for
/// cos(x) < (a² + d² − (b + c)²)/(2ad) = −0.71, x in (134.8°, 225.2°). A full turn from 60°
/// in 5° steps: steps 140°…220° (17) have no assembly; the nearest steps are 0.23° from a
/// boundary. Motor speed 1 rad/s, acceleration 0.5 rad/s².
RangeCase longCrankFourBar()
{
    const double a = 0.5, b = 0.8, c = 0.6, t0 = std::numbers::pi / 3;
    const Vec2 O(0, 0), R(1, 0), P = a * Vec2(std::cos(t0), std::sin(t0));
    const FourBarGeometry g{O, P, *circleCircle(P, b, R, c, 1), R};
    const double boundary = std::acos((a * a + 1.0 - (b + c) * (b + c)) / (2 * a));
    RangeCase kase{"long-crank four-bar", fourBar(g, t0, t0 + mech::kTurn, 73, 0.5), {}, {boundary, -boundary}, {}};
    kase.reference = [=](double x, double xd, double xdd, int sigma) -> std::optional<std::vector<PointCheck>> {
        const PointMotion p = crankEnd(O, a, x, xd, xdd);
        const auto q = circleCircle(p.r, b, R, c, sigma);
        if (!q) return std::nullopt;
        // (Q − P)·(Q̇ − Ṗ) = 0, (Q − R)·Q̇ = 0, and their time derivatives.
        const Vec2 u = *q - p.r, w = *q - R;
        const Vec2 qd = solveRows(u, w, u.dot(p.v), 0.0);
        const Vec2 qdd = solveRows(u, w, u.dot(p.a) - (qd - p.v).squaredNorm(), -qd.squaredNorm());
        const PointMotion Q{*q, qd, qdd}, fixedO{O, Vec2::Zero(), Vec2::Zero()}, fixedR{R, Vec2::Zero(), Vec2::Zero()};
        return std::vector<PointCheck>{{"crank", "O", fixedO}, {"crank", "P", p},  {"coupler", "P", p},
                                       {"coupler", "Q", Q},    {"rocker", "Q", Q}, {"rocker", "R", fixedR}};
    };
    kase.branch = [](const Mechanism& m, std::span<const BodyState> bodies) {
        return cross(pointOn(m, bodies, "rocker", "R") - pointOn(m, bodies, "crank", "P"),
                     pointOn(m, bodies, "coupler", "Q") - pointOn(m, bodies, "crank", "P"));
    };
    return kase;
}

/// Offset slider-crank: crank r = 0.3 on O (0, 0), rod l = 0.6, slider B on the guide
/// y = e = 0.5 (along x), drawn at 60° with B to the right of A. The rod cannot reach the
/// guide when e − r·sin(x) > l, x in (π + asin(1/3), 2π − asin(1/3)) = (199.5°, 340.5°).
/// The grid is chosen to land on both boundaries exactly (up to round-off): 28 steps up to
/// the entry, 28 across the range, 12 after the exit. Speed 1 rad/s, acceleration 0.5 rad/s².
RangeCase offsetSliderCrank()
{
    const double r = 0.3, l = 0.6, e = 0.5, t0 = std::numbers::pi / 3;
    const Vec2 O(0, 0), A = r * Vec2(std::cos(t0), std::sin(t0));
    const Vec2 B(A.x() + std::sqrt(l * l - (e - A.y()) * (e - A.y())), e);
    const double entry = std::numbers::pi + std::asin(1.0 / 3.0), exit = 2 * std::numbers::pi - std::asin(1.0 / 3.0);
    const double step = (exit - entry) / 28;
    test::MechanismBuilder builder("offset slider-crank");
    builder.point("O", O.x(), O.y()).point("A", A.x(), A.y()).point("B", B.x(), B.y()).ground({"O"});
    builder.link("crank", {"O", "A"}, 0.5).link("rod", {"A", "B"}, 1.0).link("slider", {"B"}, 2.0);
    builder.revolute("O", "ground", "crank").revolute("A", "crank", "rod").revolute("B", "rod", "slider");
    builder.prismatic("guide", "ground", "slider", "B", 1, 0);
    builder.angle("motor", "O").drive("motor", entry - 28 * step, exit + 12 * step, 69, 1.0, 0.5);
    RangeCase kase{"offset slider-crank", builder.build(), {}, {entry, exit}, {}};
    kase.reference = [=](double x, double xd, double xdd, int sigma) -> std::optional<std::vector<PointCheck>> {
        const PointMotion a = crankEnd(O, r, x, xd, xdd);
        const double h2 = l * l - (e - a.r.y()) * (e - a.r.y());
        if (h2 < 0.0) return std::nullopt;
        // B = (A.x + √h², e); (B − A)·(Ḃ − Ȧ) = 0 with Ḃ along x, and its time derivative.
        const Vec2 b(a.r.x() + sigma * std::sqrt(h2), e), d = b - a.r;
        const Vec2 bd(d.dot(a.v) / d.x(), 0.0);
        const Vec2 bdd((d.dot(a.a) - (bd - a.v).squaredNorm()) / d.x(), 0.0);
        const PointMotion Bm{b, bd, bdd}, fixedO{O, Vec2::Zero(), Vec2::Zero()};
        return std::vector<PointCheck>{
            {"crank", "O", fixedO}, {"crank", "A", a}, {"rod", "A", a}, {"rod", "B", Bm}, {"slider", "B", Bm}};
    };
    kase.branch = [](const Mechanism& m, std::span<const BodyState> bodies) {
        return pointOn(m, bodies, "slider", "B").x() - pointOn(m, bodies, "crank", "A").x();
    };
    return kase;
}

/// Steps this close to a boundary of the range (in the driver coordinate) are tolerance
/// cases: the exact configuration is a limit position (double root), which round-off puts
/// on either side; any of ok (positions within 1e-6·L, ≈ √eps), singular, cannot-assemble
/// or no-convergence is accepted, and velocities are not compared (they are unbounded).
constexpr double kBoundaryWidth = 1e-6;

struct RangeSummary {
    Summary summary;
    int misflagged = 0;     ///< steps flagged although assembled, or ok/other status where no assembly exists
    int boundarySteps = 0;  ///< tolerance cases
    std::string boundaryOutcomes;
    int expectedCannotAssemble = 0;
    std::optional<bool> reentryOnDrawnBranch;  ///< first ok step after the range
    KinematicErrors largest;
};

RangeSummary checkRange(const RangeCase& kase, std::span<const StepRecord> records)
{
    const Mechanism& m = kase.mechanism;
    const double drawnBranch =
        kase.branch(m, Data(m, decompose(m, std::vector{m.motion().drivers[0].actuator})).bodies);
    RangeSummary out;
    Summary& s = out.summary;
    bool inRange = false, afterRange = false;
    for (const StepRecord& step : records) {
        if (!finiteBodies(step.bodies)) s.finite = false;
        double distance = 1e300;
        for (double boundary : kase.boundaries)
            distance = std::min(distance, std::abs(std::remainder(step.x - boundary, mech::kTurn)));
        const auto points = kase.reference(step.x, step.xd, step.xdd, 1);
        if (step.status == StepStatus::ok)
            ++s.ok;
        else
            ++s.flagged[step.status];
        if (distance < kBoundaryWidth) {
            ++out.boundarySteps;
            out.boundaryOutcomes += (out.boundaryOutcomes.empty() ? "" : "/") + std::string(toString(step.status));
            if (step.status == StepStatus::ok && (!points || compare(m, step.bodies, *points).position > 1e-6))
                ++s.wrong;
            if (step.status == StepStatus::branchJump) ++out.misflagged;
            inRange = true;
            continue;
        }
        if (!points) {
            ++out.expectedCannotAssemble;
            if (step.status != StepStatus::cannotAssemble) ++out.misflagged;
            if (step.status == StepStatus::ok) ++s.wrong;
            inRange = true;
            continue;
        }
        if (inRange) afterRange = true;
        if (step.status != StepStatus::ok) {
            ++out.misflagged;
            continue;
        }
        const bool onDrawnBranch = kase.branch(m, step.bodies) * drawnBranch > 0.0;
        if (afterRange && !out.reentryOnDrawnBranch) out.reentryOnDrawnBranch = onDrawnBranch;
        if (!onDrawnBranch) ++s.elbowFlips;
        // An ok step is compared with the closed form on its own branch: a step on the other
        // branch is a branch jump (counted above), and wrong only if it is not that assembly.
        const KinematicErrors e =
            compare(m, step.bodies, onDrawnBranch ? *points : *kase.reference(step.x, step.xd, step.xdd, -1));
        out.largest.position = std::max(out.largest.position, e.position);
        out.largest.velocity = std::max(out.largest.velocity, e.velocity);
        out.largest.acceleration = std::max(out.largest.acceleration, e.acceleration);
        s.maxError = out.largest.position * m.lengthScale();
        if (e.position > 1e-7 || e.velocity > 1e-6 || e.acceleration > 1e-5) ++s.wrong;
    }
    return out;
}

void printRange(const char* kase, const char* how, Method method, const RangeSummary& r)
{
    std::printf(
        "stability | %-22s %-7s | %-7s | %s; %d misflagged; %d of %d no-assembly steps flagged; boundary "
        "steps: %s; re-entry on the %s branch (max errors r %.1e, v %.1e, a %.1e)\n",
        kase, how, std::string(toString(method)).c_str(), r.summary.text().c_str(), r.misflagged,
        r.summary.flagged.count(StepStatus::cannotAssemble) ? r.summary.flagged.at(StepStatus::cannotAssemble) : 0,
        r.expectedCannotAssemble, r.boundaryOutcomes.empty() ? "none" : r.boundaryOutcomes.c_str(),
        !r.reentryOnDrawnBranch   ? "(no re-entry)"
        : *r.reentryOnDrawnBranch ? "drawn"
                                  : "OTHER",
        r.largest.position, r.largest.velocity, r.largest.acceleration);
}

}  // namespace

TEST_CASE("a range where the mechanism cannot assemble: exactly those steps flagged, back on the drawn branch")
{
    const RangeCase cases[] = {longCrankFourBar(), offsetSliderCrank()};
    for (const RangeCase& kase : cases) {
        const std::string name = kase.name;
        CAPTURE(name);
        for (Method method : kMethods) {
            CAPTURE(toString(method));
            const RangeSummary s = checkRange(kase, sweepRecords(kase.mechanism, method));
            printRange(kase.name, "sweep", method, s);
            CHECK(s.summary.finite);
            CHECK(s.summary.wrong == 0);
            CHECK(s.misflagged == 0);
            CHECK(s.summary.elbowFlips == 0);
            CHECK(s.expectedCannotAssemble > 10);
            REQUIRE(s.reentryOnDrawnBranch.has_value());
            CHECK(*s.reentryOnDrawnBranch);
            const RangeSummary d = checkRange(kase, directRecords(kase.mechanism, method));
            printRange(kase.name, "direct", method, d);
            CHECK(d.summary.finite);
            CHECK(d.summary.wrong == 0);
            CHECK(d.misflagged == 0);
            REQUIRE(d.reentryOnDrawnBranch.has_value());
            if (method == Method::plan) {
                CHECK(d.summary.elbowFlips == 0);
                CHECK(*d.reentryOnDrawnBranch);
            }
            else {
                // Direct solves have no branch tracking: after a cannot-assemble step the
                // numeric solvers start from the failed iterate, and on the slider-crank they
                // come back on the other branch with status ok (reported, not required:
                // docs/benchmarks.md, "Stability suite").
                WARN(d.summary.elbowFlips == 0);
            }
        }
    }
}

namespace {

// --- an independent reference: the drawn assembly continued in fine steps -------------

/// A mechanism driven by one crank angle θ (the motor's coordinate), with its loop
/// equations written here: F(q, θ) = 0 for the unknowns q, and the global positions of the
/// compared points (link, point) as functions of q and θ.
struct LoopModel {
    std::string name;
    Mechanism mechanism;
    std::function<Eigen::VectorXd(const Eigen::VectorXd& q, double theta)> residual;
    std::function<std::vector<Vec2>(const Eigen::VectorXd& q, double theta)> points;
    std::vector<std::pair<const char*, const char*>> compared;  ///< (link, point) in the model
    Eigen::VectorXd drawn;                                      ///< q as drawn
    double drawnAngle = 0.0;                                    ///< θ as drawn
    /// For a mechanism of dyads only: the compared points of the assembly with the drawn
    /// sign of each dyad's transmission (its σ) at θ, nullopt where it does not assemble.
    /// Past a gap, where the drawn assembly cannot be continued to θ either way, the sweep
    /// re-enters on that signature (a dyad has two assemblies, of opposite sign).
    std::function<std::optional<std::vector<Vec2>>(double theta)> signature;
};

Vec2 unit(double angle) { return {std::cos(angle), std::sin(angle)}; }
double angleOf(const Vec2& v) { return std::atan2(v.y(), v.x()); }

/// ∂F/∂q at (q, θ) by central differences.
Eigen::MatrixXd loopJacobian(const LoopModel& model, const Eigen::VectorXd& q, double theta)
{
    Eigen::MatrixXd jacobian(model.residual(q, theta).size(), q.size());
    for (Eigen::Index k = 0; k < q.size(); ++k) {
        Eigen::VectorXd plus = q, minus = q;
        plus[k] += 1e-7;
        minus[k] -= 1e-7;
        jacobian.col(k) = (model.residual(plus, theta) - model.residual(minus, theta)) / 2e-7;
    }
    return jacobian;
}

/// Newton on F(·, θ) from q (least-squares steps, so that a singular point is approached
/// too); nullopt unless ‖F‖ ≤ 1e-12.
std::optional<Eigen::VectorXd> newton(const LoopModel& model, Eigen::VectorXd q, double theta)
{
    for (int iteration = 0; iteration < 60; ++iteration) {
        const Eigen::VectorXd f = model.residual(q, theta);
        if (!f.allFinite() || !q.allFinite()) return std::nullopt;
        if (f.norm() <= 1e-12) return q;
        q -= loopJacobian(model, q, theta).completeOrthogonalDecomposition().solve(f);
    }
    return std::nullopt;
}

/// The tangent dq/dθ = −(∂F/∂q)⁻¹ ∂F/∂θ (least squares).
Eigen::VectorXd tangent(const LoopModel& model, const Eigen::VectorXd& q, double theta)
{
    const Eigen::VectorXd dtheta = (model.residual(q, theta + 1e-7) - model.residual(q, theta - 1e-7)) / 2e-7;
    return -loopJacobian(model, q, theta).completeOrthogonalDecomposition().solve(dtheta);
}

/// The drawn assembly continued from the drawing in direction `direction` (±1) over at
/// most `span` [rad], in sub-steps of at most 0.25° (a tangent predictor, halved when the
/// corrector moves more than a tenth of the predicted step: no jump to another assembly),
/// until it locks up. Returns q at every angle of `stops` it reaches (angles unwrapped).
std::map<double, Eigen::VectorXd> fineContinuation(const LoopModel& model, int direction, double span,
                                                   std::vector<double> stops)
{
    std::sort(stops.begin(), stops.end(), [&](double a, double b) { return direction * a < direction * b; });
    const double fine = 0.25 * std::numbers::pi / 180.0;
    const double end = model.drawnAngle + direction * span;
    std::map<double, Eigen::VectorXd> reached;
    double theta = model.drawnAngle;
    Eigen::VectorXd q = model.drawn;
    // The first grid point is off the drawn angle by an odd fraction: no grid point falls
    // exactly on a change point drawn at a round angle.
    double grid = theta + direction * 0.1234567 * fine;
    double step = fine;
    std::size_t next = 0;
    while (next < stops.size() && direction * (stops[next] - theta) <= 0.0) {
        if (stops[next] == theta) reached[stops[next]] = q;
        ++next;
    }
    while (direction * (end - theta) > 0.0) {
        double goal = grid;
        if (next < stops.size() && direction * (stops[next] - goal) < 0.0) goal = stops[next];
        if (direction * (goal - end) > 0.0) goal = end;
        if (std::abs(goal - theta) > step) goal = theta + direction * step;
        const Eigen::VectorXd predicted = q + tangent(model, q, theta) * (goal - theta);
        const std::optional<Eigen::VectorXd> solved = newton(model, predicted, goal);
        const double predictedStep = (predicted - q).norm();
        if (!solved || (*solved - predicted).norm() > 0.1 * predictedStep + 1e-9) {
            step = 0.5 * std::abs(goal - theta);
            if (step < 1e-9) break;  // a lock-up (or a toggle): the drawn assembly ends here
            continue;
        }
        q = *solved;
        theta = goal;
        step = std::min(fine, 2.0 * step);
        if (theta == grid) grid += direction * fine;
        while (next < stops.size() && stops[next] == theta) reached[stops[next++]] = q;
    }
    return reached;
}

/// The configurations that continue the drawn assembly to crank angle x: the fine
/// continuation up and down from the drawing, over two turns each way, at every whole-turn
/// equivalent of x. Empty if the drawn assembly cannot be continued to x either way.
struct ReferenceSet {
    std::map<double, std::vector<std::vector<Vec2>>> atAngle;  ///< by the step's x

    ReferenceSet(const LoopModel& model, const std::vector<double>& angles)
    {
        std::vector<double> up, down;
        for (double x : angles)
            for (int turn = -3; turn <= 3; ++turn) {
                const double lifted = x + turn * mech::kTurn;
                if (lifted >= model.drawnAngle && lifted <= model.drawnAngle + 2 * mech::kTurn) up.push_back(lifted);
                if (lifted <= model.drawnAngle && lifted >= model.drawnAngle - 2 * mech::kTurn) down.push_back(lifted);
            }
        for (int direction : {1, -1})
            for (const auto& [lifted, q] :
                 fineContinuation(model, direction, 2 * mech::kTurn, direction > 0 ? up : down))
                for (double x : angles)
                    if (std::abs(std::remainder(lifted - x, mech::kTurn)) < 1e-12)
                        atAngle[x].push_back(model.points(q, lifted));
    }
};

/// An ok step that is none of the configurations the drawn assembly continues to (nor,
/// where it continues to none and every group is a dyad identified by its sign, the
/// assembly with the drawn signature): a silent jump. Returns the distance to the nearest
/// reference (∞ if there is none).
double jumpDistance(const LoopModel& model, const ReferenceSet& references, double x, std::span<const BodyState> bodies,
                    bool signatureIdentifies)
{
    double nearest = std::numeric_limits<double>::infinity();
    const auto found = references.atAngle.find(x);
    std::vector<std::vector<Vec2>> candidates;
    if (found != references.atAngle.end())
        candidates = found->second;
    else if (signatureIdentifies && model.signature)
        if (const auto signed_ = model.signature(x)) candidates.push_back(*signed_);
    for (const std::vector<Vec2>& reference : candidates) {
        double worst = 0.0;
        for (std::size_t k = 0; k < model.compared.size(); ++k)
            worst = std::max(
                worst,
                (pointOn(model.mechanism, bodies, model.compared[k].first, model.compared[k].second) - reference[k])
                    .norm());
        nearest = std::min(nearest, worst);
    }
    return nearest;
}

/// A four-bar O (0, 0), R (1, 0), crank O→P, coupler P→Q, rocker R→Q; q = (coupler angle,
/// rocker angle).
/// `mechanism` is the four-bar with its motion (points O, P, Q, R; links crank, coupler, rocker).
LoopModel fourBarModel(const std::string& name, const Vec2& P, const Vec2& Q, Mechanism mechanism)
{
    const double a = P.norm(), b = (Q - P).norm(), c = (Q - Vec2(1, 0)).norm();
    LoopModel model{
        name, std::move(mechanism), {}, {}, {}, Eigen::Vector2d(angleOf(Q - P), angleOf(Q - Vec2(1, 0))), angleOf(P),
        {}};
    model.residual = [a, b, c](const Eigen::VectorXd& q, double theta) {
        const Vec2 f = a * unit(theta) + b * unit(q[0]) - Vec2(1, 0) - c * unit(q[1]);
        return Eigen::VectorXd(Eigen::Vector2d(f.x(), f.y()));
    };
    model.points = [a, b](const Eigen::VectorXd& q, double theta) {
        return std::vector<Vec2>{a * unit(theta), a * unit(theta) + b * unit(q[0])};
    };
    model.compared = {{"crank", "P"}, {"coupler", "Q"}};
    const Vec2 R(1, 0);
    const int sigma = cross(R - P, Q - P) > 0.0 ? 1 : -1;
    model.signature = [a, b, c, R, sigma](double theta) -> std::optional<std::vector<Vec2>> {
        const Vec2 p = a * unit(theta);
        const auto q = circleCircle(p, b, R, c, sigma);
        if (!q) return std::nullopt;
        return std::vector<Vec2>{p, *q};
    };
    return model;
}

LoopModel fourBarModel(const std::string& name, const Vec2& P, const Vec2& Q, double from, double to, int steps)
{
    return fourBarModel(name, P, Q, mech::fourBarThrough(name, P, Q).drive("motor", from, to, steps, 1.0).build());
}

/// An offset slider-crank: crank O (0, 0) → A (length r), rod A → B (length l), B on the
/// guide y = e along x; q = (rod angle, B.x).
LoopModel sliderCrankModel(double r, double l, double e, double drawn, int sigma, double from, double to, int steps)
{
    const Vec2 A = r * unit(drawn);
    const double along = std::sqrt(l * l - (e - A.y()) * (e - A.y()));
    const Vec2 B(A.x() + sigma * along, e);
    test::MechanismBuilder builder("slider-crank");
    builder.point("O", 0, 0).point("A", A.x(), A.y()).point("B", B.x(), B.y()).ground({"O"});
    builder.link("crank", {"O", "A"}, 0.5).link("rod", {"A", "B"}, 1.0).link("slider", {"B"}, 2.0);
    builder.revolute("O", "ground", "crank").revolute("A", "crank", "rod").revolute("B", "rod", "slider");
    builder.prismatic("guide", "ground", "slider", "B", 1, 0);
    builder.angle("motor", "O").drive("motor", from, to, steps, 1.0);
    LoopModel model{"slider-crank", builder.build(), {}, {}, {}, Eigen::Vector2d(angleOf(B - A), B.x()), drawn, {}};
    model.residual = [r, l, e](const Eigen::VectorXd& q, double theta) {
        const Vec2 f = r * unit(theta) + l * unit(q[0]) - Vec2(q[1], e);
        return Eigen::VectorXd(Eigen::Vector2d(f.x(), f.y()));
    };
    model.points = [r, e](const Eigen::VectorXd& q, double theta) {
        return std::vector<Vec2>{r * unit(theta), Vec2(q[1], e)};
    };
    model.compared = {{"crank", "A"}, {"rod", "B"}};
    model.signature = [r, l, e, sigma](double theta) -> std::optional<std::vector<Vec2>> {
        const Vec2 a = r * unit(theta);
        const double h2 = l * l - (e - a.y()) * (e - a.y());
        if (h2 < 0.0) return std::nullopt;
        return std::vector<Vec2>{a, Vec2(a.x() + sigma * std::sqrt(h2), e)};
    };
    return model;
}

/// samples/triad.yaml (mech::triadMechanism()): crank O→A3, binaries l1 A1→B1, l2 A2→B2,
/// l3 A3→B3, the ternary {B1, B2, B3}; q = (l1, l2, l3 angles, ternary turn).
LoopModel triadModel(double from, double to, int steps)
{
    MechanismSpec spec = mech::triadMechanism().spec();
    spec.motion.drivers[0].from = from;
    spec.motion.drivers[0].to = to;
    spec.motion.steps = steps;
    const Vec2 O(1.55, 0.6), A3(0.25, 1.25), A1(0.45, 0.95), A2(1.95, 0.2), B1(1.75, 1.0), B2(0.85, 1.7),
        B3(1.55, 0.15);
    const double crank = (A3 - O).norm(), l1 = (B1 - A1).norm(), l2 = (B2 - A2).norm(), l3 = (B3 - A3).norm();
    const Vec2 side2 = B2 - B1, side3 = B3 - B1;
    Eigen::VectorXd drawn(4);
    drawn << angleOf(B1 - A1), angleOf(B2 - A2), angleOf(B3 - A3), 0.0;
    LoopModel model{"triad", Mechanism(spec), {}, {}, {}, drawn, angleOf(A3 - O), {}};
    const auto pins = [=](const Eigen::VectorXd& q, double theta) {
        const Vec2 a3 = O + crank * unit(theta);
        return std::array<Vec2, 4>{a3, A1 + l1 * unit(q[0]), A2 + l2 * unit(q[1]), a3 + l3 * unit(q[2])};
    };
    model.residual = [=](const Eigen::VectorXd& q, double theta) {
        const auto p = pins(q, theta);
        const Vec2 f2 = p[2] - p[1] - rotate(side2, std::cos(q[3]), std::sin(q[3]));
        const Vec2 f3 = p[3] - p[1] - rotate(side3, std::cos(q[3]), std::sin(q[3]));
        return Eigen::VectorXd(Eigen::Vector4d(f2.x(), f2.y(), f3.x(), f3.y()));
    };
    model.points = [=](const Eigen::VectorXd& q, double theta) {
        const auto p = pins(q, theta);
        return std::vector<Vec2>{p[0], p[1], p[2], p[3]};
    };
    model.compared = {{"crank", "A3"}, {"l1", "B1"}, {"l2", "B2"}, {"l3", "B3"}};
    return model;
}

/// The issue's parallelogram (crank = rocker = 0.4, coupler = ground = 1) drawn at 60°.
const char* const kParallelogram = R"(
name: parallelogram
gravity: [0.0, -9.81]
points: {O: [0, 0], P: [0.2, 0.34641016151377546], Q: [1.2, 0.34641016151377546], R: [1.0, 0], A: [0.5, -0.3]}
links:
  ground: {points: [O, R, A]}
  crank: {points: [O, P], mass: 1.0}
  coupler: {points: [P, Q], mass: 2.0}
  rocker: {points: [R, Q], mass: 1.5}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  motor: {type: angle, joint: O}
  cyl: {type: distance, points: [A, Q], links: [ground, rocker]}
)";

struct JumpCount {
    int ok = 0, flagged = 0, jumps = 0;
    std::string text;  ///< statuses in order, e.g. "ok ok singular"
};

/// Sweeps the model's motion by `method` and checks every ok step against the reference.
JumpCount sweepAgainstReference(const LoopModel& model, Method method, const ReferenceSet& references)
{
    const Mechanism& m = model.mechanism;
    const ActuatorId motor = m.actuatorId("motor");
    const SweepResult result = sweep(m, decompose(m, std::span<const ActuatorId>(&motor, 1), method));
    JumpCount count;
    for (const SweepStep& step : result.steps) {
        count.text += (count.text.empty() ? "" : " ") + std::string(toString(step.outcome.status));
        if (!step.outcome.ok()) {
            ++count.flagged;
            continue;
        }
        ++count.ok;
        // The plan and numeric methods solve a four-bar or slider-crank as a crank and one
        // dyad, whose sign identifies its assembly; the global method's one group is not.
        const double d = jumpDistance(model, references, step.x[0], step.bodies, method != Method::global);
        if (d > 1e-6 * m.lengthScale()) {
            ++count.jumps;
            MESSAGE(model.name, " (", toString(method), "): silent jump at ", step.x[0] * 180 / std::numbers::pi, "°, ",
                    d, " from the nearest continuation of the drawn assembly");
        }
    }
    return count;
}

void printJumps(const char* kase, Method method, const JumpCount& count)
{
    std::printf("stability | %-34s | %-7s | %s; %d silent jumps\n", kase, std::string(toString(method)).c_str(),
                count.text.c_str(), count.jumps);
}

std::vector<double> stepAngles(const Mechanism& m)
{
    std::vector<double> angles;
    for (int k = 0; k < m.motion().steps; ++k) angles.push_back(m.motion().coordinate(0, k));
    return angles;
}

/// The parallelogram's loop model with the motion of `motion` (a YAML flow map).
LoopModel parallelogramModel(const std::string& motion)
{
    const Vec2 P(0.2, 0.34641016151377546), Q(1.2, 0.34641016151377546);
    return fourBarModel("parallelogram", P, Q,
                        loadMechanismFromString(std::string(kParallelogram) + "motion: " + motion + "\n"));
}

}  // namespace

TEST_CASE("the parallelogram past its change point: flagged by every method, wherever the sub-steps land")
{
    // Drawn at 60°, driven to 241°: the path crosses the collinear change point at 180°.
    // Continued analytically, the drawn parallelogram stays a parallelogram (its
    // transmission sign flips); a closed form that keeps σ would be on the
    // antiparallelogram. Both continue the drawn assembly: the step is flagged singular.
    for (Method method : kMethods) {
        CAPTURE(toString(method));
        const LoopModel model = parallelogramModel("{by: motor, from: 241 deg, steps: 1}");
        const ReferenceSet references(model, stepAngles(model.mechanism));
        const JumpCount count = sweepAgainstReference(model, method, references);
        printJumps("parallelogram 60° → 241°, one step", method, count);
        CHECK(count.text == "singular");
        // The same sweep whichever way the last bit of `to` rounds: a sub-step lands within
        // 1e-5 of the change point (discriminant within ε) with one and past it with the other.
        std::string statuses;
        for (const char* to : {"4.1887902047863905", "4.188790204786391"}) {
            const LoopModel swept =
                parallelogramModel(std::string("{by: motor, from: 60 deg, to: ") + to + ", steps: 2}");
            const JumpCount c = sweepAgainstReference(swept, method, ReferenceSet(swept, stepAngles(swept.mechanism)));
            printJumps((std::string("parallelogram 60° → 240°, to: ") + to).c_str(), method, c);
            CHECK(c.jumps == 0);
            if (statuses.empty()) statuses = c.text;
            CHECK(c.text == statuses);
            CHECK(c.text == "ok singular");
        }
    }
}

TEST_CASE("the triad past its lock-up: the drawn assembly the other way round, never another assembly")
{
    // samples/triad.yaml: going down from the drawing (153°) the drawn assembly locks up at
    // about 40.5°; going up, −25° (= 335°) is reached freely (l1 at 48.1°). Another of the
    // triad's assemblies with the drawn sign of det(J_kk) has l1 at −53.9°.
    const double drawn = std::atan2(0.65, -1.3), deg = std::numbers::pi / 180.0;
    for (Method method : kMethods) {
        CAPTURE(toString(method));
        const LoopModel start = triadModel(-25 * deg, -25 * deg, 1);
        const ReferenceSet references(start, stepAngles(start.mechanism));
        const JumpCount count = sweepAgainstReference(start, method, references);
        printJumps("triad 153° → −25° (one step)", method, count);
        CHECK(count.jumps == 0);
        CHECK(count.text == "ok");
        const ActuatorId motor = start.mechanism.actuatorId("motor");
        const SweepResult result =
            sweep(start.mechanism, decompose(start.mechanism, std::span<const ActuatorId>(&motor, 1), method));
        const Vec2 l1 = pointOn(start.mechanism, result.steps[0].bodies, "l1", "B1") -
                        pointOn(start.mechanism, result.steps[0].bodies, "l1", "A1");
        CHECK(angleOf(l1) / deg == doctest::Approx(48.1).epsilon(0.002));
        // After a lock-up inside the motion (153° → 0° in 4 steps): no step on another assembly.
        const LoopModel down = triadModel(drawn, 0.0, 4);
        const JumpCount d = sweepAgainstReference(down, method, ReferenceSet(down, stepAngles(down.mechanism)));
        printJumps("triad 153° → 0° (4 steps)", method, d);
        CHECK(d.jumps == 0);
        CHECK(d.ok >= 3);
    }
}

TEST_CASE("randomized coarse sweeps: every ok step is the drawn assembly continued (zero silent jumps)")
{
    // Coarse sweeps (3–7 steps over a full turn, from a random start) of random Grashof and
    // non-Grashof four-bars, offset slider-cranks, parallelograms and the triad; each ok
    // step of each method is compared with the fine continuation of the drawn assembly
    // computed here (fineContinuation: this file's own Newton on the loop equations).
    std::mt19937 random(20);
    const auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(random); };
    std::vector<LoopModel> models;
    const auto motion = [&](double drawn, auto make) {
        const int steps = std::uniform_int_distribution<int>(3, 7)(random);
        const double from = drawn + uniform(-0.95, 0.95) * std::numbers::pi;
        const double to = from + (uniform(0, 1) < 0.5 ? -1.0 : 1.0) * mech::kTurn;
        models.push_back(make(from, to, steps));
    };
    for (int grashof = 0; grashof < 2; ++grashof) {
        for (int made = 0; made < 12;) {
            const double a = uniform(0.2, 1.6), b = uniform(0.2, 1.6), c = uniform(0.2, 1.6);
            std::array<double, 4> sorted{a, b, c, 1.0};
            std::sort(sorted.begin(), sorted.end());
            const double margin = sorted[0] + sorted[3] - sorted[1] - sorted[2];
            if (grashof ? margin > -0.05 : margin < 0.05) continue;
            const double theta = uniform(0, mech::kTurn);
            const Vec2 P = a * unit(theta);
            const double reach = (P - Vec2(1, 0)).norm();
            if (reach > b + c - 0.05 || reach < std::abs(b - c) + 0.05) continue;
            const Vec2 Q = mech::circleIntersection(P, b, Vec2(1, 0), c, uniform(0, 1) < 0.5 ? 1 : -1);
            const std::string name =
                fmt::format("{} four-bar a {:.3f} b {:.3f} c {:.3f}", grashof ? "Grashof" : "non-Grashof", a, b, c);
            motion(theta, [&](double from, double to, int steps) { return fourBarModel(name, P, Q, from, to, steps); });
            ++made;
        }
    }
    for (int made = 0; made < 8;) {
        const double r = uniform(0.1, 0.5), l = uniform(0.3, 1.2), e = uniform(-0.4, 0.4),
                     theta = uniform(0, mech::kTurn);
        if (std::abs(e - r * std::sin(theta)) > l - 0.05) continue;
        const int sigma = uniform(0, 1) < 0.5 ? 1 : -1;
        motion(theta, [&](double from, double to, int steps) {
            return sliderCrankModel(r, l, e, theta, sigma, from, to, steps);
        });
        ++made;
    }
    for (int made = 0; made < 4; ++made) {
        const double a = uniform(0.2, 0.8), theta = uniform(0.2, std::numbers::pi - 0.2) * (made % 2 ? -1.0 : 1.0);
        const Vec2 P = a * unit(theta);
        motion(theta, [&](double from, double to, int steps) {
            return fourBarModel("parallelogram", P, P + Vec2(1, 0), from, to, steps);
        });
    }
    const double triadDrawn = std::atan2(0.65, -1.3);
    for (int made = 0; made < 6; ++made) motion(triadDrawn, triadModel);

    std::map<Method, JumpCount> total;
    for (const LoopModel& model : models) {
        CAPTURE(model.name);
        const ReferenceSet references(model, stepAngles(model.mechanism));
        for (Method method : kMethods) {
            CAPTURE(toString(method));
            const JumpCount count = sweepAgainstReference(model, method, references);
            total[method].ok += count.ok;
            total[method].flagged += count.flagged;
            total[method].jumps += count.jumps;
        }
    }
    for (Method method : kMethods) {
        const JumpCount& t = total[method];
        std::printf("stability | %-34s | %-7s | %d ok, %d flagged, %d silent jumps (%zu sweeps)\n",
                    "randomized coarse sweeps", std::string(toString(method)).c_str(), t.ok, t.flagged, t.jumps,
                    models.size());
        CHECK(t.jumps == 0);
        CHECK(t.ok > t.flagged);  // not vacuous: most steps are solved
    }
}
