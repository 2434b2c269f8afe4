// The teaching samples (samples/*.yaml): each loads, analyses with the statuses it
// promises, and shows its teaching claim in numbers, checked against an independent
// computation where one exists (finite differences of the sweep's own positions, a second
// model of the same physics).
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"

using namespace dyad;

namespace {

std::string samplePath(const std::string& name) { return std::string(DYAD_SAMPLES_DIR) + "/" + name + ".yaml"; }

std::string readText(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

std::size_t setIndex(const Analysis& a, const std::string& name)
{
    for (std::size_t s = 0; s < a.sets.size(); ++s)
        if (a.sets[s].name == name) return s;
    FAIL("no actuator set " << name);
    return 0;
}

const PairComparison& pairOf(const Analysis& a, std::size_t first, std::size_t second)
{
    for (const PairComparison& p : a.pairs)
        if ((p.first == first && p.second == second) || (p.first == second && p.second == first)) return p;
    FAIL("no pair");
    return a.pairs.front();
}

/// Global position of point p (on link l) at step k.
Vec2 pointAt(const Mechanism& m, const Analysis& a, std::size_t k, const std::string& link, const std::string& point)
{
    const LinkId l = m.linkId(link);
    return a.steps[k].bodies[l.index()].position(m.local(l, m.pointId(point)));
}

/// Every step solved, every actuator's forces ok, except the (step, set) pairs listed as dead points.
void requireAllOk(const Analysis& a, const std::vector<std::pair<std::size_t, std::string>>& deadPoints = {})
{
    for (std::size_t k = 0; k < a.steps.size(); ++k) {
        CAPTURE(k);
        REQUIRE(a.steps[k].kinematics.ok());
        for (std::size_t s = 0; s < a.steps[k].forces.size(); ++s) {
            CAPTURE(a.sets[s].name);
            bool dead = false;
            for (const auto& [step, set] : deadPoints) dead = dead || (step == k && set == a.sets[s].name);
            const ForceStep& f = a.steps[k].forces[s];
            if (dead) {
                CHECK((f.outcome.status == StepStatus::deadPoint));
                CHECK_FALSE(f.efforts[0].has_value());
            }
            else {
                CHECK(f.outcome.ok());
                for (const auto& e : f.efforts) {
                    REQUIRE(e.has_value());
                    CHECK(std::isfinite(*e));
                }
            }
        }
    }
}

double relative(double a, double b) { return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300}); }

}  // namespace

TEST_CASE("fourbar (Fig. 2): only O depends on motor versus cylinder")
{
    const Mechanism m = loadMechanism(samplePath("fourbar"));
    const Analysis a = analyze(m);
    requireAllOk(a);
    const PairComparison& p = pairOf(a, setIndex(a, "motor"), setIndex(a, "cylinder"));
    CHECK(p.maxDifference[m.jointId("O").index()] > 1e-3 * p.scale);
    for (const char* joint : {"P", "Q", "R"}) CHECK(p.maxDifference[m.jointId(joint).index()] <= 1e-9 * p.scale);
}

TEST_CASE("fourbar-coupler (Fig. 3): R's reaction depends on the actuator")
{
    const Mechanism m = loadMechanism(samplePath("fourbar-coupler"));
    const Analysis a = analyze(m);
    requireAllOk(a);
    const PairComparison& p = pairOf(a, setIndex(a, "tilt"), setIndex(a, "push"));
    for (const char* joint : {"O", "P", "Q", "R"}) CHECK(p.maxDifference[m.jointId(joint).index()] > 1e-3 * p.scale);
}

TEST_CASE("stephenson3 (Fig. 1, eq. 4): T = F · dρ/dφ with dρ/dφ from finite differences")
{
    const Mechanism m = loadMechanism(samplePath("stephenson3"));
    const Analysis a = analyze(m);
    requireAllOk(a);
    const std::size_t motor = setIndex(a, "motor"), ram = setIndex(a, "ram");
    const Vec2 g = m.point(m.pointId("G")).position;
    for (std::size_t k = 1; k + 1 < a.steps.size(); ++k) {
        CAPTURE(k);
        const double rhoBefore = (pointAt(m, a, k - 1, "link6", "E") - g).norm();
        const double rhoAfter = (pointAt(m, a, k + 1, "link6", "E") - g).norm();
        const double dRhoDphi =
            (rhoAfter - rhoBefore) / (a.steps[k + 1].coordinates[0] - a.steps[k - 1].coordinates[0]);
        const ForceStep& f = a.steps[k].forces[ram];
        CHECK(relative(f.rateRatios[0], dRhoDphi) < 1e-3);  // central difference, step 1°
        // Kinetostatic with constant speed: the motor's torque is the ram's force times dρ/dφ.
        CHECK(relative(*a.steps[k].forces[motor].efforts[0], *f.efforts[0] * f.rateRatios[0]) < 1e-9);
    }
}

