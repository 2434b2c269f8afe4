// The paper's claims, measured: the same motion under several actuators, reactions at
// non-conditioning joints coincide, conditioning ones differ, efforts agree by virtual
// power, dead points are flagged.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "dyad/assur/kinematics.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "support/mechanisms.hpp"
#include "support/model_texts.hpp"

using namespace dyad;
namespace mech = dyad::test::mechanisms;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::size_t setIndex(const Mechanism& m, const Analysis& a, const std::string& name)
{
    for (std::size_t s = 0; s < a.sets.size(); ++s)
        if (a.sets[s].name == name) return s;
    FAIL("no actuator set " << name << " in the analysis of " << m.name());
    return 0;
}

const PairComparison& pairOf(const Mechanism& m, const Analysis& a, const std::string& x, const std::string& y)
{
    const std::size_t i = setIndex(m, a, x), j = setIndex(m, a, y);
    for (const PairComparison& p : a.pairs)
        if ((p.first == i && p.second == j) || (p.first == j && p.second == i)) return p;
    FAIL("no pair " << x << "~" << y);
    return a.pairs.front();
}

double difference(const Mechanism& m, const PairComparison& pair, const std::string& joint)
{
    return pair.maxDifference[m.jointId(joint).index()];
}

bool predictedDifferent(const Mechanism& m, const PairComparison& pair, const std::string& joint)
{
    const JointId j = m.jointId(joint);
    return std::find(pair.predictedConditioning.begin(), pair.predictedConditioning.end(), j) !=
           pair.predictedConditioning.end();
}

void requireAllStepsSolved(const Analysis& a)
{
    for (const AnalysisStep& s : a.steps) {
        REQUIRE(s.kinematics.ok());
        for (const ForceStep& f : s.forces) REQUIRE(f.outcome.ok());
    }
}

/// The four-bar of Fig. 2 with a Grashof geometry and a motion that avoids the
/// cylinder's dead points.
Mechanism fourBarFig2()
{
    MechanismSpec spec = mech::fourBar().spec();
    for (Point& p : spec.points)
        if (p.name == "Q") p.position = Vec2(0.9, 0.65);
    spec.motion.drivers[0].from = 20 * kDeg;
    spec.motion.drivers[0].to = 140 * kDeg;
    spec.motion.drivers[0].speed = 10.0;
    spec.motion.drivers[0].acceleration = 4.0;
    spec.motion.steps = 25;
    return Mechanism(spec);
}

}  // namespace

TEST_CASE("paper Fig. 2: actuators on the crank change only the reaction at O")
{
    const Mechanism m = fourBarFig2();
    AnalysisOptions options;
    options.only = {m.actuatorId("cylinder"), m.actuatorId("shaft")};
    const Analysis a = analyze(m, options);
    requireAllStepsSolved(a);
    for (const char* other : {"cylinder", "shaft"}) {
        CAPTURE(other);
        const PairComparison& pair = pairOf(m, a, "motor", other);
        for (const char* joint : {"P", "Q", "R"}) {
            CAPTURE(joint);
            CHECK_FALSE(predictedDifferent(m, pair, joint));
            CHECK(difference(m, pair, joint) <= 1e-9 * pair.scale);
        }
        CHECK(predictedDifferent(m, pair, "O"));
    }
    // The cylinder pushes along A–P: the reaction at O must change; a torque on the crank
    // from ground is the motor's torque, so O is "conditioning but equal" for motor~shaft.
    CHECK(difference(m, pairOf(m, a, "motor", "cylinder"), "O") > 1e-3 * pairOf(m, a, "motor", "cylinder").scale);
    CHECK(difference(m, pairOf(m, a, "motor", "shaft"), "O") <= 1e-9 * pairOf(m, a, "motor", "shaft").scale);
}

TEST_CASE("paper Fig. 3: actuators on the coupler change the reaction at R")
{
    const Mechanism m = fourBarFig2();
    AnalysisOptions options;
    options.only = {m.actuatorId("tilt"), m.actuatorId("push")};
    const Analysis a = analyze(m, options);
    requireAllStepsSolved(a);
    const PairComparison& pair = pairOf(m, a, "tilt", "push");
    for (const char* joint : {"O", "P", "Q", "R"}) CHECK(predictedDifferent(m, pair, joint));
    CHECK(difference(m, pair, "R") > 1e-3 * pair.scale);
}

TEST_CASE("ping-pong table (paper Fig. 4-6): S, T, O invariant; R, O', Q depend on the actuator")
{
    MechanismSpec spec = mech::pingPongTable().spec();
    spec.analysis = AnalysisMode::statics;  // the paper's quasi-static closing
    const Mechanism m(spec);
    const Analysis a = analyze(m);
    requireAllStepsSolved(a);
    const PairComparison& pair = pairOf(m, a, "tilt", "hand");
    for (const char* joint : {"S", "T", "O"}) {
        CAPTURE(joint);
        CHECK_FALSE(predictedDifferent(m, pair, joint));
        CHECK(difference(m, pair, joint) <= 1e-9 * pair.scale);
    }
    for (const char* joint : {"R", "O'", "Q"}) {
        CAPTURE(joint);
        CHECK(predictedDifferent(m, pair, joint));
        CHECK(difference(m, pair, joint) > 1e-6 * pair.scale);
    }
}

