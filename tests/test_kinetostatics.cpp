// Kinetostatics: a static hand calculation, group-by-group multipliers against one global
// group and against the independent Lagrange-multiplier reference, power balance, virtual
// power between actuators (cylinder, force, torque, slide), prismatic and slot reactions
// by hand, dead points, never NaN.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/dynamics/global.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"
#include "support/builder.hpp"
#include "support/fallback_log.hpp"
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

/// A loaded Grashof four-bar with several alternative actuators. Joint R is given as
/// [rocker, ground] to exercise reactions on ground.
Mechanism loadedFourBar(AnalysisMode mode = AnalysisMode::kinetostatic)
{
    const Vec2 P = 0.3 * Vec2(std::cos(deg(60)), std::sin(deg(60)));
    const Vec2 Q = circles(P, 0.9, Vec2(1, 0), 0.7, -1);
    const Vec2 C = 0.5 * (P + Q) + Vec2(0.05, 0.2);  // coupler point
    return test::MechanismBuilder("loaded four-bar")
        .point("O", 0, 0)
        .point("P", P.x(), P.y())
        .point("Q", Q.x(), Q.y())
        .point("R", 1, 0)
        .point("E", 0.5, -0.4)
        .point("C", C.x(), C.y())
        .point("S", 1.3, 0.6)
        .ground({"O", "R", "E", "S"})
        .link("crank", {"O", "P"}, 1.0)
        .link("coupler", {"P", "Q", "C"}, 2.0)
        .link("rocker", {"R", "Q"}, 1.5)
        .mass(1.5, 0.95, 0.3, 0.03)
        .revolute("O", "ground", "crank")
        .revolute("P", "crank", "coupler")
        .revolute("Q", "coupler", "rocker")
        .joint("R", JointType::revolute, "rocker", "ground", "R", Vec2(1, 0))
        .angle("motor", "O")
        .distance("cylinder", "E", "ground", "P", "crank")
        .force("hand", "coupler", "C", 0.2, 1.0)
        .forceAlong("pusher", "coupler", "C", "P", "Q", true)
        .torque("shaft", "rocker")
        .orientation("tilt", "coupler")
        .angle("knee", "Q")
        .pointForce("rocker", "Q", 0, -50)
        .pointForce("coupler", "C", 10, 5, true)
        .torqueLoad("rocker", 5)
        .spring("ground", "S", "coupler", "C", 800, 0.3, 4.0)
        .analysis(mode)
        .drive("motor", deg(60), deg(420), 37, 10.0, 3.0)
        .build();
}

/// Kinematics by the motor plan at crank angle x (continuation from `data`'s state).
Outcome solveAt(const Mechanism& m, const Plan& plan, Data& data, double x, double xd, double xdd)
{
    const double from = data.x[0];
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(x - from) / deg(5))));
    for (int i = 1; i <= n; ++i) {
        const Outcome o = solvePositions(m, plan, data, std::vector<double>{from + (x - from) * i / n});
        if (!o.ok()) return o;
    }
    return solveKinematics(m, plan, data, std::vector<double>{x}, std::vector<double>{xd}, std::vector<double>{xdd});
}

bool finite(const Reactions& f)
{
    for (const JointReaction& r : f.reactions)
        if (!std::isfinite(r.force.x()) || !std::isfinite(r.force.y()) || !std::isfinite(r.normal) ||
            !std::isfinite(r.moment))
            return false;
    for (double e : f.efforts)
        if (!std::isfinite(e)) return false;
    return true;
}

double reactionDifference(const std::vector<JointReaction>& a, const std::vector<JointReaction>& b, std::size_t joint)
{
    return (a[joint].force - b[joint].force).norm() + std::abs(a[joint].normal - b[joint].normal) +
           std::abs(a[joint].moment - b[joint].moment);
}

}  // namespace

