// The sweep: continuation from the drawn configuration, whole turns, statuses at toggles
// and unassemblable steps (never NaN), branch keeping with coarse steps, finite differences
// along a sweep, the callback.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <thread>
#include <regex>
#include <functional>
#include <cstdint>
#include <bit>
#include <string>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include "dyad/assur/equations.hpp"
#include "dyad/core/load.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"
#include "support/builder.hpp"
#include "support/allocation_counter.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;

namespace {

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180.0; }
std::string status(const Outcome& outcome) { return std::string(toString(outcome.status)); }

namespace mech = dyad::test::mechanisms;
using mech::handPlan;
Vec2 circles(const Vec2& a, double ra, const Vec2& c, double rc, int sigma)
{
    return mech::circleIntersection(a, ra, c, rc, sigma);
}
/// Grashof crank-rocker (ground 1, crank 0.3, coupler 0.9, rocker 0.7), crank drawn at 60°.
test::MechanismBuilder fourBar() { return mech::grashofCrankRocker(); }
/// The sample's non-Grashof four-bar: the crank stops at ±toggle() from the x axis.
test::MechanismBuilder nonGrashof() { return mech::nonGrashofFourBar(); }
double toggle() { return mech::nonGrashofToggle(); }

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
        const Mechanism m = mech::shortSliderCrank().drive("motor", 0.0, 2 * kPi, 37, 5.0).build();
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
        const Vec2 C(0.0, -0.5), A(0.2, 0.1);  // as in mech::slottedLever()
        const Mechanism m = mech::slottedLever().drive("motor", 0.0, 2 * kPi, 25, 2.0).build();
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
        const Mechanism m = mech::twoCrankFiveBar()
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

TEST_CASE("near a dead centre the angles stay continuous: no whole-turn jumps")
{
    // A slider-crank drawn 0.01 rad past its inner dead centre, driven by the piston away
    // from it. Near the dead centre dφ/dx is unbounded, so a
    // linear predictor would turn the crank by radians; the crank really turns 0.52 rad
    // over the first step. Each step's crank angle is checked against the closed form
    // (continuous from the drawing) and the rod's against its own.
    const double r = 0.1, l = 0.35, delta = 0.01;
    const std::string model = fmt::format(R"(
points:
  O: [0, 0]
  P: [{}, {}]
  B: [{}, 0]
links:
  ground: {{points: [O]}}
  crank: {{points: [O, P], mass: 0.5}}
  rod: {{points: [P, B], mass: 1.2}}
  piston: {{points: [B], mass: 0.8}}
joints:
  O: {{type: revolute, links: [ground, crank]}}
  P: {{type: revolute, links: [crank, rod]}}
  B: {{type: revolute, links: [rod, piston]}}
  guide: {{type: prismatic, links: [ground, piston], at: B, axis: [1, 0]}}
actuators:
  ram: {{type: slide, joint: guide}}
motion: {{by: ram, from: 0, to: 0.02, steps: 3, speed: 0.1}}
)",
                                          -r * std::cos(delta), -r * std::sin(delta),
                                          -r * std::cos(delta) + std::sqrt(l * l - std::pow(r * std::sin(delta), 2)));
    const Mechanism m = loadMechanismFromString(model);
    const double crank0 = std::atan2(-r * std::sin(delta), -r * std::cos(delta));  // drawn, just below −π
    for (const Method method : {Method::plan, Method::numeric, Method::global}) {
        CAPTURE(method);
        std::vector<ActuatorId> drivers;
        for (const Driver& d : m.motion().drivers) drivers.push_back(d.actuator);
        const Plan plan = decompose(m, drivers, method);
        const SweepResult result = sweep(m, plan);
        REQUIRE(result.ok());
        const double b0 = -r * std::cos(delta) + std::sqrt(l * l - std::pow(r * std::sin(delta), 2));
        for (std::size_t k = 0; k < result.steps.size(); ++k) {
            CAPTURE(k);
            const double b = b0 + result.steps[k].x[0];
            // The crank angle with |P − B| = l and P below the axis (the drawn side),
            // taken continuous from the drawing: θ = −π + acos-branch, in (−π − 0.1, −π/2).
            const double cosine = (r * r + b * b - l * l) / (2 * r * b);  // P·B̂ = r cos θ
            const double theta = -std::acos(std::clamp(cosine, -1.0, 1.0));
            const double expected = theta - crank0;  // phi of the crank: turn from the drawing
            CHECK(result.steps[k].bodies[1].phi == doctest::Approx(expected).epsilon(1e-9));
            // the rod's angle: from P to B, small, never a whole turn away
            const Vec2 P(r * std::cos(theta), r * std::sin(theta));
            const double rod =
                std::atan2(-P.y(), b - P.x()) - std::atan2(r * std::sin(delta), b0 + r * std::cos(delta));
            CHECK(result.steps[k].bodies[2].phi == doctest::Approx(rod).epsilon(1e-9));
        }
    }
}

