// Group-by-group kinematics: constraint residuals, finite differences positions → velocities
// → accelerations, hand-made group plans against one global group and against the
// independent global reference, analytic slider-crank and slot mechanisms, a 2-DOF five-bar,
// toggles and unassemblable inputs (never NaN).
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/dynamics/global.hpp"
#include "support/builder.hpp"
#include "support/fallback_log.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;

namespace {

constexpr double kPi = std::numbers::pi;
double deg(double d) { return d * kPi / 180.0; }

namespace mech = dyad::test::mechanisms;
using mech::handPlan;

/// Grashof crank-rocker: ground 1, crank 0.3, coupler 0.9, rocker 0.7; with a cylinder
/// E(ground)–P(crank) and a full turn of the motor.
Mechanism fourBar()
{
    return mech::grashofCrankRocker()
        .point("E", 0.5, -0.4)
        .ground({"E"})
        .distance("cylinder", "E", "ground", "P", "crank")
        .drive("motor", deg(60), deg(420), 73, 10.0, 3.0)
        .build();
}

double maxResidual(const Mechanism& m, const Plan& plan, const Data& data, std::span<const double> x)
{
    double worst = 0.0;
    for (const Row& row : plan.rows) {
        double value = 0.0;
        for (std::size_t k = 0; k < plan.actuators.size(); ++k)
            if (row.actuator && *row.actuator == plan.actuators[k]) value = x[k];
        worst = std::max(worst, std::abs(evaluateRow(m, row, data.bodies, value).residual));
    }
    return worst;
}

std::string status(const Outcome& outcome) { return std::string(toString(outcome.status)); }

bool allFinite(const Data& data)
{
    for (const BodyState& b : data.bodies) {
        for (double v : {b.r.x(), b.r.y(), b.phi, b.c, b.s, b.v.x(), b.v.y(), b.omega, b.a.x(), b.a.y(), b.alpha})
            if (!std::isfinite(v)) return false;
    }
    return true;
}

/// Continues from the current state to x in sub-steps of at most 5°/5% (first coordinate).
Outcome walk(const Mechanism& m, const Plan& plan, Data& data, std::vector<double> x, double maxStep = deg(5))
{
    std::vector<double> from = data.x;
    int n = 1;
    for (std::size_t k = 0; k < x.size(); ++k)
        n = std::max(n, static_cast<int>(std::ceil(std::abs(x[k] - from[k]) / maxStep)));
    Outcome outcome;
    for (int i = 1; i <= n; ++i) {
        std::vector<double> xi(x.size());
        for (std::size_t k = 0; k < x.size(); ++k) xi[k] = from[k] + (x[k] - from[k]) * i / n;
        outcome = solvePositions(m, plan, data, xi);
        if (!outcome.ok()) return outcome;
    }
    return outcome;
}

/// Max difference of positions, velocities, accelerations of all bodies.
double stateDifference(const std::vector<BodyState>& a, const std::vector<BodyState>& b)
{
    double worst = 0.0;
    for (std::size_t l = 0; l < a.size(); ++l) {
        worst =
            std::max({worst, (a[l].r - b[l].r).norm(), std::abs(a[l].phi - b[l].phi), (a[l].v - b[l].v).norm(),
                      std::abs(a[l].omega - b[l].omega), (a[l].a - b[l].a).norm(), std::abs(a[l].alpha - b[l].alpha)});
    }
    return worst;
}

/// Central differences of positions (→ velocities) and of velocities (→ accelerations) along
/// x(t) = x0 + ẋ t + ẍ t²/2, against the solved rates at t = 0.
void checkFiniteDifferences(const Mechanism& m, const Plan& plan, Data& data, const std::vector<double>& x0,
                            const std::vector<double>& xd, const std::vector<double>& xdd)
{
    const double h = 1e-5;
    std::vector<std::vector<BodyState>> at;
    for (double t : {-h, h, 0.0}) {
        std::vector<double> x(x0.size()), v(x0.size());
        for (std::size_t k = 0; k < x0.size(); ++k) {
            x[k] = x0[k] + xd[k] * t + 0.5 * xdd[k] * t * t;
            v[k] = xd[k] + xdd[k] * t;
        }
        REQUIRE(solveKinematics(m, plan, data, x, v, xdd).ok());
        at.push_back(data.bodies);
    }
    const auto& minus = at[0];
    const auto& plus = at[1];
    const auto& now = at[2];
    double scaleV = 1e-3, scaleA = 1e-3;
    for (std::size_t l = 1; l < now.size(); ++l) {
        scaleV = std::max({scaleV, now[l].v.norm(), std::abs(now[l].omega)});
        scaleA = std::max({scaleA, now[l].a.norm(), std::abs(now[l].alpha)});
    }
    for (std::size_t l = 1; l < now.size(); ++l) {
        INFO("link ", l);
        const Vec2 v = (plus[l].r - minus[l].r) / (2 * h);
        const double omega = (plus[l].phi - minus[l].phi) / (2 * h);
        CHECK((v - now[l].v).norm() <= 1e-6 * scaleV);
        CHECK(std::abs(omega - now[l].omega) <= 1e-6 * scaleV);
        const Vec2 a = (plus[l].v - minus[l].v) / (2 * h);
        const double alpha = (plus[l].omega - minus[l].omega) / (2 * h);
        CHECK((a - now[l].a).norm() <= 1e-6 * scaleA);
        CHECK(std::abs(alpha - now[l].alpha) <= 1e-6 * scaleA);
    }
}

}  // namespace

