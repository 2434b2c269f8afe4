// analyze() on threads (AnalysisOptions::threads): every recorded number and status bitwise
// the serial run's, for every sample and method, through failures and dead points; without
// the steps kept (AnalysisOptions::keepSteps), the same summaries. Runs under
// ThreadSanitizer (preset tsan).
#include <doctest/doctest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <fstream>
#include <numbers>
#include <optional>
#include <ranges>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "dyad/dynamics/batch.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;
namespace mech = dyad::test::mechanisms;

namespace {

/// Bitwise equality of doubles (NaN and −0 included), optionals and vectors of them.
bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
bool same(const std::optional<double>& a, const std::optional<double>& b)
{
    return a.has_value() == b.has_value() && (!a || same(*a, *b));
}
bool same(const Vec2& a, const Vec2& b) { return same(a.x(), b.x()) && same(a.y(), b.y()); }
bool same(const Outcome& a, const Outcome& b)
{
    return a.status == b.status && a.group == b.group && a.stage == b.stage && a.measureName == b.measureName &&
           same(a.measure, b.measure);
}
bool same(const BodyState& a, const BodyState& b)
{
    return same(a.r, b.r) && same(a.v, b.v) && same(a.a, b.a) && same(a.phi, b.phi) && same(a.c, b.c) &&
           same(a.s, b.s) && same(a.omega, b.omega) && same(a.alpha, b.alpha);
}
bool same(const JointReaction& a, const JointReaction& b)
{
    return same(a.force, b.force) && same(a.normal, b.normal) && same(a.moment, b.moment);
}
template <std::ranges::range A, std::ranges::range B>
bool same(const A& a, const B& b)
{
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!same(a[i], b[i])) return false;
    return true;
}
bool same(const ForceStep& a, const ForceStep& b)
{
    return same(a.outcome, b.outcome) && same(a.efforts, b.efforts) && same(a.rateRatios, b.rateRatios) &&
           same(a.rates, b.rates) && same(a.rateConditioning, b.rateConditioning) &&
           same(a.convertedEfforts, b.convertedEfforts) && same(a.reactions, b.reactions) &&
           same(a.virtualPowerResidual, b.virtualPowerResidual);
}

/// What two analyses hold beside their steps (the summaries, failures, pairs and dead
/// points), bitwise.
void checkSameSummaries(const Analysis& serial, const Analysis& threaded)
{
    REQUIRE(serial.sets.size() == threaded.sets.size());
    CHECK(serial.stepCount == threaded.stepCount);
    REQUIRE(serial.failures.size() == threaded.failures.size());
    for (std::size_t f = 0; f < serial.failures.size(); ++f) {
        CHECK(serial.failures[f].first == threaded.failures[f].first);
        CHECK(same(serial.failures[f].second, threaded.failures[f].second));
    }
    REQUIRE(serial.summaries.size() == threaded.summaries.size());
    for (std::size_t s = 0; s < serial.summaries.size(); ++s) {
        const SetSummary& a = serial.summaries[s];
        const SetSummary& b = threaded.summaries[s];
        CHECK(same(a.minEffort, b.minEffort));
        CHECK(same(a.maxEffort, b.maxEffort));
        CHECK(same(a.maxVirtualPowerResidual, b.maxVirtualPowerResidual));
        CHECK(a.solvedSteps == b.solvedSteps);
        CHECK(a.deadPointSteps == b.deadPointSteps);
    }
    REQUIRE(serial.pairs.size() == threaded.pairs.size());
    for (std::size_t p = 0; p < serial.pairs.size(); ++p) {
        const PairComparison& a = serial.pairs[p];
        const PairComparison& b = threaded.pairs[p];
        CHECK(a.first == b.first);
        CHECK(a.second == b.second);
        CHECK(a.predictedConditioning == b.predictedConditioning);
        CHECK(a.stepsCompared == b.stepsCompared);
        CHECK(same(a.maxDifference, b.maxDifference));
        CHECK(same(a.scale, b.scale));
    }
    REQUIRE(serial.deadPoints.size() == threaded.deadPoints.size());
    for (std::size_t d = 0; d < serial.deadPoints.size(); ++d) {
        const DeadPoint& a = serial.deadPoints[d];
        const DeadPoint& b = threaded.deadPoints[d];
        CHECK(a.set == b.set);
        CHECK(a.step == b.step);
        CHECK(a.betweenSteps == b.betweenSteps);
        CHECK(same(a.fraction, b.fraction));
        CHECK(same(a.coordinates, b.coordinates));
        CHECK(same(a.measure, b.measure));
        CHECK(same(a.measureAfter, b.measureAfter));
    }
}

