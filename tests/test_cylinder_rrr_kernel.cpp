// The compiled program's cylinder RRR kernel (dynamics/src/patterns/cylinder_rrr.cpp): a
// three-body group on four revolutes driven by a cylinder across its middle pin (a
// four-bar driven by a cylinder between coupler and rocker, or crank and coupler; an
// excavator's bucket linkage on its moving boom). The kernel's motion agrees with the
// plan's numeric solve to 1e-12 and its forces with the numeric method's to 1e-11 over
// sweeps, with no fallback on regular steps; near the cylinder's dead points it hands the
// configuration to the numeric solve and the statuses stay the plan's. A cylinder the
// closed form does not cover (coupler to ground: a triad's closure) stays numeric.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "support/kernel_comparison.hpp"

using namespace dyad;
using namespace dyad::test::kernels;

namespace {

// The four-bar of samples/fourbar-coupler.yaml with three cylinders: coupler–rocker (E–F,
// across Q), crank–coupler (H–E, across P) and ground–coupler (G–E).
const char* const kFourBar = R"(
name: Four-bar driven by cylinders
gravity: [0, -9.81]
points:
  O: [0, 0]
  P: [0.2, 0.3]
  Q: [0.9, 0.55]
  R: [1.0, 0]
  E: [0.6, 0.8]
  F: [0.97, 0.25]
  H: [0.1, 0.38]
  G: [0.1, 1.0]
links:
  ground: {points: [O, R, G]}
  crank: {points: [O, P, H], mass: 1.0}
  coupler: {points: [P, Q, E], mass: 2.0}
  rocker: {points: [R, Q, F], mass: 1.5}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  rockerCylinder: {type: distance, points: [E, F], links: [coupler, rocker]}
  crankCylinder: {type: distance, points: [H, E], links: [crank, coupler]}
  groundCylinder: {type: distance, points: [G, E], links: [ground, coupler]}
motion: {by: rockerCylinder, from: 0.66, to: 0.7, steps: 5}
analysis: kinetostatic
loads:
  - {type: force, link: rocker, at: Q, value: [0, -50]}
)";

// An excavator's boom lifted by a cylinder from the frame, its arm by a cylinder from the
// boom, and its bucket by a four-bar on the moving arm (rocker K–J, coupler J–B, the
// bucket D–B) driven by a cylinder between coupler and bucket across B.
const char* const kExcavator = R"(
name: Excavator
gravity: [0, -9.81]
points:
  A: [0, 0]
  G: [0.6, -0.4]
  E: [1.2, 0.6]
  F: [1.6, 1.5]
  R: [2.4, 1.6]
  H: [2.7, 2.0]
  K: [2.9, 1.1]
  D: [3.4, 0.4]
  J: [3.3, 1.0]
  B: [3.6, 0.7]
  S: [3.25, 0.85]
  U: [3.75, 0.35]
  T: [3.8, 0.1]
links:
  ground: {points: [A, G]}
  boom: {points: [A, E, R, F], mass: 60}
  arm: {points: [R, H, K, D], mass: 25}
  rocker: {points: [K, J], mass: 2}
  coupler: {points: [J, B, S], mass: 2}
  bucket: {points: [D, B, U, T], mass: 15}
joints:
  A: {type: revolute, links: [ground, boom]}
  R: {type: revolute, links: [boom, arm]}
  K: {type: revolute, links: [arm, rocker]}
  J: {type: revolute, links: [rocker, coupler]}
  B: {type: revolute, links: [coupler, bucket]}
  D: {type: revolute, links: [arm, bucket]}
actuators:
  lift: {type: distance, points: [G, E], links: [ground, boom]}
  stick: {type: distance, points: [F, H], links: [boom, arm]}
  curl: {type: distance, points: [S, U], links: [coupler, bucket]}
motion:
  steps: 5
  drivers:
    - {by: lift, from: 1.44, to: 1.5}
    - {by: stick, from: 1.16, to: 1.2}
    - {by: curl, from: 0.64, to: 0.7}
analysis: kinetostatic
loads:
  - {type: force, link: bucket, at: T, value: [0, -400]}
)";

double drawnLength(const Mechanism& m, const std::string& actuator)
{
    return drawnCoordinate(m, m.actuatorId(actuator));
}

}  // namespace