TEST_CASE("four-bar: constraint residuals vanish and finite differences match the rates")
{
    const Mechanism m = fourBar();
    const Plan plan = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    Data data(m, plan);
    CHECK(data.x[0] == doctest::Approx(deg(60)));
    for (double angle = 60; angle <= 420; angle += 30) {
        INFO("crank angle ", angle);
        const std::vector<double> x{deg(angle)};
        REQUIRE(walk(m, plan, data, x).ok());
        CHECK(maxResidual(m, plan, data, x) <= 1e-12);
        checkFiniteDifferences(m, plan, data, x, {10.0}, {3.0});
        CHECK(actuatorCoordinate(m, m.actuatorId("motor"), data) == doctest::Approx(deg(angle)));
        CHECK(actuatorRate(m, m.actuatorId("motor"), data) == doctest::Approx(10.0));
        // The cylinder's coordinate and rate, by hand.
        const Vec2 P = data.bodies[1].position(m.local(m.linkId("crank"), m.pointId("P")));
        const Vec2 E = m.point(m.pointId("E")).position;
        CHECK(actuatorCoordinate(m, m.actuatorId("cylinder"), data) == doctest::Approx((P - E).norm()));
        const Vec2 vP = data.bodies[1].velocity(m.local(m.linkId("crank"), m.pointId("P")));
        CHECK(actuatorRate(m, m.actuatorId("cylinder"), data) == doctest::Approx((P - E).normalized().dot(vP)));
    }
    CHECK_THROWS_AS(actuatorCoordinate(m, ActuatorId{7}, data), std::out_of_range);
}

TEST_CASE("four-bar: group-by-group equals one global group and the global reference")
{
    const Mechanism m = fourBar();
    const Plan groups = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    const Plan global = handPlan(m, {"motor"}, {{"crank", "coupler", "rocker"}});
    Data a(m, groups), b(m, global);
    std::vector<BodyState> reference = a.bodies;
    const ActuatorId motor = m.actuatorId("motor");
    for (double angle = 60; angle <= 400; angle += 17) {
        INFO("crank angle ", angle);
        const std::vector<double> x{deg(angle)}, xd{-4.0}, xdd{25.0};
        REQUIRE(walk(m, groups, a, x).ok());
        REQUIRE(walk(m, global, b, x).ok());
        REQUIRE(solveKinematics(m, groups, a, x, xd, xdd).ok());
        REQUIRE(solveKinematics(m, global, b, x, xd, xdd).ok());
        CHECK(stateDifference(a.bodies, b.bodies) <= 1e-11 * 100);  // rates are O(100)
        reference = a.bodies;  // start the reference near the solution, then solve from scratch
        REQUIRE(globalKinematics(m, std::span<const ActuatorId>(&motor, 1), reference, x, xd, xdd).ok());
        CHECK(stateDifference(a.bodies, reference) <= 1e-9);
    }
}

