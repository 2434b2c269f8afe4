// The tool end to end (docs/benchmarks.md, "The tool"): the paper's four-bar
// (samples/fourbar.yaml) with both actuators, at <steps> steps of its motion.
//   tool/kernels/<steps>      what the analysis runs per step: the motion plan's kinematics
//                             and the reactions of every actuator set's force plan
//   tool/analyze/<steps>      dyad::analyze()
//   tool/summaries/<steps>    dyad::analyze() without the steps kept (AnalysisOptions::keepSteps),
//                             as `dyad report` runs it
//   tool/report/<steps>       `dyad report` (load, analyze, the text report) into a null stream
//   tool/csv/<steps>, tool/json/<steps>                the buffered writers of `analyze`
//   tool/csv_stream/<steps>, tool/json_stream/<steps>  the std::ostream reference writers
//                             (tests/support/cli_reference_writers.hpp)
// Counters: s_per_step (CPU time per step), bytes_per_second and MB for the writers.
//
//   bench_tool --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
//              --benchmark_out=samples/bench/results/tool.json --benchmark_out_format=json
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <streambuf>
#include <string>

#include "analysis_output.hpp"
#include "bench_support.hpp"
#include "commands.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "dyad/dynamics/program.hpp"
#include "support/cli_reference_writers.hpp"

using namespace dyad;

