// `dyad analyze MODEL [--csv F] [--json F] [--actuator NAME]...`: every step of the sweep
// with its status, every link's pose, rates and accelerations, every point's position,
// velocity and acceleration, and per actuator its effort and every joint reaction.
// Values that could not be solved at a step are empty cells (CSV) or null (JSON) — never
// NaN or inf. Dead points (at a step, or between two steps where a rate ratio changes sign)
// are a flag per step and actuator, and a list (JSON).
#include <fmt/format.h>

#include <fstream>
#include <iostream>

#include "analysis_output.hpp"
#include "commands.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "format.hpp"
#include "progress.hpp"

namespace dyad::cli {

namespace {

template <class Writer>
void writeTo(const std::string& file, Writer writer)
{
    if (file == "-") {
        writer(std::cout);
        return;
    }
    std::ofstream out(file);
    if (!out) throw UsageError(fmt::format("cannot write {}", echoed(file)));
    writer(out);
}

}  // namespace

int runAnalyze(const Options& options)
{
    const Mechanism m = loadMechanism(options.model);
    AnalysisOptions analysisOptions;
    analysisOptions.method = parseMethod(options.method);
    analysisOptions.threads = options.threads;
    for (const std::string& name : options.actuators)
        analysisOptions.only.push_back(findActuator(m, name, "--actuator"));
    TerminalProgress progress(options.quiet);
    analysisOptions.onProgress = [&](std::size_t done, std::size_t total) { progress.update("analyze", done, total); };
    const Analysis analysis = analyze(m, analysisOptions);
    const auto writing = [&](const char* label) {
        return [&progress, label](std::size_t done, std::size_t total) { progress.update(label, done, total); };
    };
    if (!options.csvFile.empty())
        writeTo(options.csvFile, [&](std::ostream& o) { writeCsv(o, m, analysis, writing("write CSV")); });
    if (!options.jsonFile.empty())
        writeTo(options.jsonFile, [&](std::ostream& o) { writeJson(o, m, analysis, writing("write JSON")); });
    progress.finish();
    std::size_t failed = 0, dead = 0;
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const AnalysisStep& step = analysis.steps[k];
        if (!step.kinematics.ok()) {
            ++failed;
            std::cerr << fmt::format("dyad: step {}: {}\n", k, describe(step.kinematics));
        }
        for (std::size_t s = 0; s < step.forces.size(); ++s)
            if (step.forces[s].outcome.status == StepStatus::deadPoint) {
                ++dead;
                const ForceStep& f = step.forces[s];
                if (analysis.sets[s].actuators.size() == 1)
                    std::cerr << fmt::format("dyad: step {}: actuator {}: dead point (rate ratio {:.3g})\n", k,
                                             analysis.sets[s].name, f.rateRatios.empty() ? 0.0 : f.rateRatios[0]);
                else
                    std::cerr << fmt::format("dyad: step {}: actuator set {}: dead point (rate conditioning {:.3g})\n",
                                             k, analysis.sets[s].name, f.rateConditioning);
            }
    }
    std::size_t between = 0;
    for (const DeadPoint& d : analysis.deadPoints) {
        if (!d.betweenSteps) continue;
        ++between;
        std::string where;
        for (std::size_t k = 0; k < d.coordinates.size(); ++k) {
            const Actuator& driver = m.actuator(m.motion().drivers[k].actuator);
            where += fmt::format("{}{} ≈ {}", k ? ", " : "", driver.name, formatCoordinate(driver, d.coordinates[k]));
        }
        std::cerr << fmt::format("dyad: between steps {} and {}: actuator{} {}: dead point (at {})\n", d.step,
                                 d.step + 1, analysis.sets[d.set].actuators.size() == 1 ? "" : " set",
                                 analysis.sets[d.set].name, where);
    }
    if (options.csvFile.empty() && options.jsonFile.empty())
        std::cout << fmt::format(
            "{}: {} steps, {} failed, {} dead-point steps, {} dead point(s) between steps (use --csv or --json to "
            "write them)\n",
            m.name(), analysis.steps.size(), failed, dead, between);
    return failed + dead + between > 0 ? 1 : 0;
}

}  // namespace dyad::cli
