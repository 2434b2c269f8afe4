// Loading a model file (YAML or JSON; the format is documented in docs/model-format.md).
#pragma once

#include <cstddef>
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