TEST_CASE("the plan's actuators must be the motion's drivers")
{
    const Mechanism m = fourBar().distance("cyl", "R", "ground", "P", "crank").drive("motor", 0, 1, 3).build();
    CHECK_THROWS_AS(sweep(m, handPlan(m, {"cyl"}, {{"crank"}, {"coupler", "rocker"}})), std::invalid_argument);
    SweepOptions bad;
    bad.maxAngleStep = 0.0;
    CHECK_THROWS_AS(sweep(m, handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}}), bad), std::invalid_argument);
    SweepOptions noTurn;
    noTurn.maxPredictedTurn = 0.0;
    CHECK_THROWS_WITH_AS(
        sweep(m, handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}}), noTurn),
        "sweep: maxAngleStep and maxLengthStep must be positive, maxHalvings >= 0, maxPredictedTurn > 0",
        std::invalid_argument);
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
        const Mechanism m = mech::fourBarThrough("four-bar", P, Q).drive("motor", theta, theta + span, steps).build();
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

TEST_CASE("a gap narrower than one step: the steps on both sides are solved on the drawn branch")
{
    // Crank 0.3, coupler 0.65, rocker 0.649 (b + c = 1.299 < 1 + a = 1.3): no assembly for
    // the crank within acos(0.99567) ≈ 5.3° of 180° (|PR| > b + c there). Steps of 15° from
    // 7.5° put no step in the gap: 172.5° and 187.5° are 7.5° from 180°. The path between
    // them crosses the gap; both configurations exist and are solved on the drawn elbow.
    const double a = 0.3, b = 0.65, c = 0.649;
    const double halfGap = kPi - std::acos((1.0 + a * a - (b + c) * (b + c)) / (2 * a));  // |PR|² = 1 + a² − 2a·cos θ
    REQUIRE(halfGap > deg(5.0));
    REQUIRE(halfGap < deg(6.0));
    const double start = deg(7.5);
    const Vec2 P0 = a * Vec2(std::cos(start), std::sin(start));
    const Vec2 Q0 = circles(P0, b, Vec2(1, 0), c, 1);
    for (const Method method : {Method::plan, Method::numeric, Method::global}) {
        INFO(toString(method));
        const Mechanism m =
            mech::fourBarThrough("narrow gap", P0, Q0).drive("motor", start, start + deg(345), 24, 1.0).build();
        const Plan plan = decompose(m, std::vector<ActuatorId>{m.actuatorId("motor")}, method);
        // An application sees the library's messages by registering a logger named "dyad".
        const auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(16);
        const SweepResult result = [&] {
            spdlog::register_logger(std::make_shared<spdlog::logger>("dyad", sink));
            const SweepResult swept = sweep(m, plan);
            spdlog::drop("dyad");
            return swept;
        }();
        CHECK(result.ok());
        // The crossing is logged once, as a warning of the library's logger.
        int crossings = 0;
        for (const std::string& line : sink->last_formatted())
            if (line.find("[warning] sweep: the path to this step crosses configurations without an assembly") !=
                std::string::npos)
                ++crossings;
        CHECK(crossings == 1);
        for (const SweepStep& step : result.steps) {
            INFO("crank at ", step.x[0] * 180 / kPi, "°: ", describe(step.outcome));
            REQUIRE(step.outcome.ok());
            // The drawn elbow: Q on the same side of P→R as drawn (circles(…, +1)).
            const Vec2 P = a * Vec2(std::cos(step.x[0]), std::sin(step.x[0]));
            const Vec2 Q = circles(P, b, Vec2(1, 0), c, 1);
            const BodyState& rocker = step.bodies[m.linkId("rocker").index()];
            CHECK((rocker.position(m.local(m.linkId("rocker"), m.pointId("Q"))) - Q).norm() <= 1e-9);
        }
        // The configuration in the gap itself does not exist.
        const Mechanism inGap = mech::fourBarThrough("narrow gap", P0, Q0).drive("motor", start, kPi, 2, 1.0).build();
        const Plan gapPlan = decompose(inGap, std::vector<ActuatorId>{inGap.actuatorId("motor")}, method);
        CHECK(status(sweep(inGap, gapPlan).steps.back().outcome) == "cannot-assemble");
    }
}