TEST_CASE("virtual power: the converted effort equals the force actuator solved directly (paper eq. 8)")
{
    MechanismSpec spec = mech::pingPongTable().spec();
    spec.analysis = AnalysisMode::statics;
    const Mechanism m(spec);
    const Analysis a = analyze(m);
    const std::size_t tilt = setIndex(m, a, "tilt"), hand = setIndex(m, a, "hand");
    for (const AnalysisStep& step : a.steps) {
        REQUIRE(step.forces[tilt].efforts[0]);
        REQUIRE(step.forces[hand].efforts[0]);
        const auto converted = convertEffort(*step.forces[tilt].efforts[0], step.forces[tilt].rateRatios[0],
                                             step.forces[hand].rateRatios[0]);
        REQUIRE(converted);
        CHECK(*converted == doctest::Approx(*step.forces[hand].efforts[0]).epsilon(1e-9));
        REQUIRE(step.forces[hand].virtualPowerResidual);
        CHECK(*step.forces[hand].virtualPowerResidual < 1e-9);
    }
    // Fig. 2 in kinetostatics (speed and acceleration): the cylinder's force is T·ω/ρ̇.
    const Mechanism four = fourBarFig2();
    const Analysis b = analyze(four);
    const std::size_t motor = setIndex(four, b, "motor"), cylinder = setIndex(four, b, "cylinder");
    for (const AnalysisStep& step : b.steps) {
        const auto converted = convertEffort(*step.forces[motor].efforts[0], 1.0, step.forces[cylinder].rateRatios[0]);
        REQUIRE(converted);
        CHECK(*converted == doctest::Approx(*step.forces[cylinder].efforts[0]).epsilon(1e-9));
    }
}

TEST_CASE("convertEffort reports a dead point instead of a huge number")
{
    CHECK_FALSE(convertEffort(10.0, 1.0, 0.0));
    CHECK_FALSE(convertEffort(10.0, 1.0, 1e-12));
    REQUIRE(convertEffort(10.0, 2.0, 4.0));
    CHECK(*convertEffort(10.0, 2.0, 4.0) == doctest::Approx(5.0));
}

TEST_CASE("quick-return: the slot's reaction differs between the crank motor and the lever motor")
{
    MechanismSpec spec = mech::quickReturn().spec();
    spec.motion.steps = 13;
    spec.motion.drivers[0].to = spec.motion.drivers[0].from + 1.0;
    const Mechanism m(spec);
    const Analysis a = analyze(m);
    requireAllStepsSolved(a);
    const PairComparison& pair = pairOf(m, a, "motor", "leverMotor");
    CHECK(predictedDifferent(m, pair, "slot"));
    CHECK(difference(m, pair, "slot") > 1e-3 * pair.scale);
    for (const char* joint : {"C", "D", "guide"}) {
        CAPTURE(joint);
        CHECK_FALSE(predictedDifferent(m, pair, joint));
        CHECK(difference(m, pair, joint) <= 1e-9 * pair.scale);
    }
}

TEST_CASE("a static sweep of a counterweighted arm reproduces the hand calculation")
{
    // Arm pivoted at O: a 2 kg load at P (0.5 m out) and a 3 kg counterweight at C (0.2 m
    // behind), massless arm. Holding torque T = g·(m_P·x_P + m_C·x_C) (moment balance about O).
    test::MechanismBuilder b("counterweighted arm");
    b.point("O", 0, 0).point("P", 0.5, 0).point("C", -0.2, 0).ground({"O"});
    b.link("arm", {"O", "P", "C"}).revolute("O", "ground", "arm").angle("motor", "O");
    b.pointForce("arm", "P", 0, -2 * 9.81).pointForce("arm", "C", 0, -3 * 9.81);
    b.drive("motor", -60 * kDeg, 60 * kDeg, 13, 0.0).analysis(AnalysisMode::statics);
    const Mechanism m = b.build();
    const Analysis a = analyze(m);
    requireAllStepsSolved(a);
    for (const AnalysisStep& step : a.steps) {
        const double theta = step.coordinates[0];
        const double expected = 9.81 * (2 * 0.5 * std::cos(theta) + 3 * (-0.2) * std::cos(theta));
        CHECK(*step.forces[0].efforts[0] == doctest::Approx(expected).epsilon(1e-12));
        // The pivot carries the whole weight.
        CHECK(step.forces[0].reactions[0].force.y() == doctest::Approx(5 * 9.81).epsilon(1e-12));
    }
}

TEST_CASE("methods agree: plan, numeric and global give the same efforts and reactions")
{
    const Mechanism m = fourBarFig2();
    const Analysis plan = analyze(m, {Method::plan, {}});
    const Analysis numeric = analyze(m, {Method::numeric, {}});
    const Analysis global = analyze(m, {Method::global, {}});
    REQUIRE(plan.steps.size() == global.steps.size());
    for (std::size_t k = 0; k < plan.steps.size(); ++k) {
        for (std::size_t s = 0; s < plan.sets.size(); ++s) {
            const ForceStep& p = plan.steps[k].forces[s];
            for (const Analysis* other : {&numeric, &global}) {
                const ForceStep& o = other->steps[k].forces[s];
                REQUIRE(p.efforts[0]);
                REQUIRE(o.efforts[0]);
                CHECK(*p.efforts[0] == doctest::Approx(*o.efforts[0]).epsilon(1e-9));
                for (std::size_t j = 0; j < m.joints().size(); ++j) {
                    const double scale = 1.0 + p.reactions[j].force.norm();
                    CHECK((p.reactions[j].force - o.reactions[j].force).norm() <= 1e-9 * scale);
                }
            }
        }
    }
}

