// The C++ side of bench_python.py: the batched evaluation that Plan.evaluate runs
// (dyad::python::evaluateTable, the same code the module calls), timed from C++ on the
// same configurations, and the library's own loop (solveKinematics + solveForces of the
// plan's compiled program per configuration, keeping the body states and reactions) for
// reference.
// Usage: bench_python_cpp MODEL CONFIGURATIONS REPETITIONS — prints one line per
// repetition: "table <ns> loop <ns> table-reused <ns>" per configuration, CPU time of this
// thread (the machine is shared: wall time would count the other processes' turns).
// Each repetition's table gets fresh memory, as every Plan.evaluate call from Python
// does (glibc returns the freed columns to the system there): malloc_trim(0) first.
// "table-reused" is the same call writing into memory the previous one freed.
#include <fmt/format.h>

#include <ctime>
#include <malloc.h>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "dyad/assur/kinematics.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"
#include "table.hpp"

int main(int argc, char** argv)
{
    if (argc != 4) {
        std::fputs("usage: bench_python_cpp MODEL CONFIGURATIONS REPETITIONS\n", stderr);
        return 2;
    }
    using namespace dyad;
    const Mechanism m = loadMechanism(argv[1]);
    const std::size_t n = std::stoul(argv[2]);
    const int repetitions = std::stoi(argv[3]);
    const ActuatorId driver[] = {m.motion().drivers.at(0).actuator};
    const Plan plan = decompose(m, driver);
    // The configurations bench_python.py uses: the motion's range in n steps, speed 10 rad/s.
    const Driver& d = m.motion().drivers[0];
    std::vector<double> x(n), xd(n, 10.0), xdd(n, 0.0);
    for (std::size_t k = 0; k < n; ++k)
        x[k] = d.from + (d.to - d.from) * static_cast<double>(k) / static_cast<double>(n - 1);
    const auto now = [] {
        timespec t{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
        return static_cast<double>(t.tv_sec) * 1e9 + static_cast<double>(t.tv_nsec);
    };
    double sink = 0.0;
    for (int r = 0; r < repetitions; ++r) {
        malloc_trim(0);
        double start = now();
        double tableNs = 0.0, reusedNs = 0.0;
        {
            const python::Table table = python::evaluateTable(m, plan, x, xd, xdd, n);
            tableNs = (now() - start) / static_cast<double>(n);
            sink += table.columns.back().numbers.back();
        }
        {
            start = now();
            const python::Table table = python::evaluateTable(m, plan, x, xd, xdd, n);
            reusedNs = (now() - start) / static_cast<double>(n);
            sink += table.columns.back().numbers.back();
        }

        start = now();
        Data data(m, plan);
        const Program forceProgram = compile(m, plan);
        ProgramState forces(forceProgram);
        std::vector<std::vector<BodyState>> bodies(n);
        std::vector<std::vector<JointReaction>> reactions(n);
        std::vector<double> efforts(n);
        for (std::size_t k = 0; k < n; ++k) {
            if (!solveKinematics(m, plan, data, {&x[k], 1}, {&xd[k], 1}, {&xdd[k], 1}).ok()) continue;
            bodies[k] = data.bodies;
            if (!solveForces(forceProgram, forces, data.bodies).ok()) continue;
            reactions[k].assign(forces.reactions().begin(), forces.reactions().end());
            efforts[k] = forces.efforts()[0];
        }
        const double loopNs = (now() - start) / static_cast<double>(n);
        sink += efforts.back();
        std::printf("table %.1f loop %.1f table-reused %.1f\n", tableNs, loopNs, reusedNs);
    }
    return std::isfinite(sink) ? 0 : 1;
}
