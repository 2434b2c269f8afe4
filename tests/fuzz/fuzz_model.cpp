// libFuzzer harness: model text → loadMechanismFromString → decompose with the motion's
// actuators → one evaluation (analyze() on a copy of the model cut to two steps).
// The contract under test (docs/testing.md): bad input is a ModelError; nothing else may escape,
// and nothing may crash, hang, leak or hit undefined behaviour (ASan + UBSan).
// Build and run: tests/fuzz/run.sh [SECONDS]; in a clang build of the tree: target fuzz_model.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "dyad/assur/plan.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "model_copy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const dyad::Mechanism m = dyad::loadMechanismFromString(text, "fuzz.yaml");
        (void)dyad::decompose(m, dyad::testing::motionActuators(m));
        (void)dyad::analyze(dyad::testing::withAtMostSteps(m, 2));
    }
    catch (const dyad::ModelError&) {
        // The expected answer to bad input.
    }
    catch (const std::exception& e) {
        // Anything else is a broken promise: bad input must be a ModelError naming where.
        std::fprintf(stderr, "fuzz_model: non-ModelError exception escaped: %s\n", e.what());
        std::abort();
    }
    return 0;
}