TEST_CASE("a two-DOF five-bar is analysed with both motors together")
{
    const Mechanism m = mech::fiveBar().build();
    const Analysis a = analyze(m);
    requireAllStepsSolved(a);
    REQUIRE(a.sets.size() >= 1);
    CHECK(a.sets[0].actuators.size() == 2);
    CHECK(a.steps.size() == 11);
}

// ---------------------------------------------------------------------------------------
// n DOF: actuator sets, the virtual-power conversion τ2 = (∂x2/∂x1)^{−T}·τ1 and the pair
// rule for sets (docs/theory.md).

namespace {

/// The five-bar (2 DOF, motors m1 at O1 and m4 at O5) with a cylinder `cyl` from ground
/// point G to C on crank4 and an elbow motor (relative angle at A). With `hangingDyad`, a
/// dyad D–E–F hangs off crank1 (D on crank1, F on ground) and a rocker motor mF drives it
/// at F. With deadStep ≥ 0, G lies on the line O5–C of that step: the cylinder is at a dead
/// point there.
Mechanism fiveBarVariant(bool hangingDyad, int deadStep = -1)
{
    const int steps = 11;
    const double a1 = std::atan2(0.4, 0.1), a4 = std::atan2(0.45, -0.1);
    Vec2 g(1.3, 0.9);
    if (deadStep >= 0) {
        const double theta = a4 - 0.3 * deadStep / (steps - 1);
        g = Vec2(1.0, 0.0) + 1.8 * std::hypot(0.1, 0.45) * Vec2(std::cos(theta), std::sin(theta));
    }
    test::MechanismBuilder b(hangingDyad ? "five-bar with a hanging dyad" : "five-bar with a cylinder");
    b.point("O1", 0, 0).point("O5", 1, 0).point("A", 0.1, 0.4).point("B", 0.5, 0.8).point("C", 0.9, 0.45);
    b.point("G", g.x(), g.y());
    if (hangingDyad) {
        b.point("D", 0.05, 0.2).point("E", -0.4, 0.4).point("F", -0.5, 0.0);
        b.ground({"O1", "O5", "G", "F"});
        b.link("crank1", {"O1", "A", "D"}, 1.0);
    }
    else {
        b.ground({"O1", "O5", "G"});
        b.link("crank1", {"O1", "A"}, 1.0);
    }
    b.link("link2", {"A", "B"}, 1.0).link("link3", {"C", "B"}, 1.5).link("crank4", {"O5", "C"}, 0.8);
    b.revolute("O1", "ground", "crank1").revolute("A", "crank1", "link2").revolute("B", "link2", "link3");
    b.revolute("C", "link3", "crank4").revolute("O5", "ground", "crank4");
    if (hangingDyad) {
        b.link("link5", {"D", "E"}, 0.7).link("link6", {"F", "E"}, 0.5);
        b.revolute("D", "crank1", "link5").revolute("E", "link5", "link6").revolute("F", "ground", "link6");
    }
    b.angle("m1", "O1").angle("m4", "O5").distance("cyl", "G", "ground", "C", "crank4");
    if (hangingDyad)
        b.angle("mF", "F");
    else
        b.angle("elbow", "A");
    b.drive("m1", a1, a1 + 0.3, steps, 1.0, 2.0).drive("m4", a4, a4 - 0.3, steps, -1.0, 0.5);
    b.gravity(0, -9.81).analysis(AnalysisMode::kinetostatic);
    return b.build();
}

double relativeDifference(double a, double b) { return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300}); }

}  // namespace

TEST_CASE("n DOF: the actuator sets are the motion set and every swap that still drives the mechanism")
{
    const Mechanism five = fiveBarVariant(false);
    const Analysis a = analyze(five);
    std::vector<std::string> names;
    for (const ActuatorSet& s : a.sets) names.push_back(s.name);
    // cyl for m1 leaves crank4 with two drivers and crank1 with none: not a set.
    CHECK(names == std::vector<std::string>{"m1+m4", "m1+cyl", "elbow+m4", "m1+elbow"});
    const Mechanism hanging = fiveBarVariant(true);
    names.clear();
    for (const ActuatorSet& s : analyze(hanging).sets) names.push_back(s.name);
    CHECK(names == std::vector<std::string>{"m1+m4", "m1+cyl", "mF+m4"});
}

TEST_CASE("n DOF virtual power: the converted efforts equal each set's own force plan, and power balances")
{
    for (bool hanging : {false, true}) {
        const Mechanism m = fiveBarVariant(hanging);
        CAPTURE(m.name());
        for (Method method : {Method::plan, Method::global}) {
            const std::string methodName(toString(method));
            CAPTURE(methodName);
            const Analysis a = analyze(m, {method, {}});
            requireAllStepsSolved(a);
            REQUIRE(a.sets.size() >= 3);
            Data rates(m, a.motionPlan);  // holds each step's bodies to read actual coordinate rates
            for (const AnalysisStep& step : a.steps) {
                std::copy(step.bodies.begin(), step.bodies.end(), rates.bodies.begin());
                // The motion set's power with the sweep's own rates (speeds 1 and −1 rad/s).
                double motionPower = 0.0, motionScale = 0.0;
                for (std::size_t k = 0; k < 2; ++k) {
                    const double term = *step.forces[0].efforts[k] * actuatorRate(m, a.sets[0].actuators[k], rates);
                    motionPower += term;
                    motionScale = std::max(motionScale, std::abs(term));
                }
                for (std::size_t s = 1; s < a.sets.size(); ++s) {
                    CAPTURE(a.sets[s].name);
                    const ForceStep& f = step.forces[s];
                    REQUIRE(f.efforts.size() == 2);
                    REQUIRE(f.convertedEfforts.size() == 2);
                    REQUIRE(f.rates.size() == 4);
                    double power = 0.0, scale = motionScale;
                    for (std::size_t k = 0; k < 2; ++k) {
                        REQUIRE(f.efforts[k]);
                        REQUIRE(f.convertedEfforts[k]);
                        // Conversion from the motion set vs the direct solve of this set's plan.
                        CHECK(relativeDifference(*f.convertedEfforts[k], *f.efforts[k]) <= 1e-9);
                        const double term = *f.efforts[k] * actuatorRate(m, a.sets[s].actuators[k], rates);
                        power += term;
                        scale = std::max(scale, std::abs(term));
                    }
                    CHECK(std::abs(power - motionPower) <= 1e-9 * scale);
                    REQUIRE(f.virtualPowerResidual);
                    CHECK(*f.virtualPowerResidual < 1e-9);
                    CHECK(f.rateConditioning > 1e-3);
                }
            }
        }
    }
}