TEST_CASE("a gap inside one step, with a sub-step exactly on the toggle: the step beyond it is solved")
{
    // Crank 0.3, coupler 0.65, rocker chosen so that the toggles are at 170° and 190°
    // exactly (|PR| = b + c there). One step from 160° to 200°: the sub-steps of 5° land on
    // 170° (singular: the discriminant within ε), the path cannot go on; 200° exists on
    // the drawn elbow, reached from the drawing the other way round.
    const double a = 0.3, b = 0.65, toggleAngle = deg(170);
    const double c = std::sqrt(1.0 + a * a - 2 * a * std::cos(toggleAngle)) - b;
    const Vec2 P0 = a * Vec2(std::cos(deg(160)), std::sin(deg(160)));
    const Vec2 Q0 = circles(P0, b, Vec2(1, 0), c, 1);
    const Mechanism m =
        mech::fourBarThrough("toggle-edged gap", P0, Q0).drive("motor", deg(160), deg(200), 2, 1.0).build();
    for (const Method method : {Method::plan, Method::numeric, Method::global}) {
        INFO(toString(method));
        const SweepResult result = sweep(m, decompose(m, std::vector<ActuatorId>{m.actuatorId("motor")}, method));
        REQUIRE(result.steps.size() == 2);
        for (const SweepStep& step : result.steps) {
            INFO("crank at ", step.x[0] * 180 / kPi, "°: ", describe(step.outcome));
            REQUIRE(step.outcome.ok());
            const Vec2 P = a * Vec2(std::cos(step.x[0]), std::sin(step.x[0]));
            const BodyState& rocker = step.bodies[m.linkId("rocker").index()];
            CHECK((rocker.position(m.local(m.linkId("rocker"), m.pointId("Q"))) - circles(P, b, Vec2(1, 0), c, 1))
                      .norm() <= 1e-9);
        }
    }
}