TEST_CASE("stephenson3-aux (Fig. 9-10): the auxiliary cylinder's force is the distance actuator's")
{
    const Mechanism direct = loadMechanism(samplePath("stephenson3"));
    const Mechanism aux = loadMechanism(samplePath("stephenson3-aux"));
    const Analysis d = analyze(direct);
    const Analysis x = analyze(aux);
    requireAllOk(x);
    REQUIRE(d.steps.size() == x.steps.size());
    const std::size_t ram = setIndex(d, "ram"), cylinder = setIndex(x, "cylinder");
    double scale = 0.0;
    for (const AnalysisStep& s : d.steps) scale = std::max(scale, std::abs(*s.forces[ram].efforts[0]));
    for (std::size_t k = 0; k < d.steps.size(); ++k) {
        CAPTURE(k);
        CHECK(std::abs(*x.steps[k].forces[cylinder].efforts[0] - *d.steps[k].forces[ram].efforts[0]) <= 1e-9 * scale);
        // The original mechanism's reactions come out directly, the same as with the distance actuator.
        for (const char* joint : {"O2", "A", "B", "O4", "C", "D", "O6"}) {
            const Vec2 fd = d.steps[k].forces[ram].reactions[direct.jointId(joint).index()].force;
            const Vec2 fx = x.steps[k].forces[cylinder].reactions[aux.jointId(joint).index()].force;
            CHECK((fd - fx).norm() <= 1e-9 * scale);
        }
    }
}

TEST_CASE("pingpong (Fig. 4-6): S, T, O invariant; the guide's normal force differs; eq. 8")
{
    const Mechanism m = loadMechanism(samplePath("pingpong"));
    const Analysis a = analyze(m);
    requireAllOk(a);
    const std::size_t tilt = setIndex(a, "tilt"), hand = setIndex(a, "hand");
    const PairComparison& p = pairOf(a, tilt, hand);
    for (const char* joint : {"S", "T", "O"}) CHECK(p.maxDifference[m.jointId(joint).index()] <= 1e-9 * p.scale);
    for (const char* joint : {"O'", "R", "Q"}) CHECK(p.maxDifference[m.jointId(joint).index()] > 1e-3 * p.scale);
    const JointId q = m.jointId("Q");
    double largestFnDifference = 0.0;
    for (std::size_t k = 1; k + 1 < a.steps.size(); ++k) {
        CAPTURE(k);
        largestFnDifference =
            std::max(largestFnDifference, std::abs(a.steps[k].forces[tilt].reactions[q.index()].normal -
                                                   a.steps[k].forces[hand].reactions[q.index()].normal));
        // Eq. 8: F = T ω / v(P)⊥QP, with v(P)⊥QP per unit ω from finite differences of P.
        const Vec2 dP = pointAt(m, a, k + 1, "wing", "P") - pointAt(m, a, k - 1, "wing", "P");
        const double dPhi = a.steps[k + 1].coordinates[0] - a.steps[k - 1].coordinates[0];
        const Vec2 along = (pointAt(m, a, k, "wing", "P") - pointAt(m, a, k, "wing", "Q")).normalized();
        const Vec2 normal(-along.y(), along.x());
        const double vPerpPerOmega = dP.dot(normal) / dPhi;
        CHECK(relative(*a.steps[k].forces[hand].efforts[0], *a.steps[k].forces[tilt].efforts[0] / vPerpPerOmega) <
              1e-3);
    }
    CHECK(largestFnDifference > 1.0);  // newtons: Fig. 6's two curves are apart
}

TEST_CASE("shelf (Fig. 8): the hand's force is unbounded only at the dead point")
{
    const Mechanism m = loadMechanism(samplePath("shelf"));
    const Analysis a = analyze(m);
    requireAllOk(a, {{11, "hand"}});
    const std::size_t hand = setIndex(a, "hand");
    const auto effort = [&](std::size_t k) { return *a.steps[k].forces[hand].efforts[0]; };
    CHECK(std::abs(a.steps[11].coordinates[0] - 45.0 * std::numbers::pi / 180.0) < 1e-12);
    // It grows towards the dead point from both sides, and changes sign across it.
    for (std::size_t k = 6; k < 10; ++k) CHECK(std::abs(effort(k + 1)) > std::abs(effort(k)));
    for (std::size_t k = 12; k < 16; ++k) CHECK(std::abs(effort(k)) > std::abs(effort(k + 1)));
    CHECK(effort(10) * effort(12) < 0.0);
    // The rate of the hand's point vanishes there: v(P)·n per unit ω from finite differences.
    const Vec2 dP = pointAt(m, a, 12, "shelf", "P") - pointAt(m, a, 10, "shelf", "P");
    CHECK(std::abs(dP.dot(Vec2(0, 1))) < 1e-3 * dP.norm());  // the shelf is horizontal at 45°
}

