// All assemblies of a class-III triad (assembly.hpp): every one closes the constraints,
// the count agrees with an independent dense scan in another parameterisation and with
// Newton from random starts, the drawn assembly is picked out of the several (also when
// the motion starts far from the drawn crank angle), and an unassemblable input gives
// cannot-assemble without NaN.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "dyad/assur/assembly.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/sweep.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;
namespace mech = dyad::test::mechanisms;

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Setup {
    Mechanism mechanism;
    Plan plan;
    Data data;
    std::size_t triad = 1;  ///< index of the triad group

    explicit Setup(const Mechanism& m)
        : mechanism(m),
          plan(decompose(mechanism, std::vector<ActuatorId>{mechanism.actuatorId("motor")})),
          data(mechanism, plan)
    {
        REQUIRE(plan.groups.size() == 2);
        REQUIRE((plan.groups[triad].kind == GroupKind::triad));
    }
    [[nodiscard]] const Group& group() const { return plan.groups[triad]; }
    [[nodiscard]] double drawn() const { return drawnCoordinate(mechanism, mechanism.actuatorId("motor")); }
    /// The crank at coordinate x (frame origin O, its first point), every other body as in `from`.
    [[nodiscard]] std::vector<BodyState> crankAt(double x, std::vector<BodyState> from) const
    {
        BodyState& crank = from[mechanism.linkId("crank").index()];
        crank.setAngle(x - drawn());
        return from;
    }
};

/// The largest residual of every joint row of the mechanism in `bodies`.
double jointResidual(const Mechanism& m, std::span<const BodyState> bodies)
{
    double largest = 0.0;
    for (const Row& row : constraintRows(m, {}))
        largest = std::max(largest, std::abs(evaluateRow(m, row, bodies, 0.0).residual));
    return largest;
}

/// Independent count of the triad's assemblies: θ1 on a dense grid, the ternary's angle ψ
/// from the law of cosines at B2 (both signs of the acos), the residual |B3 − A3| − L3;
/// sign changes along each branch plus, at every edge of a θ1 interval where ψ exists,
/// a sign change between the two branches (the branches join there).
int denseScanCount(const Mechanism& m, const Group& g, std::span<const BodyState> bodies, int samples)
{
    Vec2 a[3], t[3];
    double length[3];
    for (std::size_t k = 0; k < 3; ++k) {
        const Joint& internal = m.joint(g.internalJoints[k]);
        const Joint& external = m.joint(g.externalJoints[k]);
        const LinkId binary = g.links[k + 1];
        const LinkId known = external.links[0] == binary ? external.links[1] : external.links[0];
        a[k] = bodies[known.index()].position(m.local(known, external.at));
        t[k] = m.point(internal.at).position;  // drawn positions: any frame of the ternary will do
        length[k] = (m.point(internal.at).position - m.point(external.at).position).norm();
    }
    const Vec2 u = t[1] - t[0], v = t[2] - t[0];
    // g±(θ1), or NaN where ψ does not exist.
    const auto residual = [&](double theta, int sign) {
        const Vec2 b1 = a[0] + length[0] * Vec2(std::cos(theta), std::sin(theta));
        const Vec2 w = a[1] - b1;
        const double kappa = (u.squaredNorm() + w.squaredNorm() - length[1] * length[1]) / (2.0 * u.norm() * w.norm());
        if (std::abs(kappa) > 1.0) return std::numeric_limits<double>::quiet_NaN();
        const double psi = std::atan2(w.y(), w.x()) - std::atan2(u.y(), u.x()) + sign * std::acos(kappa);
        const Vec2 b3 = b1 + rotate(v, psi);
        return (b3 - a[2]).norm() - length[2];
    };
    int count = 0;
    for (int i = 0; i < samples; ++i) {
        const double t0 = kTwoPi * i / samples, t1 = kTwoPi * (i + 1) / samples;
        const double p0 = residual(t0, 1), p1 = residual(t1, 1), m0 = residual(t0, -1), m1 = residual(t1, -1);
        if (!std::isnan(p0) && !std::isnan(p1) && (p0 > 0) != (p1 > 0)) ++count;
        if (!std::isnan(m0) && !std::isnan(m1) && (m0 > 0) != (m1 > 0)) ++count;
        // An edge between t0 and t1: the loop passes from one branch to the other there.
        if (std::isnan(p0) != std::isnan(p1)) {
            const double p = std::isnan(p0) ? p1 : p0, q = std::isnan(m0) ? m1 : m0;
            if ((p > 0) != (q > 0)) ++count;
        }
    }
    return count;
}