/// The summaries and failures of an analysis with its steps kept against the same read
/// off its steps: the extremes of the solved efforts, the largest residual, the counts.
void checkSummariesOfSteps(const Analysis& analysis)
{
    REQUIRE(analysis.stepCount == analysis.steps.size());
    std::vector<std::pair<std::size_t, Outcome>> failures;
    for (std::size_t k = 0; k < analysis.steps.size(); ++k)
        if (!analysis.steps[k].kinematics.ok()) failures.emplace_back(k, analysis.steps[k].kinematics);
    REQUIRE(failures.size() == analysis.failures.size());
    for (std::size_t f = 0; f < failures.size(); ++f) {
        CHECK(failures[f].first == analysis.failures[f].first);
        CHECK(same(failures[f].second, analysis.failures[f].second));
    }
    for (std::size_t s = 0; s < analysis.summaries.size(); ++s) {
        CAPTURE(s);
        const std::size_t n = analysis.sets[s].actuators.size();
        std::vector<std::optional<double>> low(n), high(n);
        std::optional<double> residual;
        std::size_t solved = 0, dead = 0;
        for (const AnalysisStep& step : analysis.steps) {
            if (step.forces.size() <= s) continue;
            const ForceStep& f = step.forces[s];
            solved += f.outcome.ok() ? 1 : 0;
            dead += f.outcome.status == StepStatus::deadPoint ? 1 : 0;
            if (f.virtualPowerResidual) residual = std::max(residual.value_or(0.0), *f.virtualPowerResidual);
            for (std::size_t a = 0; a < n; ++a) {
                if (!f.efforts[a]) continue;
                if (!low[a] || *f.efforts[a] < *low[a]) low[a] = f.efforts[a];
                if (!high[a] || *f.efforts[a] > *high[a]) high[a] = f.efforts[a];
            }
        }
        const SetSummary& summary = analysis.summaries[s];
        CHECK(same(summary.minEffort, low));
        CHECK(same(summary.maxEffort, high));
        CHECK(same(summary.maxVirtualPowerResidual, residual));
        CHECK(summary.solvedSteps == solved);
        CHECK(summary.deadPointSteps == dead);
    }
}

/// Every recorded number and status of two analyses, bitwise; the step of a mismatch in CHECKs.
void checkSame(const Analysis& serial, const Analysis& threaded)
{
    REQUIRE(serial.steps.size() == threaded.steps.size());
    REQUIRE(serial.sets.size() == threaded.sets.size());
    for (std::size_t k = 0; k < serial.steps.size(); ++k) {
        CAPTURE(k);
        const AnalysisStep& a = serial.steps[k];
        const AnalysisStep& b = threaded.steps[k];
        REQUIRE(same(a.coordinates, b.coordinates));
        REQUIRE(same(a.kinematics, b.kinematics));
        REQUIRE(same(a.bodies, b.bodies));
        REQUIRE(a.forces.size() == b.forces.size());
        for (std::size_t s = 0; s < a.forces.size(); ++s) {
            CAPTURE(s);
            REQUIRE(same(a.forces[s], b.forces[s]));
        }
    }
    checkSameSummaries(serial, threaded);
}

/// What the comparison must have seen for the threads to have mattered: statuses other than
/// ok, counted over the steps and sets.
struct Seen {
    std::size_t steps = 0, failedKinematics = 0, deadPoints = 0, failedForces = 0;
};

