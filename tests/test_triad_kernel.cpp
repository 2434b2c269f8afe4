// The compiled program's triad kernel (dynamics/src/patterns/triad.cpp): chosen for the
// class-III groups of triad.yaml and stephenson3.yaml; the same motion, reactions and
// statuses as the plan's numeric passes (solveKinematics + solveReactions) over sweeps,
// up to and at the triad's change point; the closed form runs (no fallback) on regular
// steps and hands the borderline ones to the numeric solve.
#include <doctest/doctest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "dyad/assur/kinematics.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;

namespace {

namespace mech = dyad::test::mechanisms;

Mechanism sample(const std::string& file) { return loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/" + file); }

Plan planFor(const Mechanism& m, const std::string& actuator)
{
    const ActuatorId id[] = {m.actuatorId(actuator)};
    return decompose(m, id);
}

std::vector<std::string> kernels(const Program& program)
{
    std::vector<std::string> out;
    for (std::size_t g = 0; g < program.plan().groups.size(); ++g) out.emplace_back(toString(program.kernel(g)));
    return out;
}

/// The library's log, kept in a ring buffer: the program logs each configuration its
/// triad kernel hands to the numeric solve.
struct Log {
    std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(4096);
    Log()
    {
        spdlog::drop("dyad");
        const auto log = std::make_shared<spdlog::logger>("dyad", sink);
        log->set_level(spdlog::level::debug);
        spdlog::register_logger(log);
    }
    int fallbacks() const
    {
        int count = 0;
        for (const std::string& line : sink->last_formatted())
            if (line.find("triad kernel of") != std::string::npos) ++count;
        return count;
    }
};

bool near(double a, double b, double scale, double tol = 1e-10) { return std::abs(a - b) <= tol * scale; }

/// Both paths, each with its own state, warm-started from its previous configuration.
struct Paths {
    const Mechanism& m;
    const Plan& plan;
    Data data;
    ForceData forceData;
    Program program;
    ProgramState state;
    int solved = 0, forceSolved = 0;
    bool compareValues = true;  ///< else only the statuses (at a singular point the values are ill-conditioned)

    Paths(const Mechanism& mechanism, const Plan& p)
        : m(mechanism),
          plan(p),
          data(mechanism, p),
          forceData(mechanism, p),
          program(compile(mechanism, p)),
          state(program)
    {
    }

    /// One configuration through both; the statuses (and where they fail) must agree, the
    /// values to ~1e-10 of their scale. Returns the status's name.
    std::string step(double x, double xd, double xdd) { return std::string(toString(solve(x, xd, xdd))); }

    StepStatus solve(double x, double xd, double xdd)
    {
        const double xs[] = {x}, xds[] = {xd}, xdds[] = {xdd};
        const Outcome reference = solveKinematics(m, plan, data, xs, xds, xdds);
        const Outcome compiled = solveMotion(program, state, xs, xds, xdds);
        REQUIRE(toString(compiled.status) == toString(reference.status));
        CHECK(compiled.group == reference.group);
        CHECK(compiled.stage == reference.stage);
        if (!reference.ok()) return reference.status;
        ++solved;
        if (!compareValues) {
            const Outcome referenceForces = solveReactions(m, plan, data.bodies, m.analysis(), forceData);
            const Outcome compiledForces = solveForces(program, state);
            REQUIRE(toString(compiledForces.status) == toString(referenceForces.status));
            return referenceForces.status;
        }
        const double L = m.lengthScale();
        double rate = 1.0, acceleration = 1.0;
        for (const BodyState& b : data.bodies) {
            rate = std::max({rate, b.v.norm() / L, std::abs(b.omega)});
            acceleration = std::max({acceleration, b.a.norm() / L, std::abs(b.alpha)});
        }
        for (std::size_t l = 1; l < data.bodies.size(); ++l) {
            CAPTURE(m.links()[l].name);
            const BodyState& r = data.bodies[l];
            const BodyState& c = state.bodies()[l];
            CHECK(near(c.r.x(), r.r.x(), L));
            CHECK(near(c.r.y(), r.r.y(), L));
            CHECK(near(c.phi, r.phi, 1.0));
            CHECK(near(c.c, r.c, 1.0));
            CHECK(near(c.s, r.s, 1.0));
            CHECK(near(c.v.x(), r.v.x(), rate * L));
            CHECK(near(c.v.y(), r.v.y(), rate * L));
            CHECK(near(c.omega, r.omega, rate));
            CHECK(near(c.a.x(), r.a.x(), acceleration * L));
            CHECK(near(c.a.y(), r.a.y(), acceleration * L));
            CHECK(near(c.alpha, r.alpha, acceleration));
        }
        const Outcome referenceForces = solveReactions(m, plan, data.bodies, m.analysis(), forceData);
        const Outcome compiledForces = solveForces(program, state);
        REQUIRE(toString(compiledForces.status) == toString(referenceForces.status));
        if (!referenceForces.ok()) return referenceForces.status;
        ++forceSolved;
        double force = 1e-300;
        for (const JointReaction& r : forceData.reactions) force = std::max(force, r.force.norm());
        for (double e : forceData.efforts) force = std::max(force, std::abs(e) / L);
        for (std::size_t j = 0; j < forceData.reactions.size(); ++j) {
            CAPTURE(m.joints()[j].name);
            CHECK(near(state.reactions()[j].force.x(), forceData.reactions[j].force.x(), force));
            CHECK(near(state.reactions()[j].force.y(), forceData.reactions[j].force.y(), force));
        }
        for (std::size_t a = 0; a < forceData.efforts.size(); ++a)
            CHECK(near(state.efforts()[a], forceData.efforts[a], force * L));
        return StepStatus::ok;
    }
};

/// Sweeps x from `from` to `to` in `steps` steps through both paths; the number of ok steps.
int sweep(const Mechanism& m, const Plan& plan, double from, double to, int steps, Log& log, int& fallbacks)
{
    Paths paths(m, plan);
    const int before = log.fallbacks();
    for (int k = 0; k <= steps; ++k) {
        CAPTURE(k);
        (void)paths.step(from + (to - from) * k / steps, 0.7, -0.4);
    }
    fallbacks = log.fallbacks() - before;
    CHECK(paths.forceSolved == paths.solved);
    return paths.solved;
}

}  // namespace

TEST_CASE("the triad kernel runs the class-III groups of triad.yaml and stephenson3.yaml")
{
    const Mechanism triad = sample("triad.yaml");
    CHECK(kernels(compile(triad, planFor(triad, "motor"))) == std::vector<std::string>{"crank", "triad"});
    // Driving the ternary's orientation breaks the triad up: no triad kernel.
    for (const std::string& kernel : kernels(compile(triad, planFor(triad, "tilt")))) CHECK(kernel != "triad");
    const Mechanism stephenson = sample("stephenson3.yaml");
    const std::vector<std::string> byRam = kernels(compile(stephenson, planFor(stephenson, "ram")));
    CHECK(std::count(byRam.begin(), byRam.end(), "triad") == 1);
    CHECK(toString(KernelKind::triad) == "triad");
}

TEST_CASE("triad.yaml: the kernel's sweeps agree with the plan's numeric solve, with no fallback")
{
    Log log;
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
    Log log;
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
    Log log;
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
    Log log;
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
