// The sweep: continuation from the drawn configuration, whole turns, statuses at toggles
// and unassemblable steps (never NaN), branch keeping with coarse steps, finite differences
// along a sweep, the callback.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include "dyad/assur/equations.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/sweep.hpp"
#include "support/builder.hpp"

using namespace dyad;

namespace {

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180.0; }
std::string status(const Outcome& outcome) { return std::string(toString(outcome.status)); }

/// A plan by hand: each row goes to the latest group among its links.
Plan handPlan(const Mechanism& m, std::vector<std::string> actuators, std::vector<std::vector<std::string>> groups)
{
    Plan plan;
    plan.method = Method::numeric;
    for (const auto& name : actuators) plan.actuators.push_back(m.actuatorId(name));
    plan.rows = constraintRows(m, plan.actuators);
    plan.groupOfLink.assign(m.links().size(), -1);
    plan.groups.resize(groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g)
        for (const auto& name : groups[g]) {
            plan.groups[g].links.push_back(m.linkId(name));
            plan.groupOfLink[m.linkId(name).index()] = static_cast<int>(g);
        }
    for (std::uint32_t r = 0; r < plan.rows.size(); ++r) {
        const Row& row = plan.rows[r];
        const int g = std::max(plan.groupOfLink[row.links[0].index()], plan.groupOfLink[row.links[1].index()]);
        plan.groups.at(static_cast<std::size_t>(g)).rows.push_back(r);
        if (row.actuator) plan.groups[static_cast<std::size_t>(g)].drivers.push_back(*row.actuator);
    }
    for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
        const Joint& joint = m.joints()[j];
        const int g0 = plan.groupOfLink[joint.links[0].index()], g1 = plan.groupOfLink[joint.links[1].index()];
        (g0 == g1 ? plan.groups[static_cast<std::size_t>(g0)].internalJoints
                  : plan.groups[static_cast<std::size_t>(std::max(g0, g1))].externalJoints)
            .push_back(JointId{j});
    }
    for (const Group& group : plan.groups)
        if (group.rows.size() != 3 * group.links.size()) throw std::logic_error("hand plan: group not square");
    return plan;
}

Vec2 circles(const Vec2& a, double ra, const Vec2& c, double rc, int sigma)
{
    const Vec2 d = c - a;
    const double D = d.norm();
    const double p = (ra * ra - rc * rc + D * D) / (2 * D);
    const double h = std::sqrt(ra * ra - p * p);
    return a + (p / D) * d + sigma * (h / D) * Vec2(-d.y(), d.x());
}

/// Grashof crank-rocker (ground 1, crank 0.3, coupler 0.9, rocker 0.7), crank drawn at 60°.
test::MechanismBuilder fourBar()
{
    const Vec2 P = 0.3 * Vec2(std::cos(deg(60)), std::sin(deg(60)));
    const Vec2 Q = circles(P, 0.9, Vec2(1, 0), 0.7, -1);
    test::MechanismBuilder b("four-bar");
    b.point("O", 0, 0)
        .point("P", P.x(), P.y())
        .point("Q", Q.x(), Q.y())
        .point("R", 1, 0)
        .ground({"O", "R"})
        .link("crank", {"O", "P"}, 1.0)
        .link("coupler", {"P", "Q"}, 2.0)
        .link("rocker", {"R", "Q"}, 1.5)
        .revolute("O", "ground", "crank")
        .revolute("P", "crank", "coupler")
        .revolute("Q", "coupler", "rocker")
        .revolute("R", "ground", "rocker")
        .angle("motor", "O");
    return b;
}

/// The sample's non-Grashof four-bar: the crank stops at ±toggle() from the x axis.
test::MechanismBuilder nonGrashof()
{
    test::MechanismBuilder b("non-Grashof");
    b.point("O", 0, 0)
        .point("P", 0.2, 0.3)
        .point("Q", 0.9, 0.55)
        .point("R", 1, 0)
        .ground({"O", "R"})
        .link("crank", {"O", "P"}, 1.0)
        .link("coupler", {"P", "Q"}, 2.0)
        .link("rocker", {"R", "Q"}, 1.5)
        .revolute("O", "ground", "crank")
        .revolute("P", "crank", "coupler")
        .revolute("Q", "coupler", "rocker")
        .revolute("R", "ground", "rocker")
        .angle("motor", "O");
    return b;
}