TEST_CASE("after a gap every method re-enters at the first step that assembles")
{
    // A non-Grashof four-bar (crank steps of 6.6°, a gap of
    // six steps): the numeric method's Newton solves from the last good state (46° away) and
    // from the drawing stall at the first four steps after the gap; a stalled Newton proves
    // nothing, so the sweep continues from the drawing there (as for any failure that is not
    // a closed form's negative discriminant) and finds them on the drawn branch.
    const Mechanism m = loadMechanismFromString(R"(
points:
  O1: [-0.2623852344961508, 0.2610181554762427]
  A2: [0.016700543084762043, 0.11322831071078365]
  A5: [-0.2834190651277798, 0.43878603469575284]
  C6: [-0.2461129550849963, 0.11345526402058032]
  B7: [-0.5293755693034679, 0.3078219223142021]
links:
  ground: {points: [O1, C6]}
  crank: {points: [O1, A2, A5]}  # the motor's angle is measured along O1 → A2
  coupler: {points: [A5, B7]}
  rocker: {points: [B7, C6]}
joints:
  O1: {type: revolute, links: [ground, crank]}
  A5: {type: revolute, links: [crank, coupler]}
  B7: {type: revolute, links: [coupler, rocker]}
  C6: {type: revolute, links: [rocker, ground]}
actuators:
  motor: {type: angle, joint: O1}
motion: {by: motor, from: -53.922584771944 deg, to: 309.715230203212 deg, steps: 56, speed: 1}
analysis: kinematic
)");
    const std::vector<ActuatorId> motor{m.actuatorId("motor")};
    const SweepResult exact = sweep(m, decompose(m, motor, Method::plan));
    REQUIRE(exact.steps.size() == 56);
    CHECK(exact.failures == 6);  // steps 29 … 34: |A5 C6| < |coupler − rocker| there
    const auto elbow = [&](const std::vector<BodyState>& bodies) {
        const auto at = [&](const char* link, const char* point) {
            return bodies[m.linkId(link).index()].position(m.local(m.linkId(link), m.pointId(point)));
        };
        const Vec2 a = at("coupler", "A5"), b = at("coupler", "B7"), c = at("rocker", "C6");
        return cross(b - a, c - b);
    };
    const double drawnElbow = elbow(std::vector<BodyState>(m.links().size()));
    for (const Method method : {Method::numeric, Method::global}) {
        INFO(toString(method));
        const SweepResult result = sweep(m, decompose(m, motor, method));
        for (std::size_t k = 0; k < 56; ++k) {
            INFO("step ", k, ": ", describe(result.steps[k].outcome));
            CHECK(status(result.steps[k].outcome) == status(exact.steps[k].outcome));
            if (!exact.steps[k].outcome.ok() || !result.steps[k].outcome.ok()) continue;
            CHECK(positionDifference(result.steps[k].bodies, exact.steps[k].bodies) <= 1e-9);
            CHECK(elbow(result.steps[k].bodies) * drawnElbow > 0.0);
        }
    }
}

TEST_CASE("no allocation inside a sweep step: kinematics and reactions, every method")
{
    // The counter works: a vector allocates.
    CHECK(allocationsIn([] {
              std::vector<double> v(100, 1.0);
              CHECK(v.size() == 100);
          }) > 0);
    const std::vector<std::pair<std::string, test::MechanismBuilder>> subjects{
        {"four-bar", mech::fourBar()},
        {"slider-crank", mech::sliderCrank()},
        {"Stephenson III", mech::stephensonIII()},
        {"triad", mech::triadMechanism()},
        {"quick-return", mech::quickReturn()},
        {"five-bar", mech::fiveBar()}};
    for (const auto& [name, builder] : subjects) {
        const Mechanism m = builder.build();
        std::vector<ActuatorId> actuators;
        for (const Driver& d : m.motion().drivers) actuators.push_back(d.actuator);
        for (Method method : {Method::plan, Method::numeric, Method::global}) {
            CAPTURE(name);
            const std::string methodName(toString(method));
            CAPTURE(methodName);
            const Plan plan = decompose(m, actuators, method);
            Data data(m, plan);
            Outputs kinetostatic;
            kinetostatic.mode = AnalysisMode::kinetostatic;
            const Program forces = compile(m, plan, kinetostatic);
            ProgramState forceState(forces);
            const std::size_t drivers = actuators.size();
            std::vector<double> x(drivers), xd(drivers), xdd(drivers);
            int steps = 0;
            for (int k = 0; k < m.motion().steps; ++k) {
                for (std::size_t d = 0; d < drivers; ++d) {
                    x[d] = m.motion().coordinate(d, k);
                    xd[d] = m.motion().drivers[d].speed;
                    xdd[d] = 0.5;
                }
                Outcome position, velocity, acceleration, reactions;
                const long positionAllocations = allocationsIn([&] { position = solvePositions(m, plan, data, x); });
                const long velocityAllocations = allocationsIn([&] { velocity = solveVelocities(m, plan, data, xd); });
                const long accelerationAllocations =
                    allocationsIn([&] { acceleration = solveAccelerations(m, plan, data, xdd); });
                const long reactionAllocations =
                    allocationsIn([&] { reactions = solveForces(forces, forceState, data.bodies); });
                CAPTURE(k);
                // Only ok steps promise no allocation (a failure's Outcome names its group).
                if (!(position.ok() && velocity.ok() && acceleration.ok() && reactions.ok())) continue;
                if (k >= 1) {  // step 0 is the warm-up
                    CHECK(positionAllocations == 0);
                    CHECK(velocityAllocations == 0);
                    CHECK(accelerationAllocations == 0);
                    CHECK(reactionAllocations == 0);
                }
                ++steps;
            }
            CHECK(steps >= m.motion().steps / 2);
        }
    }
}