TEST_CASE("the cylinder RRR kernel runs the four-bar's cylinders across a pin; the ground cylinder stays numeric")
{
    const Mechanism m = loadMechanismFromString(kFourBar);
    CHECK(kernelNames(compile(m, planFor(m, "rockerCylinder"))) == std::vector<std::string>{"cylinderRRR"});
    CHECK(kernelNames(compile(m, planFor(m, "crankCylinder"))) == std::vector<std::string>{"cylinderRRR"});
    // G–E closes a triad's loop (the coupler on three binaries, one of them the cylinder):
    // no closed form.
    CHECK(kernelNames(compile(m, planFor(m, "groundCylinder"))) == std::vector<std::string>{"numeric"});
    // The numeric method's plan keeps its numeric solve.
    CHECK(kernelNames(compile(m, decompose(m, std::vector{m.actuatorId("rockerCylinder")}, Method::numeric))) ==
          std::vector<std::string>{"numeric"});
    CHECK(toString(KernelKind::cylinderRRR) == "cylinderRRR");
}

TEST_CASE("the excavator: boom and arm cylinders by revoluteDistance, the bucket's linkage by cylinderRRR")
{
    const Mechanism m = loadMechanismFromString(kExcavator);
    CHECK(kernelNames(compile(m, planFor(m, {"lift", "stick", "curl"}))) ==
          std::vector<std::string>{"revoluteDistance", "revoluteDistance", "cylinderRRR"});
}

TEST_CASE("four-bar by a cylinder between coupler and rocker, or crank and coupler: the kernel's sweeps agree")
{
    Log log("cylinderRRR");
    const Mechanism m = loadMechanismFromString(kFourBar);
    struct Sweep {
        const char* actuator;
        double from, to;  ///< relative to the drawn length
    };
    // Inside the ranges the four-bar assembles in (see the next test), clear of its dead points.
    for (const Sweep& s : {Sweep{"rockerCylinder", -0.05, 0.03}, Sweep{"crankCylinder", -0.15, 0.12}}) {
        CAPTURE(s.actuator);
        const Plan plan = planFor(m, s.actuator);
        const double drawn = drawnLength(m, s.actuator);
        for (const bool forward : {true, false}) {
            Paths paths(m, plan);
            paths.motionTolerance = 1e-12;
            paths.accelerationTolerance = 1e-11;
            paths.forceTolerance = 1e-11;
            // From the drawing to the sweep's start in steps the warm start follows.
            const double start = forward ? s.from : s.to;
            for (int k = 1; k <= 20; ++k) CHECK(paths.step(drawn * (1.0 + start * k / 20.0), 0.3, -0.2) == "ok");
            const int before = log.fallbacks();
            for (int k = 0; k <= 40; ++k) {
                CAPTURE(k);
                const double t = forward ? k / 40.0 : 1.0 - k / 40.0;
                CHECK(paths.step(drawn * (1.0 + s.from + (s.to - s.from) * t), 0.3, -0.2) == "ok");
            }
            CHECK(paths.forceSolved == 61);
            CHECK(log.fallbacks() == before);
        }
    }
}

TEST_CASE("four-bar cylinders out to where they cannot push: the plan's statuses, the kernel hands over")
{
    Log log("cylinderRRR");
    const Mechanism m = loadMechanismFromString(kFourBar);
    for (const char* actuator : {"rockerCylinder", "crankCylinder"}) {
        CAPTURE(actuator);
        const Plan plan = planFor(m, actuator);
        const double drawn = drawnLength(m, actuator);
        for (const double direction : {1.0, -1.0}) {
            CAPTURE(direction);
            Paths paths(m, plan);
            const int before = log.fallbacks();
            CHECK(paths.outToFailure(drawn, direction, 0.3, -0.2));
            CHECK(paths.solved > 20);
            CHECK(log.fallbacks() > before);
        }
    }
}

TEST_CASE("the excavator's bucket linkage on the moving boom: motion to 1e-12, forces to 1e-11, no fallback")
{
    Log log("cylinderRRR");
    const Mechanism m = loadMechanismFromString(kExcavator);
    const Plan plan = planFor(m, {"lift", "stick", "curl"});
    const std::vector<double> drawn{drawnLength(m, "lift"), drawnLength(m, "stick"), drawnLength(m, "curl")};
    Paths paths(m, plan);
    paths.motionTolerance = 1e-12;
    paths.accelerationTolerance = 1e-11;
    paths.forceTolerance = 1e-11;
    const std::vector<double> rates{0.05, -0.04, 0.06}, accelerations{-0.02, 0.03, 0.01};
    for (int k = 0; k <= 40; ++k) {
        CAPTURE(k);
        std::vector<double> x(3);
        for (std::size_t d = 0; d < 3; ++d) x[d] = drawn[d] + rates[d] * 0.01 * k;
        CHECK(std::string(toString(paths.solve(x, rates, accelerations))) == "ok");
    }
    CHECK(paths.forceSolved == 41);
    CHECK(log.fallbacks() == 0);
}