TEST_CASE("static hand calculation: a crank holding its weight needs m·g·(L/2)·cos θ")
{
    const double L = 0.8, mass = 3.0, g = 9.81;
    const Mechanism m = test::MechanismBuilder("crank")
                            .point("O", 0, 0)
                            .point("A", L, 0)
                            .ground({"O"})
                            .link("crank", {"O", "A"}, mass)
                            .revolute("O", "ground", "crank")
                            .angle("motor", "O")
                            .analysis(AnalysisMode::statics)
                            .build();
    const Plan plan = handPlan(m, {"motor"}, {{"crank"}});
    Data data(m, plan);
    Reactions forces;
    for (double angle : {0.0, 30.0, 90.0, 135.0, 200.0, -60.0}) {
        INFO("angle ", angle);
        const double theta = deg(angle);
        REQUIRE(solveKinematics(m, plan, data, std::vector<double>{theta}, std::vector<double>{2.0},
                                std::vector<double>{5.0})
                    .ok());
        forces = solveReactions(m, plan, data.bodies, AnalysisMode::statics);
        REQUIRE(forces.outcome.ok());
        CHECK(forces.efforts[0] == doctest::Approx(mass * g * (L / 2) * std::cos(theta)));
        CHECK(forces.reactions[0].force.x() == doctest::Approx(0.0).scale(1.0));
        CHECK(forces.reactions[0].force.y() == doctest::Approx(mass * g));
        CHECK(forces.reactions[0].moment == 0.0);
        // With inertia: ground force = m a_G − m g, torque = I_O α + m g (L/2) cos θ.
        forces = solveReactions(m, plan, data.bodies, AnalysisMode::kinetostatic);
        REQUIRE(forces.outcome.ok());
        const double omega = 2.0, alpha = 5.0;
        const Vec2 aG = (L / 2) * (alpha * Vec2(-std::sin(theta), std::cos(theta)) -
                                   omega * omega * Vec2(std::cos(theta), std::sin(theta)));
        CHECK(forces.efforts[0] == doctest::Approx(mass * L * L / 3 * alpha + mass * g * (L / 2) * std::cos(theta)));
        CHECK(forces.reactions[0].force.x() == doctest::Approx(mass * aG.x()).scale(1.0));
        CHECK(forces.reactions[0].force.y() == doctest::Approx(mass * aG.y() + mass * g));
        // kinematic mode: no loads at all
        forces = solveReactions(m, plan, data.bodies, AnalysisMode::kinematic);
        REQUIRE(forces.outcome.ok());
        CHECK(forces.efforts[0] == 0.0);
    }
}

TEST_CASE("loads by hand: a spring with damping pulls, a following force turns with its link")
{
    // Crank O–A along x; spring from ground S = (1, 1) to A (rest 0.5, k = 100, c = 4);
    // a force of (3, 0) at A turning with the crank.
    const Mechanism m = test::MechanismBuilder("spring")
                            .point("O", 0, 0)
                            .point("A", 1, 0)
                            .point("S", 1, 1)
                            .ground({"O", "S"})
                            .link("crank", {"O", "A"})
                            .revolute("O", "ground", "crank")
                            .angle("motor", "O")
                            .spring("ground", "S", "crank", "A", 100, 0.5, 4)
                            .pointForce("crank", "A", 3, 0, true)
                            .analysis(AnalysisMode::statics)
                            .build();
    const Plan plan = handPlan(m, {"motor"}, {{"crank"}});
    Data data(m, plan);
    Reactions forces;
    // As drawn, turning at ω = 2: |SA| = 1, d|SA|/dt = −ω (A moves up, towards S): T = 50 − 8.
    REQUIRE(solveKinematics(m, plan, data, std::vector<double>{0.0}, std::vector<double>{2.0}, std::vector<double>{0.0})
                .ok());
    forces = solveReactions(m, plan, data.bodies, AnalysisMode::statics);
    REQUIRE(forces.outcome.ok());
    CHECK(forces.wrenches[1].force.x() == doctest::Approx(3.0));
    CHECK(forces.wrenches[1].force.y() == doctest::Approx(42.0));  // pulled up towards S
    CHECK(forces.wrenches[1].moment == doctest::Approx(42.0));
    CHECK(forces.efforts[0] == doctest::Approx(-42.0));
    CHECK(forces.reactions[0].force.x() == doctest::Approx(-3.0));
    CHECK(forces.reactions[0].force.y() == doctest::Approx(-42.0));
    // At 90°: A = (0, 1), the spring is horizontal with length 1; the force (3, 0) turned is (0, 3).
    REQUIRE(
        solveKinematics(m, plan, data, std::vector<double>{kPi / 2}, std::vector<double>{0.0}, std::vector<double>{0.0})
            .ok());
    forces = solveReactions(m, plan, data.bodies, AnalysisMode::statics);
    REQUIRE(forces.outcome.ok());
    CHECK(forces.wrenches[1].force.x() == doctest::Approx(50.0 + 0.0));
    CHECK(forces.wrenches[1].force.y() == doctest::Approx(3.0));
    CHECK(forces.wrenches[1].moment == doctest::Approx(-50.0));  // (0,1)×(50,3) = −50
    CHECK(forces.efforts[0] == doctest::Approx(50.0));
}