double toggle()
{
    const double crank = std::hypot(0.2, 0.3), reach = std::hypot(0.7, 0.25) + std::hypot(0.1, 0.55);
    return std::acos((crank * crank + 1.0 - reach * reach) / (2 * crank));
}

bool finite(const std::vector<BodyState>& bodies)
{
    for (const BodyState& b : bodies)
        for (double v : {b.r.x(), b.r.y(), b.phi, b.c, b.s, b.v.x(), b.v.y(), b.omega, b.a.x(), b.a.y(), b.alpha})
            if (!std::isfinite(v)) return false;
    return true;
}

double maxResidual(const Mechanism& m, const Plan& plan, const std::vector<BodyState>& bodies,
                   const std::vector<double>& x)
{
    double worst = 0.0;
    for (const Row& row : plan.rows) {
        double value = 0.0;
        for (std::size_t k = 0; k < plan.actuators.size(); ++k)
            if (row.actuator && *row.actuator == plan.actuators[k]) value = x[k];
        worst = std::max(worst, std::abs(evaluateRow(m, row, bodies, value).residual));
    }
    return worst;
}

double positionDifference(const std::vector<BodyState>& a, const std::vector<BodyState>& b)
{
    double worst = 0.0;
    for (std::size_t l = 0; l < a.size(); ++l)
        worst = std::max({worst, (a[l].r - b[l].r).norm(), std::abs(std::remainder(a[l].phi - b[l].phi, 2 * kPi))});
    return worst;
}

}  // namespace

TEST_CASE("a Grashof four-bar returns to its start after 360 degrees")
{
    const Mechanism m = fourBar().drive("motor", deg(60), deg(420), 73, 10.0, 2.0).build();
    for (const auto& groups : {std::vector<std::vector<std::string>>{{"crank"}, {"coupler", "rocker"}},
                               std::vector<std::vector<std::string>>{{"crank", "coupler", "rocker"}}}) {
        const Plan plan = handPlan(m, {"motor"}, groups);
        const SweepResult result = sweep(m, plan);
        REQUIRE(result.steps.size() == 73);
        CHECK(result.ok());
        for (const SweepStep& step : result.steps) {
            CHECK(step.outcome.ok());
            CHECK(finite(step.bodies));
            CHECK(maxResidual(m, plan, step.bodies, step.x) <= 1e-12);
            CHECK(step.reached == step.x);
        }
        const auto& first = result.steps.front().bodies;
        const auto& last = result.steps.back().bodies;
        for (std::size_t l = 1; l < first.size(); ++l) {
            INFO("link ", l);
            CHECK((first[l].r - last[l].r).norm() <= 1e-10);
            CHECK((first[l].v - last[l].v).norm() <= 1e-9);
            CHECK((first[l].a - last[l].a).norm() <= 1e-8);
            const double turns = l == 1 ? 2 * kPi : 0.0;  // the crank made one turn, unwrapped; the others rock
            CHECK(last[l].phi - first[l].phi == doctest::Approx(turns).epsilon(1e-12).scale(1.0));
        }
        CHECK(first[1].phi == doctest::Approx(0.0).scale(1.0));  // from = drawn: no continuation needed
    }
}

TEST_CASE("coarse steps keep the branch: 5 steps agree with 73 steps")
{
    const Mechanism fine = fourBar().drive("motor", deg(60), deg(420), 73).build();
    const Mechanism coarse = fourBar().drive("motor", deg(60), deg(420), 5).build();
    for (double maxStep : {deg(5), deg(60)}) {
        SweepOptions options;
        options.maxAngleStep = maxStep;
        const SweepResult a = sweep(fine, handPlan(fine, {"motor"}, {{"crank", "coupler", "rocker"}}));
        const SweepResult b = sweep(coarse, handPlan(coarse, {"motor"}, {{"crank", "coupler", "rocker"}}), options);
        REQUIRE(b.ok());
        for (int k = 0; k < 5; ++k) {
            INFO("coarse step ", k, " max sub-step ", maxStep);
            CHECK(positionDifference(a.steps[static_cast<std::size_t>(18 * k)].bodies,
                                     b.steps[static_cast<std::size_t>(k)].bodies) <= 1e-10);
        }
    }
}