TEST_CASE("shelf-alias (Fig. 7): the guide's normal force equals the direct model's hand force")
{
    const Mechanism alias = loadMechanism(samplePath("shelf-alias"));
    const Analysis x = analyze(alias);
    requireAllOk(x);
    // The direct model with the alias's steps (34° to 44°, 11 steps).
    std::string text = readText(samplePath("shelf"));
    const std::string from = "  from: 34 deg\n  to: 60 deg\n  steps: 27";
    REQUIRE(text.find(from) != std::string::npos);
    text.replace(text.find(from), from.size(), "  from: 34 deg\n  to: 44 deg\n  steps: 11");
    const Mechanism direct = loadMechanismFromString(text, "shelf-with-alias-steps.yaml");
    const Analysis d = analyze(direct);
    requireAllOk(d);
    REQUIRE(d.steps.size() == x.steps.size());
    const std::size_t aliasMotor = setIndex(x, "aliasMotor"), hand = setIndex(d, "hand");
    const JointId guide = alias.jointId("guideP");
    for (std::size_t k = 0; k < x.steps.size(); ++k) {
        CAPTURE(k);
        const double fn = x.steps[k].forces[aliasMotor].reactions[guide.index()].normal;
        const double force = *d.steps[k].forces[hand].efforts[0];
        CHECK(relative(fn, force) <= 1e-9);
        // And the same hand force, solved in the alias file itself.
        CHECK(relative(*x.steps[k].forces[setIndex(x, "hand")].efforts[0], force) <= 1e-9);
    }
}

TEST_CASE("quick-return: the slot conditions the pair motor ~ leverMotor")
{
    const Mechanism m = loadMechanism(samplePath("quick-return"));
    const Analysis a = analyze(m);
    requireAllOk(a);
    const std::size_t motor = setIndex(a, "motor"), lever = setIndex(a, "leverMotor");
    CHECK(a.conditioning[motor].conditioning == std::vector<JointId>{m.jointId("O2")});
    CHECK(a.conditioning[lever].conditioning == std::vector<JointId>{m.jointId("O4")});
    const PairComparison& p = pairOf(a, motor, lever);
    for (const char* joint : {"O2", "O4", "slot"}) {
        const JointId j = m.jointId(joint);
        CHECK(std::find(p.predictedConditioning.begin(), p.predictedConditioning.end(), j) !=
              p.predictedConditioning.end());
    }
    for (const char* joint : {"C", "D", "guide"}) CHECK(p.maxDifference[m.jointId(joint).index()] <= 1e-9 * p.scale);
}

TEST_CASE(
    "offset-slider: P is conditioned by neither actuator, yet the pair rule predicts and the numbers show that it "
    "differs")
{
    const Mechanism m = loadMechanism(samplePath("offset-slider"));
    CHECK(m.mobility() == 1);
    const Analysis a = analyze(m);
    requireAllOk(a);
    const std::size_t motor = setIndex(a, "motor"), piston = setIndex(a, "piston");
    CHECK((a.forcePlans[motor].groups.at(1).kind == GroupKind::RRP));
    CHECK((a.forcePlans[piston].groups.at(1).kind == GroupKind::RRR));
    CHECK(a.conditioning[motor].conditioning == std::vector<JointId>{m.jointId("O")});
    CHECK(a.conditioning[piston].conditioning == std::vector<JointId>{m.jointId("guide")});
    const PairComparison& pair = pairOf(a, motor, piston);
    CHECK(pair.predictedConditioning.size() == 4);  // every joint: the pair acts on crank and piston
    // docs/theory.md quotes these maxima; the 400 N gas load reaches the crank through P
    // only when the motor drives.
    CHECK(pair.maxDifference[m.jointId("P").index()] == doctest::Approx(448.2).epsilon(2e-4));
    CHECK(pair.maxDifference[m.jointId("guide").index()] == doctest::Approx(164.7).epsilon(5e-4));

    // Closed-form slider-crank (crank r, rod l, guide e below O): x_B = r cos θ + √(l² − (r sin θ + e)²),
    // so the piston force's rate per unit crank rate is −dx_B/dθ (it pushes along −x), and
    // virtual power T·ω = F·v holds at every step.
    const double r = 0.1, l = 0.39, e = 0.05, omega = 10.0;
    const std::size_t motorIndex = 0;
    for (const AnalysisStep& s : a.steps) {
        const double theta = s.coordinates[0];
        const double h = r * std::sin(theta) + e;
        const double dxB = -r * std::sin(theta) - h * r * std::cos(theta) / std::sqrt(l * l - h * h);
        REQUIRE(s.forces[piston].rateRatios.size() == 1);
        CHECK(s.forces[piston].rateRatios[0] == doctest::Approx(-dxB).epsilon(1e-9));
        const double torque = *s.forces[motor].efforts[motorIndex], force = *s.forces[piston].efforts[0];
        CHECK(torque * omega == doctest::Approx(force * (-dxB * omega)).epsilon(1e-9));
        // Rod and piston along x (the guide takes no x force): the same loads and inertia,
        // balanced through P under the motor and through P plus the piston force (along −x)
        // under the piston, so the difference of P's x reactions is the piston force.
        const std::size_t p = m.jointId("P").index();
        const double dx = s.forces[motor].reactions[p].force.x() - s.forces[piston].reactions[p].force.x();
        CHECK(dx == doctest::Approx(-force).epsilon(1e-9));
    }
}

