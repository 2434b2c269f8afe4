// The compiled program's driven dyad kernel (dynamics/src/patterns/driven_dyad.cpp): chosen
// for the ping-pong table's {bar, wing} driven by the wing's orientation; the same motion,
// reactions, efforts and statuses as the plan's numeric passes over sweeps; the closed form
// runs (no fallback) on regular steps and hands the configurations near its singularity
// to the numeric solve.
#include <doctest/doctest.h>

#include <string>
#include <vector>

#include "support/kernel_comparison.hpp"

using namespace dyad;
using namespace dyad::test::kernels;

TEST_CASE("the driven dyad kernel runs the ping-pong table's {bar, wing} under tilt, not under the hand")
{
    const Mechanism m = sample("pingpong.yaml");
    CHECK(kernelNames(compile(m, planFor(m, "tilt"))) == std::vector<std::string>{"drivenDyad", "RRR"});
    // The hand's force holds no coordinate: its group is solved numerically.
    for (const std::string& kernel : kernelNames(compile(m, planFor(m, "hand")))) CHECK(kernel != "drivenDyad");
    CHECK(toString(KernelKind::drivenDyad) == "drivenDyad");
}

TEST_CASE("ping-pong by tilt: the kernel's sweeps agree with the plan's numeric solve, with no fallback")
{
    Log log("drivenDyad");
    const Mechanism m = sample("pingpong.yaml");
    const Plan plan = planFor(m, "tilt");
    const double drawn = drawnCoordinate(m, m.actuatorId("tilt"));
    int fallbacks = -1;
    // The sample's closing motion (0.3 rad) and both ways beyond it.
    CHECK(sweep(m, plan, drawn, drawn + 0.3, 60, log, fallbacks) == 61);
    CHECK(fallbacks == 0);
    CHECK(sweep(m, plan, drawn, drawn - 0.3, 60, log, fallbacks) == 61);
    CHECK(fallbacks == 0);
}

TEST_CASE("ping-pong by tilt, out to where the wing cannot follow: the plan's statuses, the kernel hands over")
{
    Log log("drivenDyad");
    const Mechanism m = sample("pingpong.yaml");
    const Plan plan = planFor(m, "tilt");
    const double drawn = drawnCoordinate(m, m.actuatorId("tilt"));
    {  // opening the wing, until the plan reports a failure
        const double direction = -1.0;
        Paths paths(m, plan);
        // Near the singularity the plan's values are ill-conditioned: only the statuses.
        paths.compareValues = false;
        bool failed = false;
        for (int k = 1; k <= 600 && !failed; ++k) {
            CAPTURE(k);
            failed = paths.step(drawn + direction * 0.005 * k, 0.7, -0.4) != "ok";
        }
        CHECK(failed);
        CHECK(paths.solved > 20);
    }
    CHECK(log.fallbacks() > 0);
}