TEST_CASE("determinant signs read off the geometry (crank, slider, RRR) are the LU's in any state, both branches")
{
    const Vec2 P = 0.3 * Vec2(std::cos(kPi / 3), std::sin(kPi / 3));
    const std::vector<Mechanism> mechanisms{
        mech::grashofCrankRocker().build(),
        mech::fourBarThrough("other branch", P, circles(P, 0.9, Vec2(1, 0), 0.7, +1)).build(),
        mech::nonGrashofFourBar().build(),
        mech::sliderCrank().build(),
        mech::stephensonIII().build(),
        mech::wattII().build(),
        mech::crankTree().build(),
        mech::twoCrankFiveBar().build(),
        mech::quickReturn().build(),
        mech::scotchYoke().build(),
    };
    std::mt19937 rng(16);
    std::uniform_real_distribution<double> angle(-kPi, kPi), place(-1.0, 1.0);
    std::map<SignSource, int> groupsBySource;
    int geometricSigns[2] = {0, 0};  // geometry groups: states of negative / positive sign
    int gatedOnlyGeometric = 0;      // gated: a geometric sign where the LU's rcond is below the threshold
    for (const Mechanism& m : mechanisms) {
        for (std::uint32_t a = 0; a < m.actuators().size(); ++a) {
            const std::vector<ActuatorId> actuator{ActuatorId{a}};
            const Decomposition decomposition = tryDecompose(m, actuator);
            if (!decomposition.ok()) continue;
            const Plan& plan = *decomposition.plan;
            const Data drawn(m, plan);
            DeterminantSigns determinants(m, plan, drawn.bodies, drawn.x);
            for (std::size_t g = 0; g < plan.groups.size(); ++g) ++groupsBySource[determinants.source(g)];
            std::vector<int> signs(plan.groups.size()), reference(plan.groups.size());
            std::vector<BodyState> bodies = drawn.bodies;
            for (int trial = 0; trial < 2000; ++trial) {
                for (std::size_t l = 1; l < bodies.size(); ++l) {
                    bodies[l].r = Vec2(place(rng), place(rng));
                    bodies[l].setAngle(angle(rng));
                }
                INFO(m.name(), " under ", m.actuator(actuator[0]).name, ", trial ", trial);
                determinants.compute(bodies, drawn.x, signs, false);
                determinants.factorized(bodies, drawn.x, reference, false);
                CHECK(signs == reference);
                determinants.compute(bodies, drawn.x, signs, true);
                determinants.factorized(bodies, drawn.x, reference, true);
                for (std::size_t g = 0; g < signs.size(); ++g) {
                    if (reference[g] != 0) CHECK(signs[g] == reference[g]);
                    if (determinants.source(g) == SignSource::factorization) CHECK(signs[g] == reference[g]);
                    if (determinants.source(g) == SignSource::geometry && signs[g] != 0) {
                        ++geometricSigns[signs[g] > 0 ? 1 : 0];
                        if (reference[g] == 0) ++gatedOnlyGeometric;
                    }
                }
            }
        }
    }
    CHECK(groupsBySource[SignSource::constant] >= 5);
    CHECK(groupsBySource[SignSource::geometry] >= 8);
    CHECK(groupsBySource[SignSource::factorization] >= 3);
    CHECK(geometricSigns[0] > 1000);
    CHECK(geometricSigns[1] > 1000);
    MESSAGE("geometric signs where the LU's rcond is below the threshold: ", gatedOnlyGeometric);

    // Along sweeps through the toggles of a non-Grashof four-bar, on both branches of a
    // Grashof one: every state the sweep reaches, and every other configuration of the
    // crank-rocker between them, has the LU's sign.
    const Mechanism nonGrashofSweep = nonGrashof().drive("motor", deg(56.31), deg(56.31 + 360), 361, 10.0).build();
    const Mechanism grashofSweep = fourBar().drive("motor", deg(60), deg(60 + 360), 361, 10.0).build();
    const Mechanism otherSweep = mech::fourBarThrough("other branch", P, circles(P, 0.9, Vec2(1, 0), 0.7, +1))
                                     .drive("motor", deg(60), deg(60 + 360), 361, 10.0)
                                     .build();
    std::set<int> branches;
    for (const Mechanism* m : {&nonGrashofSweep, &grashofSweep, &otherSweep}) {
        const Plan plan = decompose(*m, std::vector<ActuatorId>{m->actuatorId("motor")});
        const Data drawn(*m, plan);
        DeterminantSigns determinants(*m, plan, drawn.bodies, drawn.x);
        REQUIRE(determinants.source(1) == SignSource::geometry);
        std::vector<int> signs(plan.groups.size()), reference(plan.groups.size());
        int compared = 0;
        SweepOptions options;
        options.onStep = [&](int, const Data& data, const Outcome&) {
            for (bool gated : {false, true}) {
                determinants.compute(data.bodies, data.x, signs, gated);
                determinants.factorized(data.bodies, data.x, reference, gated);
                for (std::size_t g = 0; g < signs.size(); ++g)
                    if (reference[g] != 0 || !gated) CHECK(signs[g] == reference[g]);
            }
            determinants.compute(data.bodies, data.x, signs, true);
            if (signs[1] != 0) branches.insert(signs[1]);
            // The coupler turned through the toggle with the rocker held: both signs.
            std::vector<BodyState> turned = data.bodies;
            for (int k = 0; k < 64; ++k) {
                turned[2].setAngle(data.bodies[2].phi + 2 * kPi * k / 64.0);
                determinants.compute(turned, data.x, signs, false);
                determinants.factorized(turned, data.x, reference, false);
                CHECK(signs == reference);
            }
            ++compared;
        };
        (void)sweep(*m, plan, options);
        CHECK(compared == 361);
    }
    CHECK(branches.size() >= 2);
}