TEST_CASE("the start is reached by continuation; whole turns of `from` are free")
{
    const Mechanism drawn = fourBar().drive("motor", deg(60), deg(60), 1).build();
    const Mechanism turned = fourBar().drive("motor", deg(60 + 720), deg(60 + 720 + 10), 2).build();
    const Mechanism away = fourBar().drive("motor", deg(200), deg(210), 2).build();
    const Mechanism back = fourBar().drive("motor", deg(200 - 360), deg(210 - 360), 2).build();
    const auto first = [](const Mechanism& m) {
        const SweepResult r = sweep(m, handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}}));
        REQUIRE(r.ok());
        return r.steps.front();
    };
    const SweepStep d = first(drawn), t = first(turned), a = first(away), b = first(back);
    CHECK(positionDifference(d.bodies, t.bodies) <= 1e-14);
    CHECK(t.bodies[1].phi == doctest::Approx(0.0).scale(1.0));  // unwrapped from the drawing
    CHECK(t.x[0] == doctest::Approx(deg(780)));
    CHECK(a.substeps >= 28);  // 140° in ≤ 5° sub-steps
    CHECK(a.bodies[1].phi == doctest::Approx(deg(140)));
    CHECK(b.bodies[1].phi == doctest::Approx(deg(140)));  // nearest equivalent of −160° is +200°
    CHECK(positionDifference(a.bodies, b.bodies) <= 1e-12);
}

TEST_CASE("finite differences along a sweep match the solved rates")
{
    const double h = 1e-5, speed = 7.0, acceleration = -3.0;
    for (double angle : {75.0, 150.0, 250.0, 330.0}) {
        const Mechanism m = fourBar().drive("motor", deg(angle) - h, deg(angle) + h, 3, speed, acceleration).build();
        const Plan plan = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
        const SweepResult r = sweep(m, plan);
        REQUIRE(r.ok());
        const auto& minus = r.steps[0].bodies;
        const auto& now = r.steps[1].bodies;
        const auto& plus = r.steps[2].bodies;
        for (std::size_t l = 1; l < now.size(); ++l) {
            INFO("angle ", angle, " link ", l);
            // q' = dq/dx; v = q'ẋ; a = q''ẋ² + q'ẍ (the sweep's coordinate, not time)
            const Vec2 dr = (plus[l].r - minus[l].r) / (2 * h);
            const double dphi = (plus[l].phi - minus[l].phi) / (2 * h);
            const double vScale = std::max(1.0, now[l].v.norm());
            CHECK((dr * speed - now[l].v).norm() <= 1e-6 * vScale);
            CHECK(std::abs(dphi * speed - now[l].omega) <= 1e-6 * vScale);
            const Vec2 dv = (plus[l].v - minus[l].v) / (2 * h);
            const double domega = (plus[l].omega - minus[l].omega) / (2 * h);
            const double aScale = std::max(1.0, now[l].a.norm());
            CHECK((dv * speed + dr * acceleration - now[l].a).norm() <= 1e-6 * aScale);
            CHECK(std::abs(domega * speed + dphi * acceleration - now[l].alpha) <= 1e-6 * aScale);
        }
    }
}

TEST_CASE("a non-Grashof crank: steps beyond the toggles fail, the others are solved, never NaN")
{
    const Mechanism m = nonGrashof().drive("motor", deg(56.31), deg(56.31 + 360), 73, 10.0).build();
    for (const auto& groups : {std::vector<std::vector<std::string>>{{"crank"}, {"coupler", "rocker"}},
                               std::vector<std::vector<std::string>>{{"crank", "coupler", "rocker"}}}) {
        const Plan plan = handPlan(m, {"motor"}, groups);
        int called = 0;
        SweepOptions options;
        options.onStep = [&](int k, const Data& data, const Outcome& outcome) {
            CHECK(k == called);
            CHECK(finite(data.bodies));
            if (outcome.ok()) CHECK(maxResidual(m, plan, data.bodies, data.x) <= 1e-12);
            ++called;
        };
        const SweepResult result = sweep(m, plan, options);
        CHECK(called == 73);
        int failed = 0;
        const double limit = toggle();
        for (const SweepStep& step : result.steps) {
            const double angle = std::remainder(step.x[0], 2 * kPi);
            INFO("angle ", step.x[0] * 180 / kPi, ": ", describe(step.outcome));
            CHECK(finite(step.bodies));
            if (std::abs(angle) < limit - 1e-3) {
                CHECK(step.outcome.ok());
                CHECK(maxResidual(m, plan, step.bodies, step.x) <= 1e-12);
            }
            if (std::abs(angle) > limit + 1e-3) {
                CHECK(status(step.outcome) == "cannot-assemble");
                ++failed;
                CHECK(std::abs(std::remainder(step.reached[0], 2 * kPi)) < limit);  // the last good state
            }
        }
        CHECK(result.failures == failed);
        CHECK(failed > 5);
        // After the gap the sweep is back on the drawn branch: the last step (= the first
        // angle + 360°) is the first step's configuration.
        CHECK(positionDifference(result.steps.front().bodies, result.steps.back().bodies) <= 1e-10);
    }
}