TEST_CASE("group-by-group multipliers equal one global group and the Lagrange reference")
{
    const Mechanism m = loadedFourBar();
    const Plan motion = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    Data data(m, motion);
    struct Alternative {
        std::vector<std::string> actuators;
        std::vector<std::vector<std::string>> groups;
    };
    const std::vector<Alternative> alternatives{
        {{"motor"}, {{"crank"}, {"coupler", "rocker"}}}, {{"cylinder"}, {{"crank"}, {"coupler", "rocker"}}},
        {{"tilt"}, {{"crank", "coupler", "rocker"}}},    {{"hand"}, {{"crank", "coupler", "rocker"}}},
        {{"shaft"}, {{"rocker"}, {"crank", "coupler"}}}, {{"knee"}, {{"crank", "coupler", "rocker"}}},
    };
    int compared = 0;
    for (double angle = 60; angle < 420; angle += 35) {
        REQUIRE(solveAt(m, motion, data, deg(angle), 10.0, 3.0).ok());
        for (const Alternative& alternative : alternatives) {
            INFO("angle ", angle, " actuator ", alternative.actuators[0]);
            const Plan plan = handPlan(m, alternative.actuators, alternative.groups);
            std::vector<std::string> all;
            for (const auto& g : alternative.groups) all.insert(all.end(), g.begin(), g.end());
            const Plan global = handPlan(m, alternative.actuators, {all});
            Reactions a, b;
            a = solveReactions(m, plan, data.bodies, m.analysis());
            Outcome oa = a.outcome;
            if (status(oa) == "dead-point") continue;  // e.g. the cylinder through O
            REQUIRE_MESSAGE(oa.ok(), describe(oa));
            b = solveReactions(m, global, data.bodies, m.analysis());
            REQUIRE(b.outcome.ok());
            GlobalSolution reference;
            REQUIRE(globalMultipliers(m, plan.actuators, data.bodies, m.analysis(), reference).ok());
            const double scale = std::max(1.0, reference.multipliers.cwiseAbs().maxCoeff());
            CHECK(a.efforts[0] == doctest::Approx(reference.efforts[0]).epsilon(1e-9).scale(1.0));
            for (std::size_t j = 0; j < m.joints().size(); ++j) {
                CHECK(reactionDifference(a.reactions, reference.reactions, j) <= 1e-9 * scale);
                CHECK(reactionDifference(a.reactions, b.reactions, j) <= 1e-9 * scale);
            }
            CHECK(finite(a));
            ++compared;
        }
    }
    CHECK(compared >= 60);
}

TEST_CASE("power balance: Σ effort·rate + Σ wrench·twist = 0")
{
    for (AnalysisMode mode : {AnalysisMode::kinetostatic, AnalysisMode::statics}) {
        const Mechanism m = loadedFourBar(mode);
        const Plan plan = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
        Data data(m, plan);
        Reactions forces;
        std::vector<Wrench> wrenches;
        for (double angle = 60; angle < 420; angle += 25) {
            INFO("angle ", angle);
            REQUIRE(solveAt(m, plan, data, deg(angle), -7.0, 40.0).ok());
            forces = solveReactions(m, plan, data.bodies, mode);
            REQUIRE(forces.outcome.ok());
            bodyWrenches(m, data.bodies, mode, wrenches);
            double power = forces.efforts[0] * actuatorRate(m, plan.actuators[0], data);
            double magnitude = std::abs(power);
            for (std::size_t l = 1; l < wrenches.size(); ++l) {
                const double p = wrenches[l].force.dot(data.bodies[l].v) + wrenches[l].moment * data.bodies[l].omega;
                power += p;
                magnitude += std::abs(p);
            }
            CHECK(std::abs(power) <= 1e-9 * magnitude);
            CHECK(magnitude > 1.0);
        }
    }
}