TEST_CASE("storeSteps = false: no steps kept, the same states and outcomes through onStep")
{
    const Mechanism m = nonGrashof().drive("motor", deg(56.31), deg(56.31 + 360), 73, 10.0).build();
    const Plan plan = decompose(m, std::vector<ActuatorId>{m.actuatorId("motor")});
    std::vector<std::vector<BodyState>> seen[2];
    std::vector<std::string> outcomes[2];
    SweepResult results[2];
    for (int keep = 0; keep < 2; ++keep) {
        SweepOptions options;
        options.storeSteps = keep == 1;
        options.onStep = [&](int, const Data& data, const Outcome& outcome) {
            seen[keep].push_back(data.bodies);
            outcomes[keep].push_back(describe(outcome));
        };
        results[keep] = sweep(m, plan, options);
    }
    CHECK(results[0].steps.empty());
    REQUIRE(results[1].steps.size() == 73);
    CHECK(results[0].failures == results[1].failures);
    CHECK(results[0].failures > 5);
    CHECK(outcomes[0] == outcomes[1]);
    REQUIRE(seen[0].size() == 73);
    for (std::size_t k = 0; k < seen[0].size(); ++k) {
        CHECK(positionDifference(seen[0][k], seen[1][k]) == 0.0);
        CHECK(describe(results[1].steps[k].outcome) == outcomes[1][k]);
    }
}