/// The earlier drawing of mech::triadMechanism(): its drawn assembly locks up 0.007 rad
/// above the drawn crank angle, and going down it locks again near −1.96 rad.
test::MechanismBuilder triadNextToLockUp()
{
    test::MechanismBuilder b("class-III triad next to a lock-up");
    b.point("O", 0.1, 1.0).point("A3", 0.45, 1.55).point("A1", 0.5, 0.3).point("A2", 1.8, 0.2);
    b.point("B1", 0.9, 1.0).point("B2", 1.5, 0.9).point("B3", 1.1, 1.5);
    b.ground({"O", "A1", "A2"});
    b.link("crank", {"O", "A3"}, 1.0).link("ternary", {"B1", "B2", "B3"}, 2.0);
    b.link("l1", {"A1", "B1"}, 1.0).link("l2", {"A2", "B2"}, 1.0).link("l3", {"A3", "B3"}, 1.0);
    b.revolute("O", "ground", "crank").revolute("A1", "ground", "l1").revolute("A2", "ground", "l2");
    b.revolute("A3", "crank", "l3").revolute("B1", "ternary", "l1").revolute("B2", "l2", "ternary");
    b.revolute("B3", "ternary", "l3");
    b.angle("motor", "O");
    const double start = std::atan2(0.55, 0.35);
    b.drive("motor", start, start + 0.2, 11, 1.0);
    return b;
}

bool finite(const std::vector<BodyState>& bodies)
{
    for (const BodyState& b : bodies)
        for (double v : {b.r.x(), b.r.y(), b.phi, b.c, b.s, b.v.x(), b.v.y(), b.omega, b.a.x(), b.a.y(), b.alpha})
            if (!std::isfinite(v)) return false;
    return true;
}

}  // namespace

TEST_CASE("the triad's six assemblies: constraints closed, count checked two ways")
{
    Setup s(mech::triadMechanism().build());
    const double length = s.mechanism.lengthScale();
    REQUIRE(solvePositions(s.mechanism, s.plan, s.data, std::vector<double>{s.drawn()}).ok());
    const std::vector<BodyState> drawn = s.data.bodies;

    for (double offset : {0.0, 0.3, -0.4}) {
        CAPTURE(offset);
        const std::vector<BodyState> state = s.crankAt(s.drawn() + offset, drawn);
        const Assemblies found = triadAssemblies(s.mechanism, s.plan, s.group(), state);
        REQUIRE(found.outcome.ok());
        const int independent = denseScanCount(s.mechanism, s.group(), state, 40000);
        CHECK(static_cast<int>(found.solutions.size()) == independent);
        if (offset == 0.0) CHECK(found.solutions.size() == 6);
        CHECK(found.solutions.size() >= 4);
        for (const Assembly& assembly : found.solutions) {
            std::vector<BodyState> bodies = state;
            applyAssembly(s.group(), assembly, bodies);
            CHECK(assembly.residual <= 1e-12 * length);
            CHECK(jointResidual(s.mechanism, bodies) <= 1e-12 * length);
            CHECK_FALSE(assembly.singular);
        }
        // Distinct: no two within 1e-3·L of each other.
        for (std::size_t i = 0; i < found.solutions.size(); ++i)
            for (std::size_t j = i + 1; j < found.solutions.size(); ++j) {
                std::vector<BodyState> p = state, q = state;
                applyAssembly(s.group(), found.solutions[i], p);
                applyAssembly(s.group(), found.solutions[j], q);
                CHECK(groupDistance(s.mechanism, s.group(), p, q) > 1e-3 * length);
            }
    }

    // Newton (the global solver, a different code path) from random starts finds only
    // assemblies of the list, and finds several of them.
    const Plan global =
        decompose(s.mechanism, std::vector<ActuatorId>{s.mechanism.actuatorId("motor")}, Method::global);
    Data data(s.mechanism, global);
    const Assemblies found = triadAssemblies(s.mechanism, s.plan, s.group(), drawn);
    std::vector<int> hits(found.solutions.size(), 0);
    std::mt19937 random(7);
    std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi), shift(-0.5, 0.5);
    int converged = 0;
    for (int trial = 0; trial < 100; ++trial) {
        data.bodies = drawn;
        for (LinkId link : s.group().links) {
            BodyState& b = data.body(link);
            b.setAngle(angle(random));
            b.r += Vec2(shift(random), shift(random));
        }
        if (!solvePositions(s.mechanism, global, data, std::vector<double>{s.drawn()}).ok()) continue;
        ++converged;
        const int nearest = nearestAssembly(s.mechanism, s.group(), found, data.bodies);
        REQUIRE(nearest >= 0);
        std::vector<BodyState> listed = data.bodies;
        applyAssembly(s.group(), found.solutions[static_cast<std::size_t>(nearest)], listed);
        CHECK(groupDistance(s.mechanism, s.group(), listed, data.bodies) <= 1e-9 * length);
        ++hits[static_cast<std::size_t>(nearest)];
    }
    int distinct = 0;
    for (int h : hits) distinct += h > 0 ? 1 : 0;
    MESSAGE("random-start Newton: " << converged << " of 100 converged, onto " << distinct << " of "
                                    << found.solutions.size() << " assemblies");
    CHECK(distinct >= 3);
}