TEST_CASE("virtual power: the cylinder, the hand and the shaft give the motor's power")
{
    const Mechanism m = loadedFourBar();
    const Plan motor = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    const Plan cylinder = handPlan(m, {"cylinder"}, {{"crank"}, {"coupler", "rocker"}});
    const Plan hand = handPlan(m, {"pusher"}, {{"crank", "coupler", "rocker"}});
    const Plan shaft = handPlan(m, {"shaft"}, {{"rocker"}, {"crank", "coupler"}});
    Data data(m, motor);
    Reactions fm, fc, fh, fs;
    int compared = 0;
    for (double angle = 62; angle < 420; angle += 20) {
        INFO("angle ", angle);
        REQUIRE(solveAt(m, motor, data, deg(angle), 10.0, 3.0).ok());
        fm = solveReactions(m, motor, data.bodies, m.analysis());
        REQUIRE(fm.outcome.ok());
        const double motorPower = fm.efforts[0] * 10.0;
        const double rho = actuatorRate(m, m.actuatorId("cylinder"), data);
        fc = solveReactions(m, cylinder, data.bodies, m.analysis());
        REQUIRE(fc.outcome.ok());
        CHECK(fc.efforts[0] == doctest::Approx(motorPower / rho).epsilon(1e-9));
        // the reactions of P, Q, R do not depend on which of the two drives the crank; O's do
        for (const char* joint : {"P", "Q", "R"}) {
            const std::size_t j = m.jointId(joint).index();
            CHECK(reactionDifference(fm.reactions, fc.reactions, j) <= 1e-9 * (1.0 + fm.reactions[j].force.norm()));
        }
        CHECK(reactionDifference(fm.reactions, fc.reactions, m.jointId("O").index()) > 1e-3);
        const double pushRate = actuatorRate(m, m.actuatorId("pusher"), data);
        if (std::abs(pushRate) > 0.05) {
            fh = solveReactions(m, hand, data.bodies, m.analysis());
            REQUIRE(fh.outcome.ok());
            CHECK(fh.efforts[0] == doctest::Approx(motorPower / pushRate).epsilon(1e-9));
            ++compared;
        }
        const double rockerRate = data.body(m.linkId("rocker")).omega;
        if (std::abs(rockerRate) > 0.05) {
            fs = solveReactions(m, shaft, data.bodies, m.analysis());
            REQUIRE(fs.outcome.ok());
            CHECK(fs.efforts[0] == doctest::Approx(motorPower / rockerRate).epsilon(1e-9));
        }
    }
    CHECK(compared > 10);
}

TEST_CASE("a closed-form plan gives the numeric reactions, its program the crank and RRR kernels")
{
    const Mechanism m = loadedFourBar();
    const test::FallbackLog fallbacks;
    const Plan numeric = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    Plan closed = numeric;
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
    const Program program = compile(m, closed);
    CHECK(toString(program.kernel(0)) == "crank");
    CHECK(toString(program.kernel(1)) == "RRR");
    Data data(m, numeric);
    Reactions a, b;
    for (double angle = 60; angle < 420; angle += 40) {
        REQUIRE(solveAt(m, numeric, data, deg(angle), 10.0, 3.0).ok());
        a = solveReactions(m, numeric, data.bodies, m.analysis());
        REQUIRE(a.outcome.ok());
        b = solveReactions(m, closed, data.bodies, m.analysis());
        const Outcome outcome = b.outcome;
        REQUIRE_MESSAGE(outcome.ok(), describe(outcome));
        double scale = 1.0;
        for (const JointReaction& r : a.reactions) scale = std::max(scale, r.force.norm());
        for (std::size_t j = 0; j < m.joints().size(); ++j)
            CHECK(reactionDifference(a.reactions, b.reactions, j) <= 1e-9 * scale);
        CHECK(a.efforts[0] == doctest::Approx(b.efforts[0]).epsilon(1e-9).scale(scale));
    }
    CHECK(fallbacks.count() == 0);
}