TEST_CASE("1 DOF: the rate ratios analyze records (the sweep's velocities over the speed) are the unit-rate solve's")
{
    const Mechanism m = loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/fourbar.yaml");
    const ActuatorId cylinder = m.actuatorId("cylinder");
    for (Method method : {Method::plan, Method::numeric, Method::global}) {
        const std::string methodName(toString(method));
        CAPTURE(methodName);
        AnalysisOptions options;
        options.method = method;
        const Analysis a = analyze(m, options);
        REQUIRE(a.sets.size() == 2);
        REQUIRE(a.sets[1].actuators == std::vector<ActuatorId>{cylinder});
        Data state(m, a.motionPlan), buffer(m, a.motionPlan);
        Eigen::MatrixXd rates;
        std::size_t compared = 0;
        for (const AnalysisStep& step : a.steps) {
            CAPTURE(step.index);
            const std::vector<double> x(step.coordinates.begin(), step.coordinates.end());
            if (!step.kinematics.ok() || !solvePositions(m, a.motionPlan, state, x).ok()) continue;
            REQUIRE(actuatorRateMatrix(m, a.motionPlan, state, std::span(&cylinder, 1), buffer, rates).ok());
            const ForceStep f = step.forces[1];
            REQUIRE(f.rateRatios.size() == 1);
            CHECK(f.rateRatios[0] == doctest::Approx(rates(0, 0)).epsilon(1e-9));
            ++compared;
        }
        CHECK(compared == a.steps.size());
    }
}

TEST_CASE("n DOF: the rate matrix equals finite differences of the coordinates")
{
    const Mechanism m = fiveBarVariant(false);
    std::vector<ActuatorId> motion{m.actuatorId("m1"), m.actuatorId("m4")};
    const std::vector<ActuatorId> to{m.actuatorId("cyl"), m.actuatorId("elbow"), m.actuatorId("m1")};
    for (Method method : {Method::plan, Method::numeric, Method::global}) {
        const std::string methodName(toString(method));
        CAPTURE(methodName);
        const Plan plan = decompose(m, motion, method);
        Data state(m, plan), buffer(m, plan), probe(m, plan);
        const std::vector<double> x{std::atan2(0.4, 0.1) + 0.1, std::atan2(0.45, -0.1) - 0.2};
        REQUIRE(solvePositions(m, plan, state, x).ok());
        Eigen::MatrixXd rates;
        REQUIRE(actuatorRateMatrix(m, plan, state, to, buffer, rates).ok());
        REQUIRE(rates.rows() == 3);
        REQUIRE(rates.cols() == 2);
        const double h = 1e-6;
        for (std::size_t i = 0; i < 2; ++i) {
            std::vector<double> plus = x, minus = x;
            plus[i] += h;
            minus[i] -= h;
            std::vector<double> up, down;
            probe = state;
            REQUIRE(solvePositions(m, plan, probe, plus).ok());
            for (ActuatorId id : to) up.push_back(actuatorCoordinate(m, id, probe));
            probe = state;
            REQUIRE(solvePositions(m, plan, probe, minus).ok());
            for (ActuatorId id : to) down.push_back(actuatorCoordinate(m, id, probe));
            for (std::size_t k = 0; k < to.size(); ++k) {
                const double difference = (up[k] - down[k]) / (2 * h);
                CHECK(rates(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) ==
                      doctest::Approx(difference).epsilon(1e-6).scale(1.0));
            }
        }
        // The state's own velocities are left alone.
        for (std::size_t l = 0; l < state.bodies.size(); ++l) CHECK(state.bodies[l].omega == 0.0);
    }
}

