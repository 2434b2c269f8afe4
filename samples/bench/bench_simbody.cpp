// The four-bar in Simbody 3.7 against the compiled program (docs/benchmarks.md), in one
// binary: what a user would pick instead of dyad for the same question. Simbody's model
// (simbody_fourbar.cpp) is the same four-bar (bench::grashofFourBar: geometry, masses,
// inertias, gravity) with the crank's motion prescribed. Per configuration Simbody
// prescribes and projects q (Newton from the previous configuration) and u, realizes
// Acceleration, and reads the motion's torque, the reactions at O, P, Q, R and ω, α of
// coupler and rocker: the lean hand form's outputs. Before timing, every output is
// checked against the program's to 1e-9 (the benchmark fails otherwise).
//
//   bench_simbody --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "bench_support.hpp"
#include "dyad/dynamics/program.hpp"
#include "fourbar.hpp"
#include "simbody_fourbar.hpp"

namespace {

/// The lean form's outputs of one configuration, by Simbody or by the program.
struct FourBarOutputs {
    double torque = 0.0;
    dyad::Vec2 FO{0, 0}, FP{0, 0}, FQ{0, 0}, FR{0, 0};  // by JointReaction's convention: links[0] on links[1]
    double omega2 = 0.0, omega3 = 0.0, alpha2 = 0.0, alpha3 = 0.0;
};

FourBarOutputs fromSimbody(const dyad::bench::FourBarResult& r)
{
    const auto vec = [](const std::array<double, 2>& v) { return dyad::Vec2(v[0], v[1]); };
    return {r.torque, vec(r.FO), vec(r.FP), vec(r.FQ), vec(r.FR), r.omega2, r.omega3, r.alpha2, r.alpha3};
}

/// The mechanism's four-bar data for Simbody.
dyad::bench::FourBarModel simbodyModel(const dyad::Mechanism& m)
{
    const auto point = [&](const char* name) {
        const dyad::Vec2 p = m.points()[m.pointId(name).index()].position;
        return dyad::bench::FourBarModel::Point{p.x(), p.y()};
    };
    dyad::bench::FourBarModel model;
    model.O = point("O");
    model.P = point("P");
    model.Q = point("Q");
    model.R = point("R");
    int k = 0;
    for (const char* name : {"crank", "coupler", "rocker"}) {
        const dyad::MassProperties& mass = *m.links()[m.linkId(name).index()].mass;
        model.mass[k] = mass.mass;
        model.inertia[k] = mass.inertia;
        model.com[k] = {mass.com.x(), mass.com.y()};
        ++k;
    }
    model.gravity = {m.gravity().x(), m.gravity().y()};
    model.crankAngle = dyad::drawnCoordinate(m, dyad::ActuatorId{0});
    return model;
}

struct Fixture {
    dyad::Mechanism mechanism = dyad::bench::grashofFourBar();
    dyad::bench::Pass pass = dyad::bench::motionPass(mechanism);
    dyad::Plan plan = dyad::decompose(mechanism, dyad::bench::motionActuators(mechanism));
    dyad::JointId O = mechanism.jointId("O"), P = mechanism.jointId("P"), Q = mechanism.jointId("Q"),
                  R = mechanism.jointId("R");
    dyad::LinkId coupler = mechanism.linkId("coupler"), rocker = mechanism.linkId("rocker");
};

Fixture& fixture()
{
    static Fixture f;
    return f;
}

/// The lean outputs of a program state.
FourBarOutputs programOutputs(const Fixture& f, const dyad::ProgramState& st)
{
    FourBarOutputs o;
    o.torque = st.efforts()[0];
    o.FO = st.reaction(f.O).force;
    o.FP = st.reaction(f.P).force;
    o.FQ = st.reaction(f.Q).force;
    o.FR = st.reaction(f.R).force;
    o.omega2 = st.body(f.coupler).omega;
    o.omega3 = st.body(f.rocker).omega;
    o.alpha2 = st.body(f.coupler).alpha;
    o.alpha3 = st.body(f.rocker).alpha;
    return o;
}

/// The largest difference of two outputs: forces relative to the pass's largest pin force,
/// the torque to that times the length scale, rates and accelerations to 1 + |value|.
double difference(const FourBarOutputs& a, const FourBarOutputs& b, double force, double length)
{
    const auto rate = [](double x, double y) { return std::abs(x - y) / (1.0 + std::abs(y)); };
    return std::max({std::abs(a.torque - b.torque) / (force * length), (a.FO - b.FO).norm() / force,
                     (a.FP - b.FP).norm() / force, (a.FQ - b.FQ).norm() / force, (a.FR - b.FR).norm() / force,
                     rate(a.omega2, b.omega2), rate(a.omega3, b.omega3), rate(a.alpha2, b.alpha2),
                     rate(a.alpha3, b.alpha3)});
}

void runSimbody(benchmark::State& state)
{
    Fixture& f = fixture();
    const dyad::Program program = dyad::compile(f.mechanism, f.plan);
    dyad::ProgramState st(program);
    dyad::bench::SimbodyFourBar simbody(simbodyModel(f.mechanism));
    std::vector<FourBarOutputs> mine, theirs;
    double force = 0.0;
    for (std::size_t k = 0; k < f.pass.size(); ++k) {
        if (!dyad::evaluate(program, st, f.pass.x[k], f.pass.xd[k], f.pass.xdd[k]).ok()) {
            state.SkipWithError("the program failed on the pass");
            return;
        }
        mine.push_back(programOutputs(f, st));
        dyad::bench::FourBarResult result;
        simbody.solve(f.pass.x[k][0], f.pass.xd[k][0], f.pass.xdd[k][0], result);
        theirs.push_back(fromSimbody(result));
        for (const dyad::JointReaction& r : st.reactions()) force = std::max(force, r.force.norm());
    }
    double worst = 0.0;
    for (std::size_t k = 0; k < f.pass.size(); ++k)
        worst = std::max(worst, difference(theirs[k], mine[k], force, f.mechanism.lengthScale()));
    state.counters["difference"] = worst;
    if (!(worst < 1e-9)) {
        std::fprintf(stderr, "Simbody and the program differ by %.3e\n", worst);
        state.SkipWithError("Simbody disagrees with the program");
        return;
    }
    dyad::bench::FourBarResult out;
    for (auto _ : state) {
        for (std::size_t k = 0; k < f.pass.size(); ++k) {
            simbody.solve(f.pass.x[k][0], f.pass.xd[k][0], f.pass.xdd[k][0], out);
            benchmark::DoNotOptimize(out);
        }
        benchmark::ClobberMemory();
    }
    state.counters["s_per_config"] =
        benchmark::Counter(static_cast<double>(f.pass.size()),
                           benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

/// The program with everything analyze writes, or (`lean`) the lean form's outputs.
void runProgram(benchmark::State& state, bool lean)
{
    Fixture& f = fixture();
    dyad::Outputs outputs;
    if (lean) {
        outputs.allMotion = false;
        outputs.motionOf = {f.coupler, f.rocker};
        outputs.angles = false;
    }
    const dyad::Program program = dyad::compile(f.mechanism, f.plan, outputs);
    dyad::ProgramState st(program);
    for (auto _ : state) {
        for (std::size_t k = 0; k < f.pass.size(); ++k) {
            dyad::Outcome o = dyad::evaluate(program, st, f.pass.x[k], f.pass.xd[k], f.pass.xdd[k]);
            benchmark::DoNotOptimize(o);
        }
        benchmark::ClobberMemory();
    }
    state.counters["s_per_config"] =
        benchmark::Counter(static_cast<double>(f.pass.size()),
                           benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

/// The medians (or single runs) of s_per_config, by benchmark name.
class MedianReporter : public benchmark::ConsoleReporter {
public:
    std::map<std::string, double> perConfig;
    void ReportRuns(const std::vector<Run>& runs) override
    {
        for (const Run& run : runs) {
            const auto it = run.counters.find("s_per_config");
            if (it == run.counters.end()) continue;
            const std::string name = run.run_name.function_name;
            if (run.run_type == Run::RT_Aggregate && run.aggregate_name == "median") {
                perConfig[name] = it->second.value;
                medians_[name] = true;
            }
            else if (run.run_type == Run::RT_Iteration && !medians_[name])
                perConfig[name] = it->second.value;
        }
        ConsoleReporter::ReportRuns(runs);
    }

private:
    std::map<std::string, bool> medians_;
};

}  // namespace

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RegisterBenchmark("simbody/fourbar/simbody", runSimbody);
    benchmark::RegisterBenchmark("simbody/fourbar/program", runProgram, false);
    benchmark::RegisterBenchmark("simbody/fourbar/program-lean", runProgram, true);
    MedianReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    const auto& t = reporter.perConfig;
    const auto get = [&](const char* name) {
        const auto it = t.find(name);
        return it == t.end() ? 0.0 : it->second;
    };
    const double simbody = get("simbody/fourbar/simbody"), program = get("simbody/fourbar/program"),
                 lean = get("simbody/fourbar/program-lean");
    if (simbody > 0.0 && program > 0.0 && lean > 0.0)
        std::printf(
            "\nfour-bar: Simbody %.0f ns, program %.1f ns, program-lean %.1f ns: Simbody/program = %.0f, "
            "Simbody/program-lean = %.0f\n",
            simbody * 1e9, program * 1e9, lean * 1e9, simbody / program, simbody / lean);
    benchmark::Shutdown();
    return 0;
}
