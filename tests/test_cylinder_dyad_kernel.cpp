// The compiled program's cylinder dyad kernel (dynamics/src/patterns/cylinder_dyad.cpp):
// the ping-pong table's {bar, wing} closed by a strut between bar and wing across their pin
// R, the wing's pin Q in the frame's slot. The kernel's motion agrees with the plan's
// numeric solve to 1e-12 (accelerations 1e-11) and its forces with the numeric method's
// to 1e-11 over sweeps, with no fallback on regular steps; out to where the wing cannot
// follow it hands the configurations to the numeric solve and the statuses stay the
// plan's. A strut from the frame to the wing (no pin between its ends) stays numeric.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "support/kernel_comparison.hpp"

using namespace dyad;
using namespace dyad::test::kernels;

namespace {

// samples/pingpong.yaml's wing, bar and legs, with a strut E–F between bar and wing and
// one G–F from the frame to the wing.
const char* const kPingPong = R"(
name: Ping-pong table wing closed by a strut
gravity: [0, -9.81]
points:
  O': [0, 0]
  R: [0.3, 0.5]
  E: [0.05, 0.67]
  Q: [0.9, 0.3]
  P: [1.4, 0.9]
  S: [0.6, 0.7]
  F: [0.5, 0.8]
  T: [0.45, 1.25]
  O: [-0.3, 0.9]
  G: [-0.2, 0.3]
links:
  ground: {points: [O', O, G]}
  bar: {points: [O', R, E], mass: 1.0}
  wing: {points: [Q, P, S, F, R], mass: 5.0}
  legST: {points: [S, T], mass: 0.5}
  legTO: {points: [O, T], mass: 0.5}
joints:
  O': {type: revolute, links: [ground, bar]}
  R: {type: revolute, links: [bar, wing]}
  Q: {type: slot, links: [ground, wing], axis: [1, 0.2]}
  S: {type: revolute, links: [wing, legST]}
  T: {type: revolute, links: [legST, legTO]}
  O: {type: revolute, links: [ground, legTO]}
actuators:
  strut: {type: distance, points: [E, F], links: [bar, wing]}
  frameStrut: {type: distance, points: [G, F], links: [ground, wing]}
motion: {by: strut, from: 0.45, to: 0.5, steps: 5}
analysis: kinetostatic
loads:
  - {type: force, link: wing, at: P, value: [0, -20]}
)";

}  // namespace

TEST_CASE("the cylinder dyad kernel runs the ping-pong table's {bar, wing} closed by a strut across R")
{
    const Mechanism m = loadMechanismFromString(kPingPong);
    CHECK(kernelNames(compile(m, planFor(m, "strut"))) == std::vector<std::string>{"cylinderDyad", "RRR"});
    // G–F has no pin between its ends: the wing on the slot and on the strut, the bar
    // closing the loop, is a closure in one unknown, not a closed form.
    for (const std::string& kernel : kernelNames(compile(m, planFor(m, "frameStrut")))) CHECK(kernel != "cylinderDyad");
    CHECK(toString(KernelKind::cylinderDyad) == "cylinderDyad");
}

TEST_CASE("ping-pong by the strut: the kernel's sweeps agree with the plan's numeric solve, with no fallback")
{
    Log log("cylinderDyad");
    const Mechanism m = loadMechanismFromString(kPingPong);
    const Plan plan = planFor(m, "strut");
    const double drawn = drawnCoordinate(m, m.actuatorId("strut"));
    for (const double end : {0.1, -0.1}) {
        CAPTURE(end);
        Paths paths(m, plan);
        paths.motionTolerance = 1e-12;
        paths.accelerationTolerance = 1e-11;
        paths.forceTolerance = 1e-11;
        for (int k = 0; k <= 40; ++k) {
            CAPTURE(k);
            CHECK(paths.step(drawn * (1.0 + end * k / 40.0), 0.2, -0.1) == "ok");
        }
        CHECK(paths.forceSolved == 41);
    }
    CHECK(log.fallbacks() == 0);
}

TEST_CASE("ping-pong by the strut, out to where the wing cannot follow: the plan's statuses, the kernel hands over")
{
    Log log("cylinderDyad");
    const Mechanism m = loadMechanismFromString(kPingPong);
    const Plan plan = planFor(m, "strut");
    const double drawn = drawnCoordinate(m, m.actuatorId("strut"));
    for (const double direction : {1.0, -1.0}) {
        CAPTURE(direction);
        Paths paths(m, plan);
        const int before = log.fallbacks();
        CHECK(paths.outToFailure(drawn, direction, 0.2, -0.1));
        CHECK(paths.solved > 20);
        CHECK(log.fallbacks() > before);
    }
}