TEST_CASE("watt2: two RRR dyads, in opposite orders for the two motors")
{
    const Mechanism m = loadMechanism(samplePath("watt2"));
    const Analysis a = analyze(m);
    requireAllOk(a);
    for (const char* name : {"motor", "motor6"}) {
        const Plan& plan = a.forcePlans[setIndex(a, name)];
        REQUIRE(plan.groups.size() == 3);
        CHECK((plan.groups[0].kind == GroupKind::crank));
        CHECK((plan.groups[1].kind == GroupKind::RRR));
        CHECK((plan.groups[2].kind == GroupKind::RRR));
    }
    CHECK(a.conditioning[setIndex(a, "motor")].conditioning == std::vector<JointId>{m.jointId("O2")});
    CHECK(a.conditioning[setIndex(a, "motor6")].conditioning == std::vector<JointId>{m.jointId("O6")});
}

TEST_CASE("triad: the crank's plan holds a class-III group")
{
    const Mechanism m = loadMechanism(samplePath("triad"));
    const Analysis a = analyze(m);
    requireAllOk(a);
    const Plan& plan = a.forcePlans[setIndex(a, "motor")];
    REQUIRE(plan.groups.size() == 2);
    CHECK((plan.groups[1].kind == GroupKind::triad));
    CHECK(plan.groups[1].assurClass == 3);
    CHECK(plan.groups[1].links.size() == 4);
}

TEST_CASE("five-bar: two drivers; the motors and the cylinder swapped in for m4, compared")
{
    const Mechanism m = loadMechanism(samplePath("five-bar"));
    CHECK(m.mobility() == 2);
    const Analysis a = analyze(m);
    requireAllOk(a);
    REQUIRE(a.sets.size() == 2);
    CHECK(a.sets[0].name == "m1+m4");
    CHECK(a.sets[1].name == "m1+cyl");
    for (const AnalysisStep& s : a.steps) {
        REQUIRE(s.forces[0].efforts.size() == 2);
        REQUIRE(s.forces[1].efforts.size() == 2);
        // Virtual power: τ2 = (∂x2/∂x1)^{-T}·τ1 from the motors' torques equals the direct
        // solve of the cylinder set's own force plan.
        for (std::size_t k = 0; k < 2; ++k) {
            REQUIRE(s.forces[1].convertedEfforts[k]);
            CHECK(*s.forces[1].convertedEfforts[k] == doctest::Approx(*s.forces[1].efforts[k]).epsilon(1e-9));
        }
        REQUIRE(s.forces[1].virtualPowerResidual);
        CHECK(*s.forces[1].virtualPowerResidual < 1e-9);
    }
    REQUIRE(a.pairs.size() == 1);
    const PairComparison& pair = a.pairs[0];
    std::vector<std::string> predicted;
    for (JointId j : pair.predictedConditioning) predicted.push_back(m.joint(j).name);
    CHECK(predicted == std::vector<std::string>{"O1", "O5"});
    for (const char* joint : {"A", "B", "C"}) CHECK(pair.maxDifference[m.jointId(joint).index()] <= 1e-9 * pair.scale);
    CHECK(pair.maxDifference[m.jointId("O5").index()] > 1e-3 * pair.scale);
}

TEST_CASE("slider-crank: the piston force has dead points at the crank's dead centres only")
{
    const Mechanism m = loadMechanism(samplePath("slider-crank"));
    const Analysis a = analyze(m);
    requireAllOk(a, {{18, "ram"}, {54, "ram"}});
}