Seen analyzeOnThreads(const Mechanism& mechanism, Method method)
{
    AnalysisOptions serialOptions;
    serialOptions.method = method;
    serialOptions.threads = 1;
    const Analysis serial = analyze(mechanism, serialOptions);
    Seen seen;
    seen.steps = serial.steps.size();
    for (const AnalysisStep& step : serial.steps) {
        seen.failedKinematics += step.kinematics.ok() ? 0 : 1;
        for (const ForceStep& f : step.forces) {
            seen.deadPoints += f.outcome.status == StepStatus::deadPoint ? 1 : 0;
            seen.failedForces += f.outcome.ok() ? 0 : 1;
        }
    }
    seen.deadPoints += serial.deadPoints.size();
    checkSummariesOfSteps(serial);
    for (unsigned threads : {2u, 0u}) {
        CAPTURE(threads);
        AnalysisOptions options = serialOptions;
        options.threads = threads;
        checkSame(serial, analyze(mechanism, options));
    }
    // Without the steps kept: no step, the same summaries on any thread count.
    for (unsigned threads : {1u, 2u}) {
        CAPTURE(threads);
        AnalysisOptions options = serialOptions;
        options.threads = threads;
        options.keepSteps = false;
        const Analysis summaries = analyze(mechanism, options);
        CHECK(summaries.steps.empty());
        checkSameSummaries(serial, summaries);
    }
    return seen;
}

std::string readSample(const std::string& name)
{
    std::ifstream in(std::string(DYAD_SAMPLES_DIR) + "/" + name + ".yaml");
    REQUIRE(in);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

/// A sample with its motion in `steps` steps (several blocks of the force pass).
Mechanism withSteps(const std::string& name, int steps, const std::string& from = {}, const std::string& to = {})
{
    std::string text =
        std::regex_replace(readSample(name), std::regex(R"(steps: *[0-9]+)"), "steps: " + std::to_string(steps));
    if (!from.empty()) text = std::regex_replace(text, std::regex(from), to);
    return loadMechanismFromString(text, name + ".yaml");
}

constexpr Method kMethods[] = {Method::plan, Method::numeric, Method::global};

}  // namespace

TEST_CASE("analyze on threads: every sample and method bitwise the serial run")
{
    INFO("parallel build: " << parallelBuild());
    const char* samples[] = {"five-bar",     "fourbar-coupler", "fourbar", "offset-slider", "pingpong",
                             "quick-return", "shelf-alias",     "shelf",   "slider-crank",  "stephenson3-aux",
                             "stephenson3",  "triad",           "watt2"};
    std::size_t deadPoints = 0;
    for (const char* name : samples) {
        CAPTURE(name);
        const Mechanism m = withSteps(name, 600);
        for (Method method : kMethods) {
            CAPTURE(static_cast<int>(method));
            const Seen seen = analyzeOnThreads(m, method);
            CHECK(seen.steps == 600);
            deadPoints += seen.deadPoints;
        }
    }
    CHECK(deadPoints > 0);  // the samples' dead points are among the values compared
}

TEST_CASE("analyze on threads: through dead points and failed steps, bitwise the serial run")
{
    // The paper's four-bar over a full turn: the cylinder's two dead points (O, P and A in
    // line), at steps and between steps.
    const Mechanism turn = withSteps("fourbar", 1441, R"(to: *140 deg)", "to: 380 deg");
    for (Method method : kMethods) {
        CAPTURE(static_cast<int>(method));
        const Seen seen = analyzeOnThreads(turn, method);
        CHECK(seen.deadPoints > 0);
    }
    // A non-Grashof four-bar driven past its toggle: the steps beyond it fail (no assembly,
    // or the toggle crossed), the sweep goes on; a torque on the rocker is the second set.
    auto b = mech::nonGrashofFourBar();
    b.torque("shaft", "rocker").analysis(AnalysisMode::kinetostatic);
    b.drive("motor", 0.0, 2.0 * std::numbers::pi, 900, 10.0, 2.0);
    const Mechanism toggle = b.build();
    for (Method method : kMethods) {
        CAPTURE(static_cast<int>(method));
        const Seen seen = analyzeOnThreads(toggle, method);
        CHECK(seen.failedKinematics > 0);
        CHECK(seen.failedKinematics < seen.steps);
        CHECK(seen.deadPoints > 0);
    }
}