TEST_CASE("the drawn assembly is picked out of the several")
{
    Setup s(mech::triadMechanism().build());
    const double length = s.mechanism.lengthScale();
    REQUIRE(solvePositions(s.mechanism, s.plan, s.data, std::vector<double>{s.drawn()}).ok());
    const std::vector<BodyState> drawn = s.data.bodies;
    const Assemblies found = triadAssemblies(s.mechanism, s.plan, s.group(), drawn);
    REQUIRE(found.solutions.size() == 6);
    const int nearest = nearestAssembly(s.mechanism, s.group(), found, drawn);
    REQUIRE(nearest >= 0);
    for (std::size_t k = 0; k < found.solutions.size(); ++k) {
        std::vector<BodyState> bodies = drawn;
        applyAssembly(s.group(), found.solutions[k], bodies);
        const double d = groupDistance(s.mechanism, s.group(), bodies, drawn);
        if (static_cast<int>(k) == nearest)
            CHECK(d <= 1e-12 * length);
        else
            CHECK(d > 0.05 * length);
    }
    // The sweep's first step at the drawn crank angle is the drawn assembly.
    MechanismSpec spec = mech::triadMechanism().spec();
    spec.motion.drivers[0].from = s.drawn();
    const Mechanism m(spec);
    const SweepResult result = sweep(m, s.plan);
    REQUIRE(result.steps[0].outcome.ok());
    CHECK(groupDistance(m, s.group(), result.steps[0].bodies, drawn) <= 1e-12 * length);
}

TEST_CASE("a start far from the drawn crank angle still gives the drawn branch")
{
    Setup s(mech::triadMechanism().build());
    const double length = s.mechanism.lengthScale();
    REQUIRE(solvePositions(s.mechanism, s.plan, s.data, std::vector<double>{s.drawn()}).ok());
    for (double offset : {0.7, -0.6}) {
        CAPTURE(offset);
        // Independent tracking of the drawn assembly: in small crank steps, the assembly
        // of the full list nearest the previous one.
        std::vector<BodyState> tracked = s.data.bodies;
        const int steps = 40;
        AssemblyOptions options;
        options.samples = 720;
        std::size_t count = 0;
        for (int k = 1; k <= steps; ++k) {
            const std::vector<BodyState> state = s.crankAt(s.drawn() + offset * k / steps, tracked);
            const Assemblies found = triadAssemblies(s.mechanism, s.plan, s.group(), state, options);
            REQUIRE(found.outcome.ok());
            const int nearest = nearestAssembly(s.mechanism, s.group(), found, state);
            tracked = state;
            applyAssembly(s.group(), found.solutions[static_cast<std::size_t>(nearest)], tracked);
            count = found.solutions.size();
        }
        CHECK(count >= 4);
        MechanismSpec spec = mech::triadMechanism().spec();
        spec.motion.drivers[0].from = s.drawn() + offset;
        spec.motion.drivers[0].to = s.drawn() + offset + 0.05;
        spec.motion.steps = 2;
        const Mechanism m(spec);
        const SweepResult result = sweep(m, s.plan);
        REQUIRE(result.steps[0].outcome.ok());
        CHECK(groupDistance(m, s.group(), result.steps[0].bodies, tracked) <= 1e-9 * length);
        CHECK(jointResidual(m, result.steps[0].bodies) <= 1e-12 * length);
    }
}