TEST_CASE("n DOF pair rule: joints outside Down(S12) in both plans coincide, conditioning ones differ")
{
    const Mechanism m = fiveBarVariant(true);
    const Analysis a = analyze(m);
    requireAllStepsSolved(a);
    const auto predicted = [&](const PairComparison& pair) {
        std::vector<std::string> names;
        for (JointId j : pair.predictedConditioning) names.push_back(m.joint(j).name);
        return names;
    };
    // The cylinder for the motor on the same crank: only the crank's ground joint.
    CHECK(predicted(pairOf(m, a, "m1+m4", "m1+cyl")) == std::vector<std::string>{"O1", "O5"});
    // The rocker motor for the crank motor: the hanging dyad's loop too (crank1 is acted by
    // m1, link6 by mF: in each plan the group of the other's body uses the first).
    CHECK(predicted(pairOf(m, a, "m1+m4", "mF+m4")) == std::vector<std::string>{"O1", "O5", "D", "E", "F"});
    CHECK(predicted(pairOf(m, a, "m1+cyl", "mF+m4")) == std::vector<std::string>{"O1", "O5", "D", "E", "F"});
    for (const PairComparison& pair : a.pairs) {
        CAPTURE(a.sets[pair.first].name);
        CAPTURE(a.sets[pair.second].name);
        bool someDiffers = false;
        for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
            CAPTURE(m.joints()[j].name);
            if (predictedDifferent(m, pair, m.joints()[j].name))
                someDiffers = someDiffers || pair.maxDifference[j] > 1e-6 * pair.scale;
            else
                CHECK(pair.maxDifference[j] <= 1e-9 * pair.scale);
        }
        CHECK(someDiffers);
    }
    // Independently of maxDifference: the reactions at A, B, C of two sets at one step.
    const AnalysisStep& step = a.steps[7];
    const std::size_t x = setIndex(m, a, "m1+m4"), y = setIndex(m, a, "mF+m4");
    for (const char* joint : {"A", "B", "C"}) {
        const JointId j = m.jointId(joint);
        const Vec2 fx = step.forces[x].reactions[j.index()].force, fy = step.forces[y].reactions[j.index()].force;
        CHECK((fx - fy).norm() <= 1e-9 * (1.0 + fx.norm()));
    }
    const JointId d = m.jointId("D");
    CHECK((step.forces[x].reactions[d.index()].force - step.forces[y].reactions[d.index()].force).norm() > 1e-3);

    // The five-bar with a cylinder: the elbow acts on link2, so every group is conditioning.
    const Mechanism five = fiveBarVariant(false);
    const Analysis b = analyze(five);
    requireAllStepsSolved(b);
    const PairComparison& cylinder = pairOf(five, b, "m1+m4", "m1+cyl");
    for (const char* joint : {"A", "B", "C"}) {
        CAPTURE(joint);
        CHECK_FALSE(predictedDifferent(five, cylinder, joint));
        CHECK(difference(five, cylinder, joint) <= 1e-9 * cylinder.scale);
    }
    CHECK(difference(five, cylinder, "O5") > 1e-3 * cylinder.scale);
    const PairComparison& elbow = pairOf(five, b, "m1+m4", "m1+elbow");
    CHECK(elbow.predictedConditioning.size() == five.joints().size());
}

TEST_CASE("n DOF dead point: a singular rate matrix gives the dead-point value, not a huge number")
{
    // Rank one: the second actuator's rate follows the first.
    Eigen::MatrixXd singular(2, 2);
    singular << 1.0, 2.0, 0.5, 1.0;
    const std::vector<double> tau{3.0, -4.0};
    const EffortConversion dead = convertEfforts(tau, singular);
    CHECK((dead.outcome.status == StepStatus::deadPoint));
    CHECK(dead.outcome.measureName == "rate conditioning");
    CHECK(std::isfinite(dead.rateConditioning));
    CHECK(dead.rateConditioning < 1e-9);
    REQUIRE(dead.efforts.size() == 2);
    CHECK_FALSE(dead.efforts[0]);
    CHECK_FALSE(dead.efforts[1]);
    // Non-finite rates are a dead point too, never NaN.
    Eigen::MatrixXd infinite = Eigen::MatrixXd::Identity(2, 2);
    infinite(1, 0) = std::numeric_limits<double>::infinity();
    CHECK((convertEfforts(tau, infinite).outcome.status == StepStatus::deadPoint));
    CHECK(convertEfforts(tau, infinite).rateConditioning == 0.0);

    // A regular one against the hand solution of Rᵀ·τ2 = τ1.
    Eigen::MatrixXd rates(2, 2);
    rates << 2.0, 1.0, 0.0, 4.0;  // x2a = 2·x1a + x1b, x2b = 4·x1b
    const EffortConversion ok = convertEfforts(tau, rates);
    REQUIRE(ok.outcome.ok());
    // 2·τa = 3 → τa = 1.5; τa + 4·τb = −4 → τb = −1.375.
    CHECK(*ok.efforts[0] == doctest::Approx(1.5).epsilon(1e-14));
    CHECK(*ok.efforts[1] == doctest::Approx(-1.375).epsilon(1e-14));
    // The measure is dimensionless: a length coordinate with unit 0.01 m and a rate of 1e-5
    // m/rad is 1e-3 units per radian (regular); with unit 1 m it would be 1e-5.
    Eigen::MatrixXd slow(1, 1);
    slow << 1e-5;
    const std::vector<double> one{1.0}, unitFrom{1.0}, unitTo{0.01};
    CHECK(convertEfforts(one, slow, unitFrom, unitTo, 1e-4).outcome.ok());
    CHECK((convertEfforts(one, slow, {}, {}, 1e-4).outcome.status == StepStatus::deadPoint));
    // 1×1 equals the 1-DOF call.
    CHECK(*convertEfforts(std::vector<double>{10.0}, Eigen::MatrixXd::Constant(1, 1, 4.0)).efforts[0] ==
          doctest::Approx(*convertEffort(10.0, 1.0, 4.0)));
    CHECK_THROWS_AS((void)convertEfforts(tau, Eigen::MatrixXd::Identity(2, 3)), std::invalid_argument);
    CHECK_THROWS_AS((void)convertEfforts(std::vector<double>{1.0}, rates), std::invalid_argument);

    // In a sweep: the cylinder along O5–C at step 5 of the five-bar.
    const Mechanism m = fiveBarVariant(false, 5);
    const Analysis a = analyze(m);
    const std::size_t cyl = setIndex(m, a, "m1+cyl");
    int deadSteps = 0;
    for (std::size_t k = 0; k < a.steps.size(); ++k) {
        CAPTURE(k);
        const AnalysisStep& step = a.steps[k];
        REQUIRE(step.kinematics.ok());
        const ForceStep& f = step.forces[cyl];
        if (k == 5) {
            CHECK((f.outcome.status == StepStatus::deadPoint));
            CHECK(f.rateConditioning < 1e-6);
            CHECK(std::isfinite(f.rateConditioning));
            CHECK(std::isfinite(f.outcome.measure));
            for (std::size_t i = 0; i < 2; ++i) {
                CHECK_FALSE(f.efforts[i]);
                CHECK_FALSE(f.convertedEfforts[i]);
            }
        }
        deadSteps += f.outcome.status == StepStatus::deadPoint ? 1 : 0;
        if (k != 5) {
            CHECK(f.outcome.ok());
        }
        for (std::size_t s = 0; s < a.sets.size(); ++s)
            if (s != cyl) CHECK(step.forces[s].outcome.ok());
    }
    CHECK(deadSteps == 1);
}