TEST_CASE("a closed-form plan gives the numeric plan's kinematics, no group handed to the Newton solve")
{
    const Mechanism m = fourBar();
    const test::FallbackLog fallbacks;
    Plan closed = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    closed.method = Method::plan;
    closed.groups[0].kind = GroupKind::crank;
    closed.groups[0].assurClass = 1;
    closed.groups[1].kind = GroupKind::RRR;
    closed.groups[1].assurClass = 2;
    closed.groups[1].externalJoints = {m.jointId("P"), m.jointId("R")};
    closed.groups[1].internalJoints = {m.jointId("Q")};
    closed.groups[1].dependsOn = {0};
    for (Group& g : closed.groups) {
        REQUIRE(hasClosedForm(m, closed, g));
        g.solver = SolverKind::closedForm;
        g.branch = closedFormBranch(m, closed, g);
    }
    const Plan numeric = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    Data a(m, closed), b(m, numeric);
    for (double angle = 60; angle <= 420; angle += 20) {
        INFO("crank angle ", angle);
        const std::vector<double> x{deg(angle)}, xd{3.0}, xdd{-2.0};
        REQUIRE(walk(m, numeric, b, x).ok());
        REQUIRE(solveKinematics(m, numeric, b, x, xd, xdd).ok());
        const Outcome outcome = solveKinematics(m, closed, a, x, xd, xdd);
        REQUIRE_MESSAGE(outcome.ok(), describe(outcome));
        CHECK(stateDifference(a.bodies, b.bodies) <= 1e-9);
    }
    CHECK(fallbacks.count() == 0);
}

TEST_CASE("slider-crank: the piston follows the analytic formula, crank- or piston-driven")
{
    const double r = std::hypot(0.1, 0.15), l = 0.4;
    const double xB = 0.1 + std::sqrt(l * l - 0.15 * 0.15);  // as in mech::shortSliderCrank()
    const Mechanism m = mech::shortSliderCrank().build();
    const double theta0 = std::atan2(0.15, 0.1);
    const Plan byCrank = handPlan(m, {"motor"}, {{"crank"}, {"rod", "slider"}});
    const Plan byPiston = handPlan(m, {"piston"}, {{"slider"}, {"crank", "rod"}});
    Data data(m, byCrank), piston(m, byPiston);
    for (double angle = deg(56.3); angle <= deg(56.3 + 360); angle += deg(10)) {
        INFO("crank angle ", angle);
        const std::vector<double> x{angle};
        REQUIRE(walk(m, byCrank, data, x).ok());
        const double position = r * std::cos(angle) + std::sqrt(l * l - std::pow(r * std::sin(angle), 2));
        const BodyState& slider = data.body(m.linkId("slider"));
        CHECK(slider.r.x() == doctest::Approx(position).epsilon(1e-12));
        CHECK(std::abs(slider.r.y()) <= 1e-12);
        CHECK(std::abs(slider.phi) <= 1e-12);
        // velocity: d(position)/dθ · ω by hand
        REQUIRE(solveVelocities(m, byCrank, data, std::vector<double>{2.0}).ok());
        const double dPosition = -r * std::sin(angle) - r * r * std::sin(angle) * std::cos(angle) /
                                                            std::sqrt(l * l - std::pow(r * std::sin(angle), 2));
        CHECK(slider.v.x() == doctest::Approx(2.0 * dPosition).epsilon(1e-10));
        checkFiniteDifferences(m, byCrank, data, x, {2.0}, {-1.0});
        // the same configuration from the piston (upper half: the crank stays above, branch as drawn)
        if (std::sin(angle) > 0.2 && std::cos(angle) > -0.9) {
            const double stroke = position - xB;
            REQUIRE(walk(m, byPiston, piston, {stroke}, 0.01).ok());
            CHECK(std::abs(std::remainder(piston.body(m.linkId("crank")).phi - (angle - theta0), 2 * kPi)) <= 1e-10);
            CHECK(actuatorCoordinate(m, m.actuatorId("piston"), piston) == doctest::Approx(stroke));
        }
    }
}

TEST_CASE("slot mechanism: the slotted lever points at the crank pin")
{
    const Vec2 C(0.0, -0.5), A(0.2, 0.1);  // as in mech::slottedLever()
    const Mechanism m = mech::slottedLever().build();
    const Plan groups = handPlan(m, {"motor"}, {{"crank"}, {"lever"}});
    const Plan global = handPlan(m, {"motor"}, {{"crank", "lever"}});
    Data a(m, groups), b(m, global);
    const double theta0 = std::atan2(A.y(), A.x());
    const double r = A.norm();
    for (double angle = theta0; angle <= theta0 + 2 * kPi; angle += deg(15)) {
        INFO("crank angle ", angle);
        const std::vector<double> x{angle};
        REQUIRE(walk(m, groups, a, x).ok());
        REQUIRE(walk(m, global, b, x).ok());
        const Vec2 pin = r * Vec2(std::cos(angle), std::sin(angle));
        const double lever = direction(pin - C) - direction(A - C);
        CHECK(std::abs(std::remainder(a.body(m.linkId("lever")).phi - lever, 2 * kPi)) <= 1e-12);
        CHECK(maxResidual(m, groups, a, x) <= 1e-12);
        checkFiniteDifferences(m, groups, a, x, {1.5}, {0.5});
        REQUIRE(solveKinematics(m, global, b, x, std::vector<double>{1.5}, std::vector<double>{0.5}).ok());
        CHECK(stateDifference(a.bodies, b.bodies) <= 1e-11);
    }
}