TEST_CASE("an unassemblable input gives cannot-assemble, never NaN")
{
    Setup s(mech::triadMechanism().build());
    const double length = s.mechanism.lengthScale();
    REQUIRE(solvePositions(s.mechanism, s.plan, s.data, std::vector<double>{s.drawn()}).ok());
    // The crank's pin A3 carried 10 L away: l3 cannot reach it.
    std::vector<BodyState> state = s.data.bodies;
    state[s.mechanism.linkId("crank").index()].r += Vec2(10.0 * length, 0.0);
    const Assemblies found = triadAssemblies(s.mechanism, s.plan, s.group(), state);
    CHECK(found.solutions.empty());
    CHECK((found.outcome.status == StepStatus::cannotAssemble));
    CHECK(found.outcome.group == s.group().label(s.mechanism));
    CHECK(std::isfinite(found.outcome.measure));
    CHECK(found.outcome.measure > 0.0);

    // API misuse: a group that is not a triad.
    CHECK_THROWS_AS(triadAssemblies(s.mechanism, s.plan, s.plan.groups[0], state), std::invalid_argument);
}

TEST_CASE("a start the continuation cannot reach either way round: flagged, no assembly guessed")
{
    Setup s(triadNextToLockUp().build());
    REQUIRE(solvePositions(s.mechanism, s.plan, s.data, std::vector<double>{s.drawn()}).ok());
    const std::vector<BodyState> drawn = s.data.bodies;

    SUBCASE("beyond the lower lock-up, behind the upper one: assemblies exist, none continues the drawing")
    {
        // Several assemblies have the drawn sign of det(J_kk) there, so the sign does not
        // say which one is the drawn assembly: the sweep flags the steps instead.
        const double from = s.drawn() - 2.7;
        const Assemblies at = triadAssemblies(s.mechanism, s.plan, s.group(), s.crankAt(from, drawn));
        REQUIRE(at.solutions.size() >= 2);
        MechanismSpec spec = triadNextToLockUp().spec();
        spec.motion.drivers[0].from = from;
        spec.motion.drivers[0].to = from + 0.02;
        spec.motion.steps = 2;
        const Mechanism m(spec);
        const SweepResult result = sweep(m, s.plan);
        for (const SweepStep& step : result.steps) {
            INFO(describe(step.outcome));
            CHECK_FALSE(step.outcome.ok());
            CHECK(finite(step.bodies));
            CHECK(step.reached[0] != step.x[0]);  // the last good state, short of the start
            CHECK(jointResidual(m, step.bodies) <= 1e-12 * s.mechanism.lengthScale());
        }
        CHECK(result.failures == 2);
    }
    SUBCASE("beyond the upper lock-up no assembly exists: cannot-assemble, never NaN")
    {
        MechanismSpec spec = triadNextToLockUp().spec();
        spec.motion.drivers[0].from = s.drawn() + 0.3;
        spec.motion.drivers[0].to = s.drawn() + 0.4;
        spec.motion.steps = 2;
        const Mechanism m(spec);
        const SweepResult result = sweep(m, s.plan);
        for (const SweepStep& step : result.steps) {
            CHECK((step.outcome.status == StepStatus::cannotAssemble));
            CHECK(finite(step.bodies));
        }
    }
}

TEST_CASE("at a lock-up the merged assembly is a singular double root")
{
    Setup s(triadNextToLockUp().build());
    REQUIRE(solvePositions(s.mechanism, s.plan, s.data, std::vector<double>{s.drawn()}).ok());
    const std::vector<BodyState> drawn = s.data.bodies;
    const auto count = [&](double x) {
        AssemblyOptions coarse;
        coarse.samples = 720;
        return triadAssemblies(s.mechanism, s.plan, s.group(), s.crankAt(x, drawn), coarse).solutions.size();
    };
    // Bisection on the crank angle between two assemblies (below) and none (above).
    double lo = s.drawn(), hi = s.drawn() + 0.05;
    REQUIRE(count(lo) == 2);
    REQUIRE(count(hi) == 0);
    for (int i = 0; i < 60 && hi - lo > 1e-15; ++i) {
        const double mid = 0.5 * (lo + hi);
        (count(mid) == 2 ? lo : hi) = mid;
    }
    CHECK(hi - lo < 1e-10);
    const Assemblies merged = triadAssemblies(s.mechanism, s.plan, s.group(), s.crankAt(hi + 1e-12, drawn));
    REQUIRE(merged.solutions.size() == 1);
    CHECK(merged.solutions[0].singular);
    CHECK(merged.outcome.ok());
    const Assemblies apart = triadAssemblies(s.mechanism, s.plan, s.group(), s.crankAt(lo - 1e-3, drawn));
    REQUIRE(apart.solutions.size() == 2);
    CHECK_FALSE(apart.solutions[0].singular);
    CHECK_FALSE(apart.solutions[1].singular);
}
