// The paper's claims, measured: the same motion under several actuators, reactions at
// non-conditioning joints coincide, conditioning ones differ, efforts agree by virtual
// power, dead points are flagged.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "dyad/dynamics/analysis.hpp"
#include "support/mechanisms.hpp"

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
        const auto converted =
            convertEffort(*step.forces[tilt].efforts[0], step.forces[tilt].rateRatios[0], step.forces[hand].rateRatios[0]);
        REQUIRE(converted);
        CHECK(*converted == doctest::Approx(*step.forces[hand].efforts[0]).epsilon(1e-9));
        CHECK(step.forces[hand].virtualPowerResidual < 1e-9);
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