TEST_CASE("a step that cannot assemble reports its prescribed coordinate, not where the sweep stopped")
{
    // The non-Grashof four-bar over a full turn: the crank cannot pass its toggles.
    const Mechanism m = mech::nonGrashofFourBar().drive("motor", 56.31 * kDeg, 416.31 * kDeg, 25, 2.0).build();
    const Analysis a = analyze(m);
    REQUIRE(a.steps.size() == 25);
    int failed = 0;
    for (int k = 0; k < 25; ++k) {
        const AnalysisStep& s = a.steps[static_cast<std::size_t>(k)];
        INFO("step ", k, ": ", describe(s.kinematics));
        REQUIRE(s.coordinates.size() == 1);
        CHECK(s.coordinates[0] == doctest::Approx(m.motion().coordinate(0, k)).epsilon(1e-15));
        CHECK(s.coordinates[0] == doctest::Approx((56.31 + 15.0 * k) * kDeg).epsilon(1e-12));
        if (!s.kinematics.ok()) ++failed;
    }
    CHECK(failed > 3);
}

namespace {

/// An offset slider-crank (crank 0.1 m, rod 0.35 m, the guide 0.05 m below the crank's
/// pivot) with a motor and a force on the piston along the guide: the piston's dead points
/// (crank and rod in line) fall at crank angles that are no step of a 5° sweep.
const char* const kOffsetSliderCrank = R"(
name: offset slider-crank
points: {O: [0, 0], P: [0, 0.1], B: [0.31622777, -0.05]}   # |PB| = 0.35
links:
  ground: {points: [O]}
  crank: {points: [O, P], mass: 0.5}
  rod: {points: [P, B], mass: 1.2}
  piston: {points: [B], mass: 0.8}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, rod]}
  B: {type: revolute, links: [rod, piston]}
  guide: {type: prismatic, links: [ground, piston], at: B, axis: [1, 0]}
actuators:
  motor: {type: angle, joint: O}
  piston: {type: slide, joint: guide}
motion: {by: motor, from: 90 deg, to: 450 deg, steps: 73, speed: 10 rad/s}
analysis: kinetostatic
loads:
  - {type: force, link: piston, at: B, value: [-1000, 0]}
)";

std::vector<const DeadPoint*> deadPointsOf(const Analysis& a, std::size_t set)
{
    std::vector<const DeadPoint*> found;
    for (const DeadPoint& d : a.deadPoints)
        if (d.set == set) found.push_back(&d);
    return found;
}

/// The dead point between two steps lies where the straight line through the rate ratios
/// of those steps crosses zero, and the steps bracket the exact angle.
void checkBetween(const Analysis& a, const DeadPoint& d, double exactAngle, double tolerance)
{
    REQUIRE(d.betweenSteps);
    REQUIRE(d.step + 1 < a.steps.size());
    const double r0 = a.steps[d.step].forces[d.set].rateRatios[0];
    const double r1 = a.steps[d.step + 1].forces[d.set].rateRatios[0];
    CHECK(r0 * r1 < 0.0);
    CHECK(d.measure == r0);
    CHECK(d.measureAfter == r1);
    CHECK(d.fraction == doctest::Approx(r0 / (r0 - r1)).epsilon(1e-14));
    CHECK(d.fraction > 0.0);
    CHECK(d.fraction < 1.0);
    const double x0 = a.steps[d.step].coordinates[0], x1 = a.steps[d.step + 1].coordinates[0];
    REQUIRE(d.coordinates.size() == 1);
    CHECK(d.coordinates[0] == doctest::Approx(x0 + d.fraction * (x1 - x0)).epsilon(1e-14));
    CHECK(x0 < exactAngle);
    CHECK(exactAngle < x1);
    CHECK(std::abs(d.coordinates[0] - exactAngle) < tolerance);
}

}  // namespace

