// The compiled program's triad kernel (dynamics/src/patterns/triad.cpp): chosen for the
// class-III groups of triad.yaml and stephenson3.yaml; the same motion, reactions and
// statuses as the plan's numeric passes (solveKinematics + solveReactions) over sweeps,
// up to and at the triad's change point; the closed form runs (no fallback) on regular
// steps and hands the borderline ones to the numeric solve.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>

#include "support/kernel_comparison.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;

namespace mech = dyad::test::mechanisms;
using namespace dyad::test::kernels;

TEST_CASE("the triad kernel runs the class-III groups of triad.yaml and stephenson3.yaml")
{
    const Mechanism triad = sample("triad.yaml");
    CHECK(kernelNames(compile(triad, planFor(triad, "motor"))) == std::vector<std::string>{"crank", "triad"});
    // Driving the ternary's orientation breaks the triad up: no triad kernel.
    for (const std::string& kernel : kernelNames(compile(triad, planFor(triad, "tilt")))) CHECK(kernel != "triad");
    const Mechanism stephenson = sample("stephenson3.yaml");
    const std::vector<std::string> byRam = kernelNames(compile(stephenson, planFor(stephenson, "ram")));
    CHECK(std::count(byRam.begin(), byRam.end(), "triad") == 1);
    CHECK(toString(KernelKind::triad) == "triad");
}

TEST_CASE("triad.yaml: the kernel's sweeps agree with the plan's numeric solve, with no fallback")
{
    Log log("triad");
    const Mechanism m = sample("triad.yaml");
    const Plan plan = planFor(m, "motor");
    const double start = drawnCoordinate(m, m.actuatorId("motor"));
    int fallbacks = -1;
    // Both ways from the drawing, well inside the assembly's range (67° to 296°).
    CHECK(sweep(m, plan, start, start - 1.2, 120, log, fallbacks) == 121);
    CHECK(fallbacks == 0);
    CHECK(sweep(m, plan, start, start + 2.2, 220, log, fallbacks) == 221);
    CHECK(fallbacks == 0);
    // The test fixture, and its motion with both rates.
    const Mechanism fixture = mech::triadMechanism().build();
    CHECK(sweep(fixture, planFor(fixture, "motor"), m.motion().coordinate(0, 0), m.motion().coordinate(0, 20), 40, log,
                fallbacks) == 41);
    CHECK(fallbacks == 0);
}

TEST_CASE("stephenson3.yaml driven by the ram: the triad kernel agrees with the plan")
{
    Log log("triad");
    const Mechanism m = sample("stephenson3.yaml");
    const Plan plan = planFor(m, "ram");
    const double drawn = drawnCoordinate(m, m.actuatorId("ram"));
    const double L = m.lengthScale();
    int fallbacks = -1;
    const int solved = sweep(m, plan, drawn, drawn + 0.06 * L, 60, log, fallbacks);
    CHECK(solved == 61);
    CHECK(fallbacks == 0);
}

TEST_CASE("up to and at the triad's change point: the plan's statuses, the kernel hands over to the numeric solve")
{
    Log log("triad");
    const Mechanism m = sample("triad.yaml");
    const Plan plan = planFor(m, "motor");
    const double start = drawnCoordinate(m, m.actuatorId("motor"));
    // Down from the drawing until the plan fails (the assembly ends in a lock-up below 67°).
    Paths paths(m, plan);
    const double h = 0.01;
    double x = start;
    double failedAt = start;
    for (int k = 0; k < 400; ++k) {
        CAPTURE(x);
        if (paths.step(x - h, 0.7, -0.4) != "ok") {
            failedAt = x - h;
            break;
        }
        x -= h;
    }
    REQUIRE(failedAt < start);
    CHECK(paths.solved > 100);
    // Bisect between the last solved configuration and the first failed one, each trial
    // from the last solved state through both paths: the statuses agree at every trial,
    // down to the change point (where the plan reports the singular assembly or no
    // solution). So close to it the positions are ill-conditioned (a double root: Newton
    // converges to ~√ε), the values are not compared.
    paths.compareValues = false;
    double good = x, bad = failedAt;
    int failures = 0;
    for (int b = 0; b < 45; ++b) {
        const double mid = 0.5 * (good + bad);
        CAPTURE(mid);
        Paths trial = paths;
        trial.program = paths.program;
        if (trial.step(mid, 0.7, -0.4) == "ok") {
            good = mid;
            paths.data = trial.data;
            paths.state = trial.state;
        }
        else {
            bad = mid;
            ++failures;
        }
    }
    CHECK(std::abs(good - bad) < 1e-10);
    CHECK(failures > 0);
    // Near the change point the kernel handed the group to the numeric solve.
    CHECK(log.fallbacks() > 0);
}

TEST_CASE("cannot assemble: jumps from the drawing give the plan's statuses")
{
    Log log("triad");
    const Mechanism m = sample("triad.yaml");
    const Plan plan = planFor(m, "motor");
    const double start = drawnCoordinate(m, m.actuatorId("motor"));
    Paths drawn(m, plan);
    CHECK(drawn.step(start, 0.0, 0.0) == "ok");
    // Jumps of 0.1 … 3 rad down from the drawing, each from the drawn state: past the
    // assembly's range (67°) the plan's Newton finds nothing nearby.
    int cannotAssemble = 0;
    for (int k = 1; k <= 30; ++k) {
        CAPTURE(k);
        Paths jump = drawn;
        jump.compareValues = k <= 2;  // the kernel's own steps; farther jumps land where the solves land
        if (jump.step(start - 0.1 * k, 1.0, 0.5) == "cannot-assemble") ++cannotAssemble;
    }
    CHECK(cannotAssemble > 0);
    CHECK(log.fallbacks() > 0);
}
