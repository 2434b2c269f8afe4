// Loading a model file (YAML or JSON; the format is documented in docs/model-format.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "dyad/core/mechanism.hpp"
#include "dyad/core/units.hpp"

namespace dyad {

/// Parses a value with an optional unit ("30 deg", "250 mm", "10 rad/s", "60 rpm",
/// "2 kN"); a bare number is SI. `quantity` is what is expected: "length", "angle",
/// "angular speed", ... (the names of dyad::toString(Quantity)). Throws
/// std::invalid_argument naming what is wrong.
double parseQuantity(const std::string& text, const std::string& quantity);

// ---- limits (docs/model-format.md, "Limits"), enforced by the loader with a ModelError ----

/// A model file's size: 16 MiB. yaml-cpp keeps ≈ 90 bytes per byte of text while it
/// parses (≈ 1.5 GB for 16 MiB) and reads ≈ 1.3 MB/s (measured: README "Bad input and limits").
inline constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{16} << 20;
/// Points, links (ground included), joints, actuators and loads: at most 100 000 of each.
inline constexpr std::size_t kMaxElements = 100'000;
/// `motion.steps`: 1 to 1 000 000 (and within kAnalysisMemoryBudget, see below).
inline constexpr int kMaxSteps = 1'000'000;
/// What dyad::analyze() may store for a model: its steps, plans and pair comparisons.
inline constexpr std::uint64_t kAnalysisMemoryBudget = std::uint64_t{1} << 30;

/// An upper estimate of the memory dyad::analyze() keeps for a model (it stores every
/// step): `perStep` bytes per step plus `fixed` bytes for the plans, conditioning and pair
/// comparisons of its `actuatorSets` actuator sets. Checked against real allocations in
/// tests/test_load.cpp.
struct AnalysisFootprint {
    std::uint64_t perStep = 0;
    std::uint64_t fixed = 0;
    std::uint64_t actuatorSets = 0;
    /// fixed + steps × perStep, saturated at the largest std::uint64_t.
    [[nodiscard]] std::uint64_t total(std::uint64_t steps) const
    {
        const std::uint64_t largest = std::numeric_limits<std::uint64_t>::max();
        if (fixed == largest || (perStep != 0 && steps > (largest - fixed) / perStep)) return largest;
        return fixed + steps * perStep;
    }
};
AnalysisFootprint analysisFootprint(const Mechanism& mechanism);

/// Loads and checks a model file. Throws ModelError (file:line:column, element, problem).
/// The model's name defaults to the file's stem.
Mechanism loadMechanism(const std::string& path);

/// Same, from text; `sourceName` is used in error messages in place of a file name (and
/// its stem is the default model name).
Mechanism loadMechanismFromString(const std::string& text, const std::string& sourceName = "<string>");

/// Levenshtein distance between two words, ignoring ASCII case.
std::size_t editDistance(std::string_view a, std::string_view b);

/// The candidate closest to `word` when it is close enough to be a likely typo
/// (for "did you mean ...?" hints), else an empty string. Ties go to the first candidate.
std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace dyad