TEST_CASE("dead points between steps: the offset slider-crank's piston force, located by interpolation")
{
    const Mechanism m = loadMechanismFromString(kOffsetSliderCrank, "offset.yaml");
    const Analysis a = analyze(m);
    const std::size_t motor = setIndex(m, a, "motor"), piston = setIndex(m, a, "piston");
    // No step is a dead point: every step solves under both actuators.
    requireAllStepsSolved(a);
    CHECK(deadPointsOf(a, motor).empty());
    const auto dead = deadPointsOf(a, piston);
    REQUIRE(dead.size() == 2);
    // Crank and rod folded (crank at 180° − asin(e/(l − r))) and stretched (360° − asin(e/(l + r))).
    const double folded = std::numbers::pi - std::asin(0.05 / 0.25);
    const double stretched = 2 * std::numbers::pi - std::asin(0.05 / 0.45);
    CHECK(dead[0]->step == 15);
    CHECK(dead[1]->step == 52);
    // Linear interpolation over a 5° step: within 0.05° of the exact angle.
    checkBetween(a, *dead[0], folded, 0.05 * kDeg);
    checkBetween(a, *dead[1], stretched, 0.05 * kDeg);
    // A finer sweep locates them closer (the interpolation error falls with the step²).
    std::string fine = kOffsetSliderCrank;
    fine.replace(fine.find("steps: 73"), 9, "steps: 721");
    const Analysis b = analyze(loadMechanismFromString(fine, "offset-fine.yaml"));
    const auto fineDead = deadPointsOf(b, piston);
    REQUIRE(fineDead.size() == 2);
    checkBetween(b, *fineDead[0], folded, 0.001 * kDeg);
    checkBetween(b, *fineDead[1], stretched, 0.001 * kDeg);
}

TEST_CASE("dead points between steps: a quick-return's ram force turns back with the lever")
{
    const Mechanism m = loadMechanismFromString(dyad::test::kQuickReturnRam, "quick-return.yaml");
    const Analysis a = analyze(m);
    requireAllStepsSolved(a);
    const std::size_t ram = setIndex(m, a, "ram");
    CHECK(deadPointsOf(a, setIndex(m, a, "motor")).empty());
    const auto dead = deadPointsOf(a, ram);
    REQUIRE(dead.size() == 2);
    const double half = std::acos(0.18 / 0.3);
    CHECK(dead[0]->step == 36);
    CHECK(dead[1]->step == 57);
    checkBetween(a, *dead[0], 1.5 * std::numbers::pi - half, 0.1 * kDeg);
    checkBetween(a, *dead[1], 1.5 * std::numbers::pi + half, 0.1 * kDeg);
}

TEST_CASE("dead points at a step are listed once, without a second one between the neighbouring steps")
{
    // The centred slider-crank: the piston's dead centres fall on steps 18 and 54.
    const Mechanism m = loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/slider-crank.yaml");
    const Analysis a = analyze(m);
    std::vector<std::size_t> steps;
    for (const DeadPoint& d : a.deadPoints) {
        CHECK_FALSE(d.betweenSteps);
        CHECK(d.fraction == 0.0);
        CHECK((a.steps[d.step].forces[d.set].outcome.status == StepStatus::deadPoint));
        CHECK(std::ranges::equal(d.coordinates, a.steps[d.step].coordinates));
        steps.push_back(d.step);
    }
    CHECK(steps == std::vector<std::size_t>{18, 54});
}

TEST_CASE("dead points between steps, n DOF: the rate determinant of a set changes sign")
{
    // Two slider-cranks side by side, each turned by its own motor (2 DOF). The set
    // {motor1, piston2} has the rate matrix [[1, 0], [0, dx2/dφ2]]: its determinant changes
    // sign where the second piston turns back (crank 2 at 180° and 360°, between steps).
    const char* const text = R"(
name: two slider-cranks
points: {O1: [0, 0], P1: [0, 0.1], B1: [0.33541, 0], O2: [1, 0], P2: [1, 0.1], B2: [1.33541, 0]}
links:
  ground: {points: [O1, O2]}
  crank1: {points: [O1, P1], mass: 0.5}
  rod1: {points: [P1, B1], mass: 1.2}
  piston1: {points: [B1], mass: 0.8}
  crank2: {points: [O2, P2], mass: 0.5}
  rod2: {points: [P2, B2], mass: 1.2}
  piston2: {points: [B2], mass: 0.8}
joints:
  O1: {type: revolute, links: [ground, crank1]}
  P1: {type: revolute, links: [crank1, rod1]}
  B1: {type: revolute, links: [rod1, piston1]}
  guide1: {type: prismatic, links: [ground, piston1], at: B1, axis: [1, 0]}
  O2: {type: revolute, links: [ground, crank2]}
  P2: {type: revolute, links: [crank2, rod2]}
  B2: {type: revolute, links: [rod2, piston2]}
  guide2: {type: prismatic, links: [ground, piston2], at: B2, axis: [1, 0]}
actuators:
  motor1: {type: angle, joint: O1}
  motor2: {type: angle, joint: O2}
  piston2: {type: slide, joint: guide2}
motion:
  steps: 37
  drivers:
    - {by: motor1, from: 90 deg, to: 130 deg}
    - {by: motor2, from: 93 deg, to: 453 deg}
analysis: static
)";
    const Mechanism m = loadMechanismFromString(text, "two.yaml");
    const Analysis a = analyze(m);
    requireAllStepsSolved(a);
    const std::size_t set = setIndex(m, a, "motor1+piston2");
    const auto dead = deadPointsOf(a, set);
    REQUIRE(dead.size() == 2);
    for (const DeadPoint* d : dead) {
        CHECK(d->betweenSteps);
        CHECK(d->measure * d->measureAfter < 0.0);
        REQUIRE(d->coordinates.size() == 2);
        // Both coordinates interpolated with the same fraction.
        for (std::size_t i = 0; i < 2; ++i) {
            const double x0 = a.steps[d->step].coordinates[i], x1 = a.steps[d->step + 1].coordinates[i];
            CHECK(d->coordinates[i] == doctest::Approx(x0 + d->fraction * (x1 - x0)).epsilon(1e-14));
        }
        // The determinant is the second piston's dimensionless rate (row 2, column 2 of R̂).
        const std::span<const double> rates = a.steps[d->step].forces[set].rates;
        REQUIRE(rates.size() == 4);
        CHECK(d->measure == doctest::Approx(rates[0] * rates[3] / m.lengthScale()).epsilon(1e-9));
    }
    // Crank 2 in line with its rod: 180° and 360°, to the interpolation's accuracy (10° steps).
    CHECK(std::abs(dead[0]->coordinates[1] - std::numbers::pi) < 0.3 * kDeg);
    CHECK(std::abs(dead[1]->coordinates[1] - 2 * std::numbers::pi) < 0.3 * kDeg);
    // The motion's own set is never at a dead point.
    CHECK(deadPointsOf(a, setIndex(m, a, "motor1+motor2")).empty());
}

