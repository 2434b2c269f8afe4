// Batches (docs/benchmarks.md, "Batches and threads"): time per step of the four-bar's full
// kinematics + kinetostatics over N = 10² … 10⁶ steps,
//   batch/hand/N          a hand-written batched four-bar: structure of arrays, the crank's
//                         sincos by libm in a first loop, the rest in one loop the compiler
//                         vectorises (SSE2, no intrinsics); the lean hand form's outputs
//   batch/program-hand/N  evaluateBatch of the program compiled for the same outputs
//   batch/program-all/N   evaluateBatch of the program for everything analyze writes
//   batch/steps/N         evaluate() step by step with the same program (no batch)
// and the speed-up against threads at 10⁵ steps,
//   threads/batch/T       evaluateBatch (motion serial, force solves on T threads)
//   threads/forces/T      solveForcesOver of a recorded motion under the two actuator sets
//   threads/batch-forces/T  both: the motion with the motor's forces, then the shaft's forces
//   threads/analysis/T    analyze() of the four-bar driven over ten turns (both actuator
//                         sets, their comparison and dead points), the result destroyed
//                         in the loop as a caller's would be
// Each benchmark reports s_per_step; the hand form's values are checked against the
// program's (max_rel_diff). Run with interleaved repetitions, medians:
//
//   bench_batch --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
//       --benchmark_report_aggregates_only=true --benchmark_out=samples/bench/results/batch.json
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "builder.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "dyad/dynamics/batch.hpp"

using namespace dyad;