TEST_CASE("slider-crank: piston force by virtual power, guide normal and couple by hand")
{
    const double xB = 0.1 + std::sqrt(0.16 - 0.0225);
    const Vec2 offset(0.1, 0.05);  // slider point S, off the pin
    const Mechanism m = test::MechanismBuilder("slider-crank")
                            .point("O", 0, 0)
                            .point("A", 0.1, 0.15)
                            .point("B", xB, 0)
                            .point("S", xB + offset.x(), offset.y())
                            .ground({"O"})
                            .link("crank", {"O", "A"})
                            .link("rod", {"A", "B"})
                            .link("slider", {"B", "S"})
                            .revolute("O", "ground", "crank")
                            .revolute("A", "crank", "rod")
                            .revolute("B", "rod", "slider")
                            .prismatic("guide", "ground", "slider", "B", 1, 0)
                            .angle("motor", "O")
                            .slide("piston", "guide")
                            .pointForce("slider", "S", -100, 30)
                            .analysis(AnalysisMode::statics)
                            .drive("motor", 0, 1, 2)
                            .build();
    const Plan byCrank = handPlan(m, {"motor"}, {{"crank"}, {"rod", "slider"}});
    const Plan byPiston = handPlan(m, {"piston"}, {{"slider"}, {"crank", "rod"}});
    Data data(m, byCrank);
    Reactions fc, fp;
    const Vec2 F(-100, 30);
    for (double angle = 70; angle < 400; angle += 30) {
        INFO("angle ", angle);
        REQUIRE(solveAt(m, byCrank, data, deg(angle), 1.0, 0.0).ok());
        fc = solveReactions(m, byCrank, data.bodies, AnalysisMode::statics);
        REQUIRE(fc.outcome.ok());
        const BodyState& slider = data.body(m.linkId("slider"));
        // virtual power: τ ω = −F·v_S
        CHECK(fc.efforts[0] == doctest::Approx(-F.dot(slider.v)).epsilon(1e-9));
        // massless rod: a two-force member along A→B; the guide takes the rest
        const Vec2 A = data.body(m.linkId("rod")).r;
        const Vec2 B = slider.r;
        const Vec2 u = (B - A).normalized();
        const double rodForce = -F.x() / u.x();  // on the slider, along u: horizontal balance
        const JointReaction& guide = fc.reactions[m.jointId("guide").index()];
        CHECK(guide.force.x() == doctest::Approx(0.0).scale(1.0));
        CHECK(guide.normal == doctest::Approx(-(F.y() + rodForce * u.y())));
        CHECK(guide.force.y() == doctest::Approx(guide.normal));
        CHECK(guide.moment == doctest::Approx(-cross(offset, F)));
        // the pin B carries the rod force (by rod on slider)
        const JointReaction& pin = fc.reactions[m.jointId("B").index()];
        CHECK((pin.force - rodForce * u).norm() <= 1e-9);
        CHECK(pin.moment == 0.0);
        CHECK(pin.normal == 0.0);
        // the piston holding the same load: its force along the axis, by virtual power
        const double stroke = slider.v.x();
        if (std::abs(stroke) > 0.05) {
            fp = solveReactions(m, byPiston, data.bodies, AnalysisMode::statics);
            REQUIRE(fp.outcome.ok());
            CHECK(fp.efforts[0] == doctest::Approx(fc.efforts[0] * 1.0 / stroke).epsilon(1e-9));
        }
    }
}

TEST_CASE("slot: a frictionless slot pushes only along its normal")
{
    const Vec2 axis = (Vec2(0.2, 0.1) - Vec2(0.0, -0.5)).normalized();  // the slot of mech::slottedLever()
    const Mechanism m = mech::slottedLever().torque("leverMotor", "lever").pointForce("lever", "D", 20, -10).build();
    const Plan plan = handPlan(m, {"motor"}, {{"crank"}, {"lever"}});
    const Plan lever = handPlan(m, {"leverMotor"}, {{"lever"}, {"crank"}});
    Data data(m, plan);
    Reactions forces, other;
    for (double angle = 30; angle < 390; angle += 30) {
        INFO("angle ", angle);
        REQUIRE(solveAt(m, plan, data, deg(angle), 3.0, 1.0).ok());
        forces = solveReactions(m, plan, data.bodies, m.analysis());
        REQUIRE(forces.outcome.ok());
        const JointReaction& slot = forces.reactions[m.jointId("slot").index()];
        const Vec2 along = data.body(m.linkId("lever")).turn(axis);
        CHECK(slot.force.dot(along) == doctest::Approx(0.0).scale(1.0));
        CHECK(std::abs(slot.normal) == doctest::Approx(slot.force.norm()));
        CHECK(slot.moment == 0.0);
        // the lever motor: virtual power
        other = solveReactions(m, lever, data.bodies, m.analysis());
        REQUIRE(other.outcome.ok());
        CHECK(other.efforts[0] ==
              doctest::Approx(forces.efforts[0] * 3.0 / data.body(m.linkId("lever")).omega).epsilon(1e-9));
    }
}

