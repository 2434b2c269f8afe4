// Comparing a compiled program's kernels with the plan's passes (solveKinematics +
// solveReactions): both paths over the same configurations, each warm-started from its own
// previous one; the statuses must agree and the values to ~1e-10 of their scale. The
// library's log is kept to count the configurations a kernel hands to the numeric solve.
#pragma once

#include <doctest/doctest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dyad/assur/kinematics.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"

namespace dyad::test::kernels {

inline Mechanism sample(const std::string& file) { return loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/" + file); }

inline Plan planFor(const Mechanism& m, const std::string& actuator)
{
    const ActuatorId id[] = {m.actuatorId(actuator)};
    return decompose(m, id);
}

inline Plan planFor(const Mechanism& m, const std::vector<std::string>& actuators)
{
    std::vector<ActuatorId> ids;
    for (const std::string& name : actuators) ids.push_back(m.actuatorId(name));
    return decompose(m, ids);
}

inline std::vector<std::string> kernelNames(const Program& program)
{
    std::vector<std::string> out;
    for (std::size_t g = 0; g < program.plan().groups.size(); ++g) out.emplace_back(toString(program.kernel(g)));
    return out;
}

/// The library's log, kept in a ring buffer: the program logs each configuration a kernel
/// hands to the numeric solve ("<kernel> kernel of <group>: ..."; `kernel` names it).
struct Log {
    std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(4096);
    std::string kernel;
    explicit Log(std::string kernelName) : kernel(std::move(kernelName))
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
            if (line.find(kernel + " kernel of") != std::string::npos) ++count;
        return count;
    }
};

inline bool near(double a, double b, double scale, double tol = 1e-10) { return std::abs(a - b) <= tol * scale; }

/// Both paths, each with its own state, warm-started from its previous configuration.
struct Paths {
    const Mechanism& m;
    const Plan& plan;
    Data data;
    /// The forces' reference: every group's equilibrium by the numeric method (J_kkᵀλ = W).
    Program referenceProgram;
    ProgramState numericForces;
    Program program;
    ProgramState state;
    int solved = 0, forceSolved = 0;
    bool compareValues = true;       ///< else only the statuses (at a singular point the values are ill-conditioned)
    double motionTolerance = 1e-10;  ///< positions and velocities, relative to their scales
    double accelerationTolerance = 1e-10;  ///< relative to the accelerations' scale
    double forceTolerance = 1e-10;         ///< relative to the largest force

    Paths(const Mechanism& mechanism, const Plan& p)
        : m(mechanism),
          plan(p),
          data(mechanism, p),
          referenceProgram(compile(mechanism, decompose(mechanism, p.actuators, Method::numeric))),
          numericForces(referenceProgram),
          program(compile(mechanism, p)),
          state(program)
    {
    }

    /// The driver from `drawn` outwards, at x = drawn·(1 + direction·0.002·k) for k = 1 … 800,
    /// until a step fails (only the statuses compared: near the singularity the values are
    /// ill-conditioned). Returns whether one failed.
    bool outToFailure(double drawn, double direction, double xd, double xdd)
    {
        compareValues = false;
        for (int k = 1; k <= 800; ++k) {
            CAPTURE(k);
            if (step(drawn * (1.0 + direction * 0.002 * k), xd, xdd) != "ok") return true;
        }
        return false;
    }

    /// One configuration through both; the statuses (and where they fail) must agree, the
    /// values to ~1e-10 of their scale. Returns the status's name.
    std::string step(double x, double xd, double xdd) { return std::string(toString(solve(x, xd, xdd))); }

    StepStatus solve(double x, double xd, double xdd)
    {
        const double xs[] = {x}, xds[] = {xd}, xdds[] = {xdd};
        return solve(std::span<const double>(xs), xds, xdds);
    }

    /// One configuration of every driver (by plan actuator).
    StepStatus solve(std::span<const double> xs, std::span<const double> xds, std::span<const double> xdds)
    {
        const Outcome reference = solveKinematics(m, plan, data, xs, xds, xdds);
        const Outcome compiled = solveMotion(program, state, xs, xds, xdds);
        REQUIRE(toString(compiled.status) == toString(reference.status));
        CHECK(compiled.group == reference.group);
        CHECK(compiled.stage == reference.stage);
        if (!reference.ok()) return reference.status;
        ++solved;
        if (!compareValues) {
            const Outcome referenceForces = solveForces(referenceProgram, numericForces, data.bodies);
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
            CHECK(near(c.r.x(), r.r.x(), L, motionTolerance));
            CHECK(near(c.r.y(), r.r.y(), L, motionTolerance));
            CHECK(near(c.phi, r.phi, 1.0, motionTolerance));
            CHECK(near(c.c, r.c, 1.0, motionTolerance));
            CHECK(near(c.s, r.s, 1.0, motionTolerance));
            CHECK(near(c.v.x(), r.v.x(), rate * L, motionTolerance));
            CHECK(near(c.v.y(), r.v.y(), rate * L, motionTolerance));
            CHECK(near(c.omega, r.omega, rate, motionTolerance));
            CHECK(near(c.a.x(), r.a.x(), acceleration * L, accelerationTolerance));
            CHECK(near(c.a.y(), r.a.y(), acceleration * L, accelerationTolerance));
            CHECK(near(c.alpha, r.alpha, acceleration, accelerationTolerance));
        }
        const Outcome referenceForces = solveForces(referenceProgram, numericForces, data.bodies);
        const Outcome compiledForces = solveForces(program, state);
        REQUIRE(toString(compiledForces.status) == toString(referenceForces.status));
        if (!referenceForces.ok()) return referenceForces.status;
        ++forceSolved;
        double force = 1e-300;
        for (const JointReaction& r : numericForces.reactions()) force = std::max(force, r.force.norm());
        for (double e : numericForces.efforts()) force = std::max(force, std::abs(e) / L);
        for (std::size_t j = 0; j < numericForces.reactions().size(); ++j) {
            CAPTURE(m.joints()[j].name);
            CHECK(near(state.reactions()[j].force.x(), numericForces.reactions()[j].force.x(), force, forceTolerance));
            CHECK(near(state.reactions()[j].force.y(), numericForces.reactions()[j].force.y(), force, forceTolerance));
        }
        for (std::size_t a = 0; a < numericForces.efforts().size(); ++a)
            CHECK(near(state.efforts()[a], numericForces.efforts()[a], force * L, forceTolerance));
        return StepStatus::ok;
    }
};

/// Sweeps x from `from` to `to` in `steps` steps through both paths; the number of ok steps.
inline int sweep(const Mechanism& m, const Plan& plan, double from, double to, int steps, Log& log, int& fallbacks)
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

}  // namespace dyad::test::kernels
