// Scaling and the cost of decomposition (docs/benchmarks.md): a chain of N four-bars,
// each RRR dyad driven by the previous stage's rocker, 2N+1 moving links.
//   chain/<method>/<N>   time per configuration (full kinematics + kinetostatics),
//                        counter s_per_group = s_per_config / N
//   chain/program/<N>    the same by the compiled program (everything analyze writes)
//   decompose/<links>    decompose() of a chain with about that many links (plan method)
// The global (dense) method only up to N = 100: its cost is cubic.
//
//   bench_scaling --benchmark_min_time=0.05 --benchmark_out=samples/bench/results/scaling.json
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "bench_support.hpp"
#include "dyad/dynamics/program.hpp"

using namespace dyad;

namespace {

/// Stage 0: crank {G0, P0}; stage k ≥ 1: coupler_k {P(k−1), Q_k} and rocker_k {G_k, Q_k, P_k}
/// with G_k = (k, 0), P_k = G_k + (0.2, 0.3), Q_k = G_k + (−0.1, 0.65): every stage is the
/// Grashof four-bar of samples/fourbar.yaml, its input the previous stage's rocker.
Mechanism chain(int stages)
{
    // Built as a MechanismSpec with indices (the test builder's name look-ups are linear).
    MechanismSpec spec;
    spec.name = "chain of " + std::to_string(stages) + " four-bars";
    const auto point = [&](double x, double y) {
        spec.points.push_back(Point{"p" + std::to_string(spec.points.size()), Vec2(x, y)});
        return PointId{static_cast<std::uint32_t>(spec.points.size() - 1)};
    };
    const auto link = [&](std::vector<PointId> points, double mass) {
        Link l;
        l.name = "l" + std::to_string(spec.links.size());
        l.points = std::move(points);
        const Vec2 a = spec.points[l.points[0].index()].position, b = spec.points[l.points[1].index()].position;
        l.mass = MassProperties{mass, 0.5 * (a + b), mass * (b - a).squaredNorm() / 12.0};
        spec.links.push_back(l);
        return LinkId{static_cast<std::uint32_t>(spec.links.size() - 1)};
    };
    const auto revolute = [&](PointId at, LinkId a, LinkId b) {
        spec.joints.push_back(
            Joint{"j" + std::to_string(spec.joints.size()), JointType::revolute, {a, b}, at, Vec2(1, 0), {}});
        return JointId{static_cast<std::uint32_t>(spec.joints.size() - 1)};
    };
    spec.links.push_back(Link{"ground", {}, std::nullopt, std::nullopt, {}, 0.0, {}});
    std::vector<PointId> G, P;
    for (int k = 0; k <= stages; ++k) {
        G.push_back(point(k, 0.0));
        P.push_back(point(k + 0.2, 0.3));
        spec.links[0].points.push_back(G.back());
    }
    LinkId previous = link({G[0], P[0]}, 1.0);
    const JointId motor = revolute(G[0], kGround, previous);
    for (int k = 1; k <= stages; ++k) {
        const PointId Q = point(k - 0.1, 0.65);
        const LinkId coupler = link({P[k - 1], Q}, 2.0);
        const LinkId rocker = link({G[k], Q, P[k]}, 1.5);
        revolute(P[k - 1], previous, coupler);
        revolute(Q, coupler, rocker);
        revolute(G[k], kGround, rocker);
        previous = rocker;
    }
    Actuator a;
    a.name = "motor";
    a.type = ActuatorType::angle;
    a.joint = motor;
    spec.actuators.push_back(a);
    const double start = std::atan2(0.3, 0.2);
    spec.motion.drivers.push_back(Driver{ActuatorId{0}, start, start + 0.4, 10.0, 3.0, {}});
    spec.motion.steps = 5;
    return Mechanism(spec);
}

const Mechanism& cachedChain(int stages)
{
    static std::map<int, std::unique_ptr<Mechanism>> cache;
    auto& slot = cache[stages];
    if (!slot) slot = std::make_unique<Mechanism>(chain(stages));
    return *slot;
}

/// Times `step` (one configuration: x, xd, xdd → Outcome) over the chain's motion pass.
template <class Step>
void timeChainPass(benchmark::State& state, int stages, const bench::Pass& pass, Step step)
{
    int failures = 0;
    for (std::size_t k = 0; k < pass.size(); ++k)
        if (!step(pass.x[k], pass.xd[k], pass.xdd[k]).ok()) ++failures;
    for (auto _ : state) {
        for (std::size_t k = 0; k < pass.size(); ++k) {
            Outcome o = step(pass.x[k], pass.xd[k], pass.xdd[k]);
            benchmark::DoNotOptimize(o);
        }
        benchmark::ClobberMemory();
    }
    using C = benchmark::Counter;
    const auto configs = static_cast<double>(pass.size());
    state.counters["s_per_config"] = C(configs, C::kIsIterationInvariantRate | C::kInvert);
    state.counters["s_per_group"] = C(configs * stages, C::kIsIterationInvariantRate | C::kInvert);
    state.counters["groups"] = stages;
    state.counters["links"] = 2 * stages + 1;
    state.counters["failures"] = failures;
}

void runChain(benchmark::State& state, Method method)
{
    const int stages = static_cast<int>(state.range(0));
    const Mechanism& m = cachedChain(stages);
    bench::Runner runner(m, method);
    timeChainPass(state, stages, bench::motionPass(m),
                  [&](const auto& x, const auto& xd, const auto& xdd) { return runner.step(x, xd, xdd); });
}

void runChainProgram(benchmark::State& state)
{
    const int stages = static_cast<int>(state.range(0));
    const Mechanism& m = cachedChain(stages);
    const Program program = compile(m, decompose(m, bench::motionActuators(m)));
    ProgramState st(program);
    timeChainPass(state, stages, bench::motionPass(m),
                  [&](const auto& x, const auto& xd, const auto& xdd) { return evaluate(program, st, x, xd, xdd); });
}

void runDecompose(benchmark::State& state)
{
    const auto links = static_cast<int>(state.range(0));
    const int stages = std::max(1, (links - 1) / 2);
    const Mechanism& m = cachedChain(stages);
    const std::vector<ActuatorId> actuators = bench::motionActuators(m);
    for (auto _ : state) {
        Plan plan = decompose(m, actuators, Method::plan);
        benchmark::DoNotOptimize(plan);
    }
    state.counters["links"] = 2 * stages + 1;
    state.counters["s_per_link"] = benchmark::Counter(
        2.0 * stages + 1, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void chainSizes(benchmark::internal::Benchmark* b, int largest)
{
    for (int n : {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000})
        if (n <= largest) b->Arg(n);
}

}  // namespace

BENCHMARK_CAPTURE(runChain, plan, Method::plan)->Apply([](auto* b) { chainSizes(b, 10000); }) -> Name("chain/plan");
BENCHMARK_CAPTURE(runChain, numeric, Method::numeric)
    ->Apply([](auto* b) { chainSizes(b, 10000); }) -> Name("chain/numeric");
BENCHMARK_CAPTURE(runChain, global, Method::global)->Apply([](auto* b) { chainSizes(b, 100); }) -> Name("chain/global");
BENCHMARK(runChainProgram)->Apply([](auto* b) { chainSizes(b, 10000); }) -> Name("chain/program");
BENCHMARK(runDecompose)->Name("decompose")->Arg(11)->Arg(31)->Arg(101)->Arg(301)->Arg(1001)->Arg(3001)->Arg(10001);

BENCHMARK_MAIN();