TEST_CASE("dead points of a force plan are reported, never NaN")
{
    const Mechanism m = loadedFourBar();
    const Plan motor = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    const Plan cylinder = handPlan(m, {"cylinder"}, {{"crank"}, {"coupler", "rocker"}});
    Data data(m, motor);
    Reactions forces;
    // The cylinder E→P passes through O: its rate vanishes.
    const double dead = std::atan2(0.4, -0.5);  // crank pointing away from E
    REQUIRE(solveAt(m, motor, data, dead, 10.0, 0.0).ok());
    forces = solveReactions(m, cylinder, data.bodies, m.analysis());
    Outcome outcome = forces.outcome;
    CHECK(status(outcome) == "dead-point");
    CHECK(outcome.measureName == std::string("rcond"));
    CHECK(outcome.measure < 1e-7);
    CHECK(finite(forces));
    // Slightly off the dead point: large but finite and consistent with virtual power.
    REQUIRE(solveAt(m, motor, data, dead + 1e-3, 10.0, 0.0).ok());
    Reactions fm;
    fm = solveReactions(m, motor, data.bodies, m.analysis());
    REQUIRE(fm.outcome.ok());
    forces = solveReactions(m, cylinder, data.bodies, m.analysis());
    outcome = forces.outcome;
    REQUIRE(outcome.ok());
    CHECK(forces.efforts[0] ==
          doctest::Approx(fm.efforts[0] * 10.0 / actuatorRate(m, m.actuatorId("cylinder"), data)).epsilon(1e-6));

    // A piston-driven slider-crank at top dead centre: the crank–rod group is singular
    // while the motion (by the crank) is regular: the piston's dead point.
    const auto sliderCrank = [](const char* by) { return mech::deadCentreSliderCrank(by).build(); };
    const Mechanism sc = sliderCrank("motor");
    const Plan scMotor = handPlan(sc, {"motor"}, {{"crank"}, {"rod", "slider"}});
    const Plan scPiston = handPlan(sc, {"piston"}, {{"slider"}, {"crank", "rod"}});
    Data scData(sc, scMotor);
    REQUIRE(solveAt(sc, scMotor, scData, 0.0, 2.0, 0.0).ok());
    Reactions scForces;
    scForces = solveReactions(sc, scPiston, scData.bodies, AnalysisMode::kinetostatic);
    outcome = scForces.outcome;
    CHECK(status(outcome) == "dead-point");
    CHECK(finite(scForces));
    // With the piston as the motion, the same configuration is a singularity of the motion itself.
    const Mechanism pistonDriven = sliderCrank("piston");
    scForces = solveReactions(pistonDriven, scPiston, scData.bodies, AnalysisMode::kinetostatic);
    outcome = scForces.outcome;
    CHECK(status(outcome) == "singular");
    CHECK(finite(scForces));
}

TEST_CASE("a hand-built plan that leaves links out: their joints carry no reaction")
{
    const Mechanism m = loadedFourBar();
    const Plan full = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    Data data(m, full);
    REQUIRE(solveAt(m, full, data, deg(75), -7.0, 40.0).ok());
    Plan crankOnly = full;
    crankOnly.groups.pop_back();  // coupler and rocker in no group: their reactions are not solved
    const Reactions forces = solveReactions(m, crankOnly, data.bodies, m.analysis());
    REQUIRE(forces.outcome.ok());
    CHECK(finite(forces));
    CHECK(forces.reactions[m.jointId("O").index()].force.norm() > 1.0);
    for (const char* name : {"P", "Q", "R"}) {
        INFO(name);
        CHECK(forces.reactions[m.jointId(name).index()].force.norm() == 0.0);
    }
}

TEST_CASE("misuse: solveReactions with body states of another mechanism")
{
    const Mechanism m = loadedFourBar();
    const Plan motor = handPlan(m, {"motor"}, {{"crank"}, {"coupler", "rocker"}});
    const std::vector<BodyState> tooFew(m.links().size() - 1);
    CHECK_THROWS_WITH_AS(
        solveReactions(m, motor, tooFew, m.analysis()),
        fmt::format("solveReactions: {} body states for {} links", tooFew.size(), m.links().size()).c_str(),
        std::invalid_argument);
}