TEST_CASE("analyze: no allocation per step, with the steps kept or not (a few per block of steps)")
{
    std::ifstream in(std::string(DYAD_SAMPLES_DIR) + "/fourbar.yaml");
    REQUIRE(in);
    std::stringstream text;
    text << in.rdbuf();
    const std::string model = text.str();
    const std::size_t at = model.find("steps: 49");
    REQUIRE(at != std::string::npos);
    const auto withSteps = [&](int steps) {
        std::string changed = model;
        changed.replace(at, 9, "steps: " + std::to_string(steps));
        return loadMechanismFromString(changed, "fourbar.yaml");
    };
    // The paper's four-bar with both actuators (two force plans, one pair, the cylinder's
    // unit-rate solve), over several blocks of the force pass.
    const Mechanism shorter = withSteps(2000), longer = withSteps(4000);
    const auto blocks = [](std::size_t steps) {
        return (steps + StepRecord::kBlockSteps - 1) / StepRecord::kBlockSteps;
    };
    const auto moreBlocks = static_cast<long>(blocks(4000) - blocks(2000));
    for (Method method : {Method::plan, Method::numeric, Method::global})
        for (bool keepSteps : {false, true}) {
            const std::string methodName(toString(method));
            CAPTURE(methodName);
            CAPTURE(keepSteps);
            AnalysisOptions options;
            options.method = method;
            options.threads = 1;
            options.keepSteps = keepSteps;
            Analysis analysis = analyze(shorter, options);  // warm-up: what the first call sets up once
            const long atShorter = allocationsIn([&] { analysis = analyze(shorter, options); });
            CHECK(analysis.stepCount == 2000);
            CHECK(analysis.steps.size() == (keepSteps ? 2000 : 0));
            REQUIRE(analysis.failures.empty());
            REQUIRE(analysis.summaries.size() == 2);
            CHECK(analysis.summaries[1].solvedSteps == 2000);
            const long atLonger = allocationsIn([&] { analysis = analyze(longer, options); });
            CHECK(analysis.summaries[1].solvedSteps == 4000);
            CHECK(atShorter > 0);
            // 2 000 steps more: with the steps kept, the record's arrays of the blocks of
            // steps (3 of the motion and 8 of the forces each); without, the same number
            // (the blocks' bodies in buffers reused from block to block). Nothing per step.
            const long more = atLonger - atShorter;
            if (keepSteps)
                CHECK(more == 11 * moreBlocks);
            else
                CHECK(more == 0);
        }
}

namespace {

bool sameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool sameBits(const std::vector<double>& a, const std::vector<double>& b)
{
    return a.size() == b.size() &&
           std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) { return sameBits(x, y); });
}
bool sameBits(const BodyState& a, const BodyState& b)
{
    const double x[] = {a.r.x(), a.r.y(), a.v.x(), a.v.y(), a.a.x(), a.a.y(), a.phi, a.c, a.s, a.omega, a.alpha};
    const double y[] = {b.r.x(), b.r.y(), b.v.x(), b.v.y(), b.a.x(), b.a.y(), b.phi, b.c, b.s, b.omega, b.alpha};
    return std::equal(std::begin(x), std::end(x), std::begin(y), [](double p, double q) { return sameBits(p, q); });
}

/// Every field of every step of two sweeps, bitwise; the tasks a parallelFor was asked to run.
void checkSameSweep(const SweepResult& serial, const SweepResult& parallel)
{
    REQUIRE(serial.steps.size() == parallel.steps.size());
    CHECK(serial.failures == parallel.failures);
    for (std::size_t k = 0; k < serial.steps.size(); ++k) {
        CAPTURE(k);
        const SweepStep& a = serial.steps[k];
        const SweepStep& b = parallel.steps[k];
        REQUIRE(describe(a.outcome) == describe(b.outcome));
        REQUIRE(sameBits(a.outcome.measure, b.outcome.measure));
        REQUIRE(a.substeps == b.substeps);
        REQUIRE(sameBits(a.x, b.x));
        REQUIRE(sameBits(a.xd, b.xd));
        REQUIRE(sameBits(a.xdd, b.xdd));
        REQUIRE(sameBits(a.reached, b.reached));
        REQUIRE(a.bodies.size() == b.bodies.size());
        for (std::size_t l = 0; l < a.bodies.size(); ++l) {
            CAPTURE(l);
            REQUIRE(sameBits(a.bodies[l], b.bodies[l]));
        }
    }
}