TEST_CASE("a pair over no solved step is not compared: zero steps, no residual, no dead point")
{
    // The cylinder's first length is out of the linkage's reach: no step assembles.
    const Mechanism m = loadMechanism(std::string(DYAD_TESTS_DIR) + "/bad/exit1-from-unreachable.yaml");
    const Analysis a = analyze(m);
    REQUIRE(!a.steps.empty());
    for (const AnalysisStep& s : a.steps) CHECK_FALSE(s.kinematics.ok());
    REQUIRE(a.pairs.size() == 1);
    CHECK(a.pairs[0].stepsCompared == 0);
    CHECK(a.deadPoints.empty());
    for (const AnalysisStep& s : a.steps)
        for (const ForceStep& f : s.forces) CHECK_FALSE(f.virtualPowerResidual);
}

TEST_CASE("a pair counts the steps solved under both actuators")
{
    const Mechanism m = fourBarFig2();
    const Analysis a = analyze(m);
    for (const PairComparison& p : a.pairs) CHECK(p.stepsCompared == a.steps.size());
    // The centred slider-crank: the piston is at a dead point at two steps, which are not compared.
    const Mechanism slider = loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/slider-crank.yaml");
    const Analysis b = analyze(slider);
    REQUIRE(b.pairs.size() == 1);
    CHECK(b.pairs[0].stepsCompared == 71);
    // The motion's own set has no virtual-power residual (nothing to convert); the other has one
    // at every step it solved.
    for (const AnalysisStep& s : b.steps) {
        CHECK_FALSE(s.forces[0].virtualPowerResidual);
        CHECK(s.forces[1].virtualPowerResidual.has_value() == s.forces[1].outcome.ok());
    }
}

TEST_CASE("1 DOF: the scalar conversion gives bitwise what convertEfforts gives for the 1×1 rate matrix")
{
    // analyze() converts one DOF without an SVD or an LU; convertEfforts on the same rate,
    // units and tolerance (1e-6) must give the same bits, dead points included.
    int compared = 0, dead = 0;
    for (const char* sample : {"fourbar.yaml", "offset-slider.yaml", "pingpong.yaml", "slider-crank.yaml"}) {
        CAPTURE(sample);
        const Mechanism m = loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/" + sample);
        const Analysis a = analyze(m);
        REQUIRE(a.motionPlan.actuators.size() == 1);
        const auto unit = [&](ActuatorId id) {
            const ActuatorType type = m.actuator(id).type;
            return type == ActuatorType::angle || type == ActuatorType::orientation || type == ActuatorType::torque
                       ? 1.0
                       : m.lengthScale();
        };
        const double from[] = {unit(a.motionPlan.actuators[0])};
        for (const AnalysisStep& step : a.steps) {
            if (step.forces.empty() || !step.forces[0].outcome.ok()) continue;
            const double motionEffort[] = {*step.forces[0].efforts[0]};
            for (std::size_t s = 1; s < a.sets.size(); ++s) {
                const ForceStep& f = step.forces[s];
                if (f.rateRatios.empty()) continue;
                const double to[] = {unit(a.sets[s].actuators[0])};
                Eigen::MatrixXd rates(1, 1);
                rates(0, 0) = f.rateRatios[0];
                const EffortConversion reference = convertEfforts(motionEffort, rates, from, to, 1e-6);
                CHECK(f.rateConditioning == reference.rateConditioning);
                if (!reference.outcome.ok()) {
                    ++dead;
                    CHECK(toString(f.outcome.status) == "dead-point");
                    CHECK(!f.convertedEfforts[0]);
                    continue;
                }
                if (!f.outcome.ok()) continue;
                REQUIRE(f.convertedEfforts[0]);
                CHECK(*f.convertedEfforts[0] == *reference.efforts[0]);
                ++compared;
            }
        }
    }
    CHECK(compared > 100);
    CAPTURE(dead);
}

TEST_CASE("misuse: actuatorRateMatrix with a Data of another plan")
{
    const Mechanism m = mech::triadMechanism().build();
    const ActuatorId motor[] = {m.actuatorId("motor")}, tilt[] = {m.actuatorId("tilt")};
    const Plan motorPlan = decompose(m, motor), tiltPlan = decompose(m, tilt);
    Data state(m, motorPlan), other(m, tiltPlan);
    Eigen::MatrixXd rates;
    CHECK_THROWS_WITH_AS(actuatorRateMatrix(m, motorPlan, state, tilt, other, rates),
                         fmt::format("actuatorRateMatrix: the Data was not built for this plan: group 0 ({}) has 3 "
                                     "rows and 3 unknowns, its workspace is 9×9",
                                     motorPlan.groups[0].label(m))
                             .c_str(),
                         std::invalid_argument);
    Data buffer(m, motorPlan);
    CHECK(actuatorRateMatrix(m, motorPlan, state, tilt, buffer, rates).ok());
}