TEST_CASE("five-bar with two drivers (2 DOF)")
{
    const Mechanism m = mech::twoCrankFiveBar().build();
    const Plan groups = handPlan(m, {"m1", "m2"}, {{"left"}, {"right"}, {"upperLeft", "upperRight"}});
    const Plan global = handPlan(m, {"m1", "m2"}, {{"left", "right", "upperLeft", "upperRight"}});
    Data a(m, groups), b(m, global);
    const double t1 = std::atan2(0.3, 0.1), t2 = std::atan2(0.3, 0.1);
    for (int k = 0; k <= 8; ++k) {
        const std::vector<double> x{t1 + deg(4.0 * k), t2 - deg(3.0 * k)};
        INFO("step ", k);
        REQUIRE(walk(m, groups, a, x).ok());
        REQUIRE(walk(m, global, b, x).ok());
        CHECK(maxResidual(m, groups, a, x) <= 1e-12);
        checkFiniteDifferences(m, groups, a, x, {1.0, -2.0}, {0.3, 0.7});
        REQUIRE(solveKinematics(m, global, b, x, std::vector<double>{1.0, -2.0}, std::vector<double>{0.3, 0.7}).ok());
        CHECK(stateDifference(a.bodies, b.bodies) <= 1e-11 * 10);
        CHECK(actuatorRate(m, m.actuatorId("m2"), a) == doctest::Approx(-2.0));
    }
}

TEST_CASE("a toggle input is singular, beyond it the dyad cannot assemble; never NaN")
{
    // Non-Grashof four-bar (the sample's): the crank stops where coupler and rocker align.
    const Mechanism m = test::MechanismBuilder("non-Grashof")
                            .point("O", 0, 0)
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
                            .angle("motor", "O")
                            .build();
    const double crank = std::hypot(0.2, 0.3), coupler = std::hypot(0.7, 0.25), rocker = std::hypot(0.1, 0.55);
    const double reach = coupler + rocker;
    const double toggle = std::acos((crank * crank + 1.0 - reach * reach) / (2 * crank));  // |P − R| = reach
    for (const char* kind : {"groups", "global"}) {
        INFO(kind);
        const Plan plan = std::string(kind) == "groups" ? handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}})
                                                        : handPlan(m, {"motor"}, {{"crank", "coupler", "rocker"}});
        Data data(m, plan);
        REQUIRE(walk(m, plan, data, {toggle - deg(0.5)}).ok());
        Data before = data;
        Outcome outcome = solvePositions(m, plan, data, std::vector<double>{toggle});
        MESSAGE("at the toggle: ", describe(outcome), " rcond ", data.groups.back().lu.rcond());
        CHECK(status(outcome) == "singular");
        CHECK(outcome.measureName == std::string("rcond"));
        CHECK(!outcome.group.empty());
        CHECK(allFinite(data));
        // Velocities at the toggle: singular too, no NaN.
        outcome = solveVelocities(m, plan, data, std::vector<double>{1.0});
        CHECK(status(outcome) == "singular");
        CHECK(allFinite(data));
        for (double beyond : {1e-6, 0.01, 0.3}) {
            Data trial = before;
            outcome = solvePositions(m, plan, trial, std::vector<double>{toggle + beyond});
            INFO("beyond by ", beyond, ": ", describe(outcome));
            CHECK(status(outcome) == "cannot-assemble");
            CHECK(outcome.measure > 0.0);
            CHECK(allFinite(trial));
        }
        // Just before the toggle: fine.
        Data near = before;
        CHECK(walk(m, plan, near, {toggle - 1e-4}, deg(0.1)).ok());
    }
}