TEST_CASE("a step exactly at the toggle is singular, then cannot-assemble")
{
    const double limit = toggle();
    const Mechanism m = nonGrashof().drive("motor", limit - 0.5, limit + 0.5, 11, 1.0).build();
    const Plan plan = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    const SweepResult result = sweep(m, plan);
    for (int k = 0; k < 11; ++k) {
        const SweepStep& step = result.steps[static_cast<std::size_t>(k)];
        INFO("step ", k, ": ", describe(step.outcome));
        CHECK(finite(step.bodies));
        if (k < 5) CHECK(step.outcome.ok());
        if (k == 5) CHECK(status(step.outcome) == "singular");
        if (k > 5) CHECK(status(step.outcome) == "cannot-assemble");
    }
    CHECK(result.failures == 6);
}

TEST_CASE("slider-crank, slot and five-bar sweeps")
{
    SUBCASE("slider-crank")
    {
        const double xB = 0.1 + std::sqrt(0.16 - 0.0225);
        const Mechanism m = test::MechanismBuilder("slider-crank")
                                .point("O", 0, 0)
                                .point("A", 0.1, 0.15)
                                .point("B", xB, 0)
                                .ground({"O"})
                                .link("crank", {"O", "A"}, 1.0)
                                .link("rod", {"A", "B"}, 0.5)
                                .link("slider", {"B"}, 0.8)
                                .revolute("O", "ground", "crank")
                                .revolute("A", "crank", "rod")
                                .revolute("B", "rod", "slider")
                                .prismatic("guide", "ground", "slider", "B", 1, 0)
                                .angle("motor", "O")
                                .drive("motor", 0.0, 2 * kPi, 37, 5.0)
                                .build();
        const Plan plan = handPlan(m, {"motor"}, {{"crank"}, {"rod", "slider"}});
        const SweepResult r = sweep(m, plan);
        CHECK(r.ok());
        const double radius = std::hypot(0.1, 0.15);
        for (const SweepStep& step : r.steps) {
            const double x = radius * std::cos(step.x[0]) + std::sqrt(0.16 - std::pow(radius * std::sin(step.x[0]), 2));
            CHECK(step.bodies[3].r.x() == doctest::Approx(x).epsilon(1e-12));
        }
    }
    SUBCASE("slotted lever")
    {
        const Vec2 C(0.0, -0.5), A(0.2, 0.1);
        const Vec2 axis = (A - C).normalized();
        const Vec2 D = C + 0.9 * axis;
        const Mechanism m = test::MechanismBuilder("quick return")
                                .point("O", 0, 0)
                                .point("A", A.x(), A.y())
                                .point("C", C.x(), C.y())
                                .point("D", D.x(), D.y())
                                .ground({"O", "C"})
                                .link("crank", {"O", "A"}, 1.0)
                                .link("lever", {"C", "D"}, 2.0)
                                .revolute("O", "ground", "crank")
                                .revolute("C", "ground", "lever")
                                .slot("slot", "lever", "crank", "A", axis.x(), axis.y())
                                .angle("motor", "O")
                                .drive("motor", 0.0, 2 * kPi, 25, 2.0)
                                .build();
        const SweepResult r = sweep(m, handPlan(m, {"motor"}, {{"crank", "lever"}}));
        CHECK(r.ok());
        for (const SweepStep& step : r.steps) {
            const Vec2 pin = A.norm() * Vec2(std::cos(step.x[0]), std::sin(step.x[0]));
            const double lever = direction(pin - C) - direction(A - C);
            CHECK(std::abs(std::remainder(step.bodies[2].phi - lever, 2 * kPi)) <= 1e-12);
        }
    }
    SUBCASE("five-bar, two drivers")
    {
        const Mechanism m = test::MechanismBuilder("five-bar")
                                .point("O1", 0, 0)
                                .point("O2", 0.6, 0)
                                .point("A", 0.1, 0.3)
                                .point("B", 0.7, 0.3)
                                .point("C", 0.35, 0.7)
                                .ground({"O1", "O2"})
                                .link("left", {"O1", "A"}, 1.0)
                                .link("right", {"O2", "B"}, 1.0)
                                .link("upperLeft", {"A", "C"}, 1.0)
                                .link("upperRight", {"B", "C"}, 1.0)
                                .revolute("O1", "ground", "left")
                                .revolute("O2", "ground", "right")
                                .revolute("A", "left", "upperLeft")
                                .revolute("B", "right", "upperRight")
                                .revolute("C", "upperLeft", "upperRight")
                                .angle("m1", "O1")
                                .angle("m2", "O2")
                                .drive("m1", std::atan2(0.3, 0.1), std::atan2(0.3, 0.1) + 0.4, 9, 1.0)
                                .drive("m2", std::atan2(0.3, 0.1), std::atan2(0.3, 0.1) - 0.3, 9, -0.5)
                                .build();
        const Plan plan = handPlan(m, {"m1", "m2"}, {{"left"}, {"right"}, {"upperLeft", "upperRight"}});
        const SweepResult r = sweep(m, plan);
        CHECK(r.ok());
        for (const SweepStep& step : r.steps) CHECK(maxResidual(m, plan, step.bodies, step.x) <= 1e-12);
        CHECK_THROWS_AS(sweep(m, handPlan(m, {"m2", "m1"}, {{"left"}, {"right"}, {"upperLeft", "upperRight"}})),
                        std::invalid_argument);
    }
}