namespace {

/// A stream buffer that counts and drops what is written to it.
class CountingBuffer : public std::streambuf {
public:
    std::size_t count = 0;

protected:
    std::streamsize xsputn(const char* /*text*/, std::streamsize n) override
    {
        count += static_cast<std::size_t>(n);
        return n;
    }
    int_type overflow(int_type c) override
    {
        if (c != traits_type::eof()) ++count;
        return traits_type::not_eof(c);
    }
};

std::string fourbarText(int steps)
{
    std::ifstream in(std::string(DYAD_SAMPLES_DIR) + "/fourbar.yaml");
    std::stringstream text;
    text << in.rdbuf();
    std::string model = text.str();
    const std::size_t at = model.find("steps: 49");
    if (at == std::string::npos) throw std::runtime_error("samples/fourbar.yaml: no 'steps: 49'");
    model.replace(at, 9, "steps: " + std::to_string(steps));
    return model;
}

/// The model file with `steps` steps (for `dyad report`, which reads a file).
std::string fourbarFile(int steps)
{
    const std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("dyad-bench-tool-" + std::to_string(steps) + ".yaml");
    std::ofstream(path) << fourbarText(steps);
    return path.string();
}

struct Fixture {
    Mechanism mechanism;
    Analysis analysis;
    explicit Fixture(int steps)
        : mechanism(loadMechanismFromString(fourbarText(steps), "fourbar.yaml")), analysis(analyze(mechanism))
    {
    }
};

/// One fixture per step count (built on first use, kept for every repetition).
Fixture& fixture(int steps)
{
    static std::map<int, std::unique_ptr<Fixture>> fixtures;
    auto& f = fixtures[steps];
    if (!f) f = std::make_unique<Fixture>(steps);
    return *f;
}

void perStep(benchmark::State& state, std::size_t steps)
{
    state.counters["s_per_step"] = benchmark::Counter(static_cast<double>(state.iterations() * steps),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void kernels(benchmark::State& state)
{
    const auto steps = static_cast<int>(state.range(0));
    Fixture& f = fixture(steps);
    const Mechanism& m = f.mechanism;
    bench::Runner runner(m, Method::plan);
    std::vector<Program> forces;
    std::vector<ProgramState> forceStates;
    for (const Plan& plan : f.analysis.forcePlans) forces.push_back(compile(m, plan));
    for (const Program& program : forces) forceStates.emplace_back(program);
    const bench::Pass pass = bench::motionPass(m, false);
    for (auto _ : state) {
        for (std::size_t k = 0; k < pass.size(); ++k) {
            Outcome o =
                solveKinematics(m, runner.plan, runner.data, pass.x[k], pass.xd[k], pass.xdd[k], runner.options);
            for (std::size_t s = 0; s < forces.size() && o.ok(); ++s)
                o = solveForces(forces[s], forceStates[s], runner.data.bodies);
            benchmark::DoNotOptimize(o);
        }
    }
    perStep(state, pass.size());
}

void analyzeSweep(benchmark::State& state)
{
    const auto steps = static_cast<int>(state.range(0));
    const Mechanism& m = fixture(steps).mechanism;
    for (auto _ : state) {
        Analysis analysis = analyze(m);
        benchmark::DoNotOptimize(analysis.steps.size());
    }
    perStep(state, static_cast<std::size_t>(steps));
}

void summaries(benchmark::State& state)
{
    const auto steps = static_cast<int>(state.range(0));
    const Mechanism& m = fixture(steps).mechanism;
    AnalysisOptions options;
    options.keepSteps = false;
    for (auto _ : state) {
        Analysis analysis = analyze(m, options);
        benchmark::DoNotOptimize(analysis.summaries.data());
    }
    perStep(state, static_cast<std::size_t>(steps));
}

void report(benchmark::State& state)
{
    const auto steps = static_cast<int>(state.range(0));
    cli::Options options;
    options.command = "report";
    options.model = fourbarFile(steps);
    CountingBuffer sink;
    std::streambuf* const cout = std::cout.rdbuf(&sink);
    for (auto _ : state) benchmark::DoNotOptimize(cli::runReport(options));
    std::cout.rdbuf(cout);
    perStep(state, static_cast<std::size_t>(steps));
    std::filesystem::remove(options.model);
}

template <class Writer>
void writer(benchmark::State& state, Writer write)
{
    const auto steps = static_cast<int>(state.range(0));
    Fixture& f = fixture(steps);
    std::size_t bytes = 0;
    for (auto _ : state) {
        CountingBuffer sink;
        std::ostream out(&sink);
        write(out, f.mechanism, f.analysis);
        bytes = sink.count;
    }
    state.SetBytesProcessed(static_cast<std::int64_t>(bytes) * state.iterations());
    state.counters["MB"] = static_cast<double>(bytes) / 1e6;
    perStep(state, static_cast<std::size_t>(steps));
}

void csv(benchmark::State& state)
{
    writer(state, [](std::ostream& o, const Mechanism& m, const Analysis& a) { cli::writeCsv(o, m, a); });
}
void json(benchmark::State& state)
{
    writer(state, [](std::ostream& o, const Mechanism& m, const Analysis& a) { cli::writeJson(o, m, a); });
}
void csvStream(benchmark::State& state)
{
    writer(state, [](std::ostream& o, const Mechanism& m, const Analysis& a) { cli::reference::writeCsv(o, m, a); });
}
void jsonStream(benchmark::State& state)
{
    writer(state, [](std::ostream& o, const Mechanism& m, const Analysis& a) { cli::reference::writeJson(o, m, a); });
}

}  // namespace

BENCHMARK(kernels)->Name("tool/kernels")->Arg(20000)->Unit(benchmark::kMillisecond);
BENCHMARK(analyzeSweep)->Name("tool/analyze")->Arg(20000)->Unit(benchmark::kMillisecond);
BENCHMARK(summaries)->Name("tool/summaries")->Arg(20000)->Unit(benchmark::kMillisecond);
BENCHMARK(report)->Name("tool/report")->Arg(20000)->Unit(benchmark::kMillisecond);
BENCHMARK(csv)->Name("tool/csv")->Arg(20000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(json)->Name("tool/json")->Arg(20000)->Arg(200000)->Unit(benchmark::kMillisecond);
BENCHMARK(csvStream)->Name("tool/csv_stream")->Arg(20000)->Unit(benchmark::kMillisecond);
BENCHMARK(jsonStream)->Name("tool/json_stream")->Arg(20000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