TEST_CASE("a link too short to reach cannot assemble at once")
{
    const Mechanism m = mech::fourBarThrough("too short", Vec2(0.2, 0.3), Vec2(0.5, 0.45)).build();
    // Coupler 0.34 + rocker 0.67 < |P − R| = 1.24 with the crank turned 180° from the drawing.
    const Plan plan = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    Data data(m, plan);
    const Outcome outcome =
        solvePositions(m, plan, data, std::vector<double>{drawnCoordinate(m, plan.actuators[0]) + kPi});
    CHECK(status(outcome) == "cannot-assemble");
    CHECK(outcome.stage == std::string("position"));
    CHECK(outcome.group.find("coupler") != std::string::npos);
    CHECK(allFinite(data));
}

TEST_CASE("API misuse is reported with std::invalid_argument")
{
    const Mechanism m = fourBar();
    const Plan plan = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    Data data(m, plan);
    CHECK_THROWS_AS(solvePositions(m, plan, data, std::vector<double>{1.0, 2.0}), std::invalid_argument);
    CHECK_THROWS_AS(solvePositions(m, plan, data, std::vector<double>{std::nan("")}), std::invalid_argument);
    const Mechanism other = test::MechanismBuilder("one")
                                .point("O", 0, 0)
                                .point("A", 1, 0)
                                .ground({"O"})
                                .link("bar", {"O", "A"})
                                .revolute("O", "ground", "bar")
                                .torque("t", "bar")
                                .build();
    Data d2(other, handPlan(other, {"t"}, {{"bar"}}));
    CHECK_THROWS_AS(actuatorCoordinate(other, other.actuatorId("t"), d2), std::invalid_argument);
}

TEST_CASE("the fused pass equals the stages in order: solveKinematics and solveRates, ok and failing steps")
{
    // Every mechanism of the shared cases driven by angle/orientation actuators, plus the
    // non-Grashof four-bar, through a full turn of their inputs in 0.35 rad steps (toggles,
    // ranges that cannot assemble): three Data, one per way of calling.
    struct Subject {
        std::string name;
        Mechanism mechanism;
        std::vector<std::string> actuators;
    };
    std::vector<Subject> subjects;
    subjects.push_back({"non-Grashof", mech::nonGrashofFourBar().build(), {"motor"}});
    for (const auto& c : mech::cases()) {
        Mechanism m = c.make().build();
        bool angles = true;
        for (const auto& a : c.actuators) {
            const ActuatorType type = m.actuator(m.actuatorId(a)).type;
            angles = angles && (type == ActuatorType::angle || type == ActuatorType::orientation);
        }
        if (angles) subjects.push_back({c.name, std::move(m), c.actuators});
    }
    REQUIRE(subjects.size() >= 8);
    int failures = 0, steps = 0;
    for (const Subject& subject : subjects) {
        const Mechanism& m = subject.mechanism;
        std::vector<ActuatorId> ids;
        for (const auto& a : subject.actuators) ids.push_back(m.actuatorId(a));
        for (const Method method : {Method::plan, Method::numeric}) {
            CAPTURE(subject.name);
            CAPTURE(method);
            const Plan plan = decompose(m, ids, method);
            Data fused(m, plan), staged(m, plan), rates(m, plan);
            std::vector<double> x(ids.size()), xd(ids.size(), 1.0), xdd(ids.size(), 0.5);
            for (int k = 0; k < 18; ++k) {
                CAPTURE(k);
                for (std::size_t d = 0; d < ids.size(); ++d) x[d] = drawnCoordinate(m, ids[d]) + 0.35 * k;
                const Outcome a = solveKinematics(m, plan, fused, x, xd, xdd);
                Outcome b = solvePositions(m, plan, staged, x);
                if (b.ok()) b = solveVelocities(m, plan, staged, xd);
                if (b.ok()) b = solveAccelerations(m, plan, staged, xdd);
                Outcome c = solvePositions(m, plan, rates, x);
                if (c.ok()) c = solveRates(m, plan, rates, xd, xdd);
                ++steps;
                failures += !b.ok();
                for (const Outcome* o : std::array<const Outcome*, 2>{&a, &c}) {
                    CHECK(toString(o->status) == toString(b.status));
                    CHECK(o->group == b.group);
                    CHECK(std::string(o->stage) == std::string(b.stage));
                }
                // Positions are complete (up to a position failure) in every way of calling;
                // rates are compared where the staged solve reached them.
                for (std::size_t l = 1; l < m.links().size(); ++l) {
                    for (const Data* d : std::array<const Data*, 2>{&fused, &rates}) {
                        CHECK(d->bodies[l].r == staged.bodies[l].r);
                        CHECK(d->bodies[l].phi == staged.bodies[l].phi);
                        if (!b.ok()) continue;
                        CHECK(d->bodies[l].v == staged.bodies[l].v);
                        CHECK(d->bodies[l].omega == staged.bodies[l].omega);
                        CHECK(d->bodies[l].a == staged.bodies[l].a);
                        CHECK(d->bodies[l].alpha == staged.bodies[l].alpha);
                    }
                }
                if (b.ok()) {
                    CHECK(fused.x == staged.x);
                    CHECK(fused.xd == staged.xd);
                    CHECK(fused.xdd == staged.xdd);
                }
            }
        }
    }
    CHECK(failures > 0);  // the comparison covered failing steps, not only ok ones
    CHECK(steps > 200);
}