TEST_CASE("the plan's actuators must be the motion's drivers")
{
    const Mechanism m = fourBar().distance("cyl", "R", "ground", "P", "crank").drive("motor", 0, 1, 3).build();
    CHECK_THROWS_AS(sweep(m, handPlan(m, {"cyl"}, {{"crank"}, {"coupler", "rocker"}})), std::invalid_argument);
    SweepOptions bad;
    bad.maxAngleStep = 0.0;
    CHECK_THROWS_AS(sweep(m, handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}}), bad), std::invalid_argument);
}

TEST_CASE("steps of 90 degrees without sub-steps: the branch checks keep the assembly mode")
{
    // Found by a random search: with these 90° steps, plain predictor–corrector Newton on
    // the global group lands on the other assembly mode; the determinant-sign, elbow and
    // correction checks halve the step instead.
    for (const auto& [a, b, c, theta, span, steps] :
         {std::tuple{0.670, 0.985, 0.709, 5.099, 2.734, 3}, std::tuple{1.238, 1.258, 1.433, 5.168, 2.848, 11}}) {
        const Vec2 P = a * Vec2(std::cos(theta), std::sin(theta));
        const Vec2 Q = circles(P, b, Vec2(1, 0), c, 1);
        const Mechanism m = test::MechanismBuilder("four-bar")
                                .point("O", 0, 0)
                                .point("P", P.x(), P.y())
                                .point("Q", Q.x(), Q.y())
                                .point("R", 1, 0)
                                .ground({"O", "R"})
                                .link("crank", {"O", "P"})
                                .link("coupler", {"P", "Q"})
                                .link("rocker", {"R", "Q"})
                                .revolute("O", "ground", "crank")
                                .revolute("P", "crank", "coupler")
                                .revolute("Q", "coupler", "rocker")
                                .revolute("R", "ground", "rocker")
                                .angle("motor", "O")
                                .drive("motor", theta, theta + span, steps)
                                .build();
        const Plan plan = handPlan(m, {"motor"}, {{"crank", "coupler", "rocker"}});
        const SweepResult fine = sweep(m, plan);
        SweepOptions coarse;
        coarse.maxAngleStep = 3.2;
        const SweepResult result = sweep(m, plan, coarse);
        REQUIRE(fine.ok());
        REQUIRE(result.ok());
        for (int k = 0; k < steps; ++k) {
            INFO("step ", k);
            CHECK(positionDifference(fine.steps[static_cast<std::size_t>(k)].bodies,
                                     result.steps[static_cast<std::size_t>(k)].bodies) <= 1e-10);
        }
    }
}