/// The sweep without and with SweepOptions::parallelFor (the tasks run in reverse order on
/// this thread, then on two threads): bitwise the same. Returns the tasks run.
std::size_t sweepInChunks(const Mechanism& m, const Plan& plan, SweepOptions options = {})
{
    const SweepResult serial = sweep(m, plan, options);
    std::size_t tasks = 0;
    options.parallelFor = [&](std::size_t count, const std::function<void(std::size_t)>& task) {
        for (std::size_t i = count; i-- > 0;) task(i);
        tasks += count;
    };
    checkSameSweep(serial, sweep(m, plan, options));
    const std::size_t reversed = tasks;
    options.parallelFor = [&](std::size_t count, const std::function<void(std::size_t)>& task) {
        std::thread other([&] {
            for (std::size_t i = 1; i < count; i += 2) task(i);
        });
        for (std::size_t i = 0; i < count; i += 2) task(i);
        other.join();
        tasks += count;
    };
    checkSameSweep(serial, sweep(m, plan, options));
    CHECK(tasks == 2 * reversed);
    return reversed;
}

Mechanism sampleWithSteps(const std::string& name, int steps)
{
    std::ifstream in(std::string(DYAD_SAMPLES_DIR) + "/" + name + ".yaml");
    REQUIRE(in);
    std::stringstream text;
    text << in.rdbuf();
    return loadMechanismFromString(
        std::regex_replace(text.str(), std::regex(R"(steps: *[0-9]+)"), "steps: " + std::to_string(steps)),
        name + ".yaml");
}

std::vector<ActuatorId> motionDrivers(const Mechanism& m)
{
    std::vector<ActuatorId> drivers;
    for (const Driver& d : m.motion().drivers) drivers.push_back(d.actuator);
    return drivers;
}

}  // namespace

TEST_CASE("parallelFor: the steps solved in chunks are bitwise the continuation's, every sample and method")
{
    std::size_t chunked = 0;
    for (const char* name :
         {"five-bar", "fourbar-coupler", "fourbar", "offset-slider", "pingpong", "quick-return", "shelf-alias", "shelf",
          "slider-crank", "stephenson3-aux", "stephenson3", "triad", "watt2"}) {
        CAPTURE(name);
        const Mechanism m = sampleWithSteps(name, 3000);
        for (Method method : {Method::plan, Method::numeric, Method::global}) {
            CAPTURE(static_cast<int>(method));
            const Plan plan = decompose(m, motionDrivers(m), method);
            const std::size_t tasks = sweepInChunks(m, plan);
            const bool closed = std::all_of(plan.groups.begin(), plan.groups.end(),
                                            [](const Group& g) { return g.solver == SolverKind::closedForm; });
            if (!closed) CHECK(tasks == 0);  // a numeric group: the continuation alone
            chunked += tasks;
        }
    }
    CHECK(chunked > 0);
    // The paper's four-bar: every step after the first is solved in chunks.
    const Mechanism fourbar = sampleWithSteps("fourbar", 3000);
    CHECK(sweepInChunks(fourbar, decompose(fourbar, motionDrivers(fourbar))) >= 3000 / 128);
}

TEST_CASE("parallelFor: where a check fails the continuation goes on, bitwise its own sweep")
{
    // Past the toggle of a non-Grashof four-bar the steps fail; they resume in chunks after it.
    const Mechanism pastToggle = nonGrashof().drive("motor", deg(56.31), deg(56.31 + 720), 2000, 10.0).build();
    CHECK(sweepInChunks(pastToggle, decompose(pastToggle, std::vector<ActuatorId>{pastToggle.actuatorId("motor")})) >
          0);
    // Steps of 7.2° against sub-steps of at most 5°: every chunk fails its first check (two
    // sub-steps), and the continuation takes the steps; with sub-steps of 60° the chunks pass.
    const Mechanism coarse = fourBar().drive("motor", deg(60), deg(60 + 3600), 500, 10.0, 2.0).build();
    const Plan coarsePlan = decompose(coarse, std::vector<ActuatorId>{coarse.actuatorId("motor")});
    CHECK(sweepInChunks(coarse, coarsePlan) > 0);
    SweepOptions wide;
    wide.maxAngleStep = deg(60);
    CHECK(sweepInChunks(coarse, coarsePlan, wide) >= 500 / 128);
    // A step exactly at the toggle (singular), then steps that cannot assemble.
    const double limit = toggle();
    const Mechanism at = nonGrashof().drive("motor", limit - 0.5, limit + 0.5, 1001, 1.0).build();
    CHECK(sweepInChunks(at, decompose(at, std::vector<ActuatorId>{at.actuatorId("motor")})) > 0);
}