TEST_CASE("misuse: a Data built for another plan with as many groups throws, never writes out of bounds")
{
    // The class-III six-bar's `motor` plan is crank{crank}, triad{ternary, l1, l2, l3}; its
    // `tilt` plan generic{ternary, l1, l2}, RRR{crank, l3}: two groups each.
    const Mechanism m = mech::triadMechanism().build();
    const ActuatorId motor[] = {m.actuatorId("motor")}, tilt[] = {m.actuatorId("tilt")};
    const Plan motorPlan = decompose(m, motor);
    const Plan tiltPlan = decompose(m, tilt);
    REQUIRE(motorPlan.groups.size() == tiltPlan.groups.size());
    Data tiltData(m, tiltPlan);
    const double x[] = {m.motion().coordinate(0, 0)}, xd[] = {1.0}, xdd[] = {0.0};
    const std::string why = fmt::format(
        "the Data was not built for this plan: group 0 ({}) has 3 rows and 3 unknowns, "
        "its workspace is 9×9",
        motorPlan.groups[0].label(m));
    CHECK_THROWS_WITH_AS(solveKinematics(m, motorPlan, tiltData, x, xd, xdd), ("solveKinematics: " + why).c_str(),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(solvePositions(m, motorPlan, tiltData, x), ("solvePositions: " + why).c_str(),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(solveVelocities(m, motorPlan, tiltData, xd), ("solveVelocities: " + why).c_str(),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(solveAccelerations(m, motorPlan, tiltData, xdd), ("solveAccelerations: " + why).c_str(),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(solveRates(m, motorPlan, tiltData, xd, xdd), ("solveRates: " + why).c_str(),
                         std::invalid_argument);
    // One group's solve with another group's workspace.
    std::array<std::span<const double>, 3> values{x, xd, xdd};
    double scale = -1.0;
    KinematicStage failed = KinematicStage::position;
    CHECK_THROWS_WITH_AS(
        solveGroupKinematics(m, motorPlan, 0, tiltData.bodies, tiltData.groups[0], values, KinematicStage::position,
                             KinematicStage::acceleration, x, scale, SolveOptions{}, failed),
        fmt::format("solveGroupKinematics: group 0 ({}) has 3 unknowns, its workspace is 9×9 ({} body "
                    "states for {} links)",
                    motorPlan.groups[0].label(m), m.links().size(), m.links().size())
            .c_str(),
        std::invalid_argument);
    // The Data of another mechanism (fewer links), and of a plan with other actuators.
    const Mechanism fourBar = mech::fourBar().build();
    const ActuatorId fourBarMotor[] = {fourBar.actuatorId("motor")};
    Data fourBarData(fourBar, decompose(fourBar, fourBarMotor));
    CHECK_THROWS_WITH_AS(solveKinematics(m, motorPlan, fourBarData, x, xd, xdd),
                         fmt::format("solveKinematics: the Data was not built for this plan: it holds {} body states "
                                     "for {} links",
                                     fourBar.links().size(), m.links().size())
                             .c_str(),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(actuatorRate(m, motor[0], fourBarData),
                         fmt::format("actuatorRate: the Data holds {} body states for {} links", fourBar.links().size(),
                                     m.links().size())
                             .c_str(),
                         std::invalid_argument);
    // The right Data still solves.
    Data motorData(m, motorPlan);
    CHECK(solveKinematics(m, motorPlan, motorData, x, xd, xdd).ok());
}