namespace {

constexpr double kTurn = 2.0 * std::numbers::pi;

/// The four-bar of samples/fourbar.yaml (Grashof: Q = (0.9, 0.65)) with the bench's masses,
/// driven by the motor at O; a torque on the rocker is the second actuator set.
Mechanism fourBar()
{
    test::MechanismBuilder b("four-bar");
    b.point("O", 0, 0).point("P", 0.2, 0.3).point("Q", 0.9, 0.65).point("R", 1, 0);
    b.ground({"O", "R"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O").torque("shaft", "rocker");
    return b.build();
}

/// The hand-written batched four-bar: the lean hand form of bench_kinematics (direction
/// cosines, one sqrt, two divisions, Cramer's rule, the pin forces from two moment
/// balances) over arrays, in plain doubles so that the second loop vectorises.
struct HandBatch {
    double a, bb, cc, Rx, m1, m2, m3, I1, I2, I3, sigma, gy;
    explicit HandBatch(const Mechanism& m)
    {
        const Vec2 O = m.point(m.pointId("O")).position, P = m.point(m.pointId("P")).position;
        const Vec2 Q = m.point(m.pointId("Q")).position, R = m.point(m.pointId("R")).position;
        a = (P - O).norm();
        const double b = (Q - P).norm(), c = (Q - R).norm();
        bb = b * b;
        cc = c * c;
        Rx = R.x();
        m1 = 1.0;
        m2 = 2.0;
        m3 = 1.5;
        I1 = m1 * a * a / 12;
        I2 = m2 * bb / 12;
        I3 = m3 * cc / 12;
        sigma = cross(R - P, Q - P) > 0 ? 1.0 : -1.0;
        gy = m.gravity().y();
    }
    struct Arrays {
        std::vector<double> c, s;  // the crank's direction cosines
        std::vector<double> omega2, omega3, alpha2, alpha3, torque;
        std::vector<double> FOx, FOy, FPx, FPy, FQx, FQy, FRx, FRy;
        explicit Arrays(std::size_t n)
        {
            for (auto* v :
                 {&c, &s, &omega2, &omega3, &alpha2, &alpha3, &torque, &FOx, &FOy, &FPx, &FPy, &FQx, &FQy, &FRx, &FRy})
                v->assign(n, 0.0);
        }
    };
    /// Out of line: callgrind counts it alone (--toggle-collect='*HandBatch::solve*').
    [[gnu::noinline]] void solve(const double* theta, const double* omega, const double* alpha, std::size_t n,
                                 Arrays& o) const
    {
        double* __restrict c = o.c.data();
        double* __restrict s = o.s.data();
        for (std::size_t k = 0; k < n; ++k) {
            const double angle = theta[k];  // one load: the two calls fuse into one sincos
            c[k] = std::cos(angle);
            s[k] = std::sin(angle);
        }
        double* __restrict w2o = o.omega2.data();
        double* __restrict w3o = o.omega3.data();
        double* __restrict a2o = o.alpha2.data();
        double* __restrict a3o = o.alpha3.data();
        double* __restrict to = o.torque.data();
        double* __restrict FOx = o.FOx.data();
        double* __restrict FOy = o.FOy.data();
        double* __restrict FPx = o.FPx.data();
        double* __restrict FPy = o.FPy.data();
        double* __restrict FQx = o.FQx.data();
        double* __restrict FQy = o.FQy.data();
        double* __restrict FRx = o.FRx.data();
        double* __restrict FRy = o.FRy.data();
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC ivdep  // the arrays are distinct: no run-time alias checks (more than GCC's ten)
#endif
        for (std::size_t k = 0; k < n; ++k) {
            const double w = omega[k], al = alpha[k];
            const double px = a * c[k], py = a * s[k];  // P − O
            const double dx = Rx - px, dy = -py;        // R − P
            const double dd = dx * dx + dy * dy;
            const double inverseSq = 1.0 / dd;
            const double along = 0.5 * (bb - cc + dd) * inverseSq;
            const double height = std::sqrt(std::max(bb * inverseSq - along * along, 0.0));
            const double h = sigma * height;
            const double qx = along * dx - h * dy, qy = along * dy + h * dx;  // Q − P
            const double rx = px + qx - Rx, ry = py + qy;                     // Q − R
            const double inverseDet = 1.0 / (qx * ry - qy * rx);
            const double vx = -w * py, vy = w * px;  // v_P
            const double w2 = -(vx * rx + vy * ry) * inverseDet, w3 = -(vx * qx + vy * qy) * inverseDet;
            const double aPx = -al * py - w * w * px, aPy = al * px - w * w * py;
            const double ex = w2 * w2 * qx - w3 * w3 * rx - aPx, ey = w2 * w2 * qy - w3 * w3 * ry - aPy;
            const double a2 = (ex * rx + ey * ry) * inverseDet, a3 = (ex * qx + ey * qy) * inverseDet;
            // gravity and d'Alembert forces at the centres of mass (midway along each bar)
            const double W2x = m2 * (-aPx - 0.5 * (-a2 * qy - w2 * w2 * qx));
            const double W2y = m2 * (gy - aPy - 0.5 * (a2 * qx - w2 * w2 * qy));
            const double W3x = m3 * (-0.5 * (-a3 * ry - w3 * w3 * rx));
            const double W3y = m3 * (gy - 0.5 * (a3 * rx - w3 * w3 * ry));
            const double k3 = I3 * a3 - 0.5 * (rx * W3y - ry * W3x), k2 = 0.5 * (qx * W2y - qy * W2x) - I2 * a2;
            const double Fx = (k2 * rx - k3 * qx) * inverseDet, Fy = (k2 * ry - k3 * qy) * inverseDet;
            const double W1x = m1 * (-0.5 * (-al * py - w * w * px)), W1y = m1 * (gy - 0.5 * (al * px - w * w * py));
            w2o[k] = w2;
            w3o[k] = w3;
            a2o[k] = a2;
            a3o[k] = a3;
            FQx[k] = Fx;
            FQy[k] = Fy;
            FPx[k] = Fx - W2x;
            FPy[k] = Fy - W2y;
            FRx[k] = -Fx - W3x;
            FRy[k] = -Fy - W3y;
            FOx[k] = FPx[k] - W1x;
            FOy[k] = FPy[k] - W1y;
            to[k] = px * FPy[k] - py * FPx[k] - 0.5 * (px * W1y - py * W1x) + I1 * al;
        }
    }
};

struct Fixture {
    Mechanism mechanism = fourBar();
    Plan motor = decompose(mechanism, std::vector<ActuatorId>{mechanism.actuatorId("motor")});
    Plan shaft = decompose(mechanism, std::vector<ActuatorId>{mechanism.actuatorId("shaft")});
    /// The hand form's outputs: the crank torque, the four pin forces, ω and α of coupler and rocker.
    Outputs handOutputs()
    {
        Outputs o = Outputs::effortsOnly();
        o.allReactions = true;
        o.motionOf = {mechanism.linkId("coupler"), mechanism.linkId("rocker")};
        return o;
    }
};

Fixture& fixture()
{
    static Fixture f;
    return f;
}

struct Drivers {
    std::vector<double> x, xd, xdd;
    explicit Drivers(std::size_t n)
    {
        const double start = std::atan2(0.3, 0.2);
        for (std::size_t k = 0; k < n; ++k) {
            // ten turns whatever the number of steps, at a rate and acceleration that vary
            const double t = static_cast<double>(k) / static_cast<double>(n);
            x.push_back(start + 10.0 * kTurn * t);
            xd.push_back(10.0 + std::sin(kTurn * t));
            xdd.push_back(3.0 * std::cos(kTurn * t));
        }
    }
    [[nodiscard]] BatchDrivers view() const { return {x, xd, xdd}; }
};

void perStep(benchmark::State& state, std::size_t steps)
{
    state.counters["s_per_step"] = benchmark::Counter(
        static_cast<double>(steps), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["steps"] = static_cast<double>(steps);
}

void runHand(benchmark::State& state)
{
    const auto steps = static_cast<std::size_t>(state.range(0));
    const Drivers d(steps);
    const HandBatch hand(fixture().mechanism);
    HandBatch::Arrays out(steps);
    hand.solve(d.x.data(), d.xd.data(), d.xdd.data(), steps, out);
    // The hand form against the program (untimed): the largest relative difference.
    const Program program = compile(fixture().mechanism, fixture().motor);
    ProgramState ps(program);
    BatchResult r(program, steps);
    evaluateBatch(program, ps, d.view(), r);
    const Mechanism& m = fixture().mechanism;
    double diff = 0.0;
    const auto rel = [&](double a, double b) { diff = std::max(diff, std::abs(a - b) / (1.0 + std::abs(b))); };
    for (std::size_t k = 0; k < steps; ++k) {
        rel(out.omega2[k], r.motion(m.linkId("coupler")).omega[k]);
        rel(out.alpha3[k], r.motion(m.linkId("rocker")).alpha[k]);
        rel(out.torque[k], r.effort(0)[k]);
        rel(out.FQx[k],
            r.reaction(m.jointId("Q")).fx[k] * (m.joint(m.jointId("Q")).links[1] == m.linkId("rocker") ? 1 : -1));
        rel(out.FOy[k],
            r.reaction(m.jointId("O")).fy[k] * (m.joint(m.jointId("O")).links[1] == m.linkId("crank") ? 1 : -1));
    }
    for (auto _ : state) {
        hand.solve(d.x.data(), d.xd.data(), d.xdd.data(), steps, out);
        benchmark::DoNotOptimize(out.torque.data());
        benchmark::ClobberMemory();
    }
    perStep(state, steps);
    state.counters["max_rel_diff"] = diff;
}

void runProgram(benchmark::State& state, bool everything)
{
    const auto steps = static_cast<std::size_t>(state.range(0));
    const Drivers d(steps);
    const Program program =
        compile(fixture().mechanism, fixture().motor, everything ? Outputs::everything() : fixture().handOutputs());
    BatchResult result(program, steps);
    ProgramState ps(program);  // each repetition continues the motion
    for (auto _ : state) {
        evaluateBatch(program, ps, d.view(), result, 1);
        benchmark::DoNotOptimize(result.status().data());
        benchmark::ClobberMemory();
    }
    perStep(state, steps);
    state.counters["failures"] = static_cast<double>(result.failures().size());
}

void runSteps(benchmark::State& state)
{
    const auto steps = static_cast<std::size_t>(state.range(0));
    const Drivers d(steps);
    const Program program = compile(fixture().mechanism, fixture().motor, fixture().handOutputs());
    double sum = 0.0;
    ProgramState ps(program);
    for (auto _ : state) {
        for (std::size_t k = 0; k < steps; ++k) {
            const Outcome o =
                evaluate(program, ps, std::span(&d.x[k], 1), std::span(&d.xd[k], 1), std::span(&d.xdd[k], 1));
            benchmark::DoNotOptimize(o);
            sum += ps.efforts()[0];
        }
    }
    benchmark::DoNotOptimize(sum);
    perStep(state, steps);
}

/// The recorded motion of a batch as BodyStates (step-major, one per link).
std::vector<BodyState> recorded(const BatchResult& result, const ProgramState& state, std::size_t links)
{
    std::vector<BodyState> bodies(result.steps() * links, state.bodies()[0]);
    for (std::size_t k = 0; k < result.steps(); ++k)
        for (LinkId l : result.bodies()) bodies[k * links + l.index()] = result.body(l, k);
    return bodies;
}

constexpr std::size_t kThreadSteps = 100000;

void runThreads(benchmark::State& state, int what)
{
    const auto threads = static_cast<unsigned>(state.range(0));
    const Drivers d(kThreadSteps);
    const Mechanism& m = fixture().mechanism;
    const Program motor = compile(m, fixture().motor);
    const Program shaft = compile(m, fixture().shaft);
    BatchResult motion(motor, kThreadSteps), motorForces(motor, kThreadSteps), shaftForces(shaft, kThreadSteps);
    ProgramState ps(motor);
    evaluateBatch(motor, ps, d.view(), motion, 1);
    const std::vector<BodyState> bodies = recorded(motion, ps, m.links().size());
    for (auto _ : state) {
        if (what == 0 || what == 2) evaluateBatch(motor, ps, d.view(), motion, threads);
        if (what == 1) solveForcesOver(motor, bodies, motorForces, threads);
        if (what >= 1) solveForcesOver(shaft, bodies, shaftForces, threads);
        benchmark::ClobberMemory();
    }
    perStep(state, kThreadSteps);
    state.counters["threads"] = threads;
    state.counters["parallel_build"] = parallelBuild() ? 1 : 0;
}

/// analyze() of the four-bar over 10⁵ steps (ten turns of the motor; the shaft's torque is
/// the second actuator set, with its dead points where the rocker turns back).
void runAnalysis(benchmark::State& state)
{
    const auto threads = static_cast<unsigned>(state.range(0));
    test::MechanismBuilder b("four-bar");
    b.point("O", 0, 0).point("P", 0.2, 0.3).point("Q", 0.9, 0.65).point("R", 1, 0);
    b.ground({"O", "R"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O").torque("shaft", "rocker");
    const double start = std::atan2(0.3, 0.2);
    b.drive("motor", start, start + 10.0 * kTurn, static_cast<int>(kThreadSteps), 10.0, 3.0);
    const Mechanism mechanism = b.build();
    AnalysisOptions options;
    options.threads = threads;
    std::size_t deadPoints = 0;
    for (auto _ : state) {
        const Analysis analysis = analyze(mechanism, options);
        deadPoints = analysis.deadPoints.size();
        benchmark::DoNotOptimize(analysis.steps.size());
    }
    perStep(state, kThreadSteps);
    state.counters["threads"] = threads;
    state.counters["dead_points"] = static_cast<double>(deadPoints);
    state.counters["parallel_build"] = parallelBuild() ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv)
{
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    const auto sizes = [](benchmark::internal::Benchmark* b) {
        for (int n = 100; n <= 1000000; n *= 10) b->Arg(n);
        b->Unit(benchmark::kMillisecond);  // CPU time: one thread, the machine may be shared
    };
    benchmark::RegisterBenchmark("batch/hand", runHand)->Apply(sizes);
    benchmark::RegisterBenchmark("batch/program-hand", runProgram, false)->Apply(sizes);
    benchmark::RegisterBenchmark("batch/program-all", runProgram, true)->Apply(sizes);
    benchmark::RegisterBenchmark("batch/steps", runSteps)->Apply(sizes);
    const char* names[] = {"threads/batch", "threads/forces", "threads/batch-forces"};
    for (int what = 0; what < 3; ++what)
        benchmark::RegisterBenchmark(names[what], runThreads, what)
            ->Arg(1)
            ->Arg(2)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
    benchmark::RegisterBenchmark("threads/analysis", runAnalysis)
        ->Arg(1)
        ->Arg(2)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
