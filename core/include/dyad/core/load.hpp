// Loading a model file (YAML or JSON, format in README "Model files").
#pragma once

#include <string>

#include "dyad/core/mechanism.hpp"

namespace dyad {

/// Parses a value with an optional unit ("30 deg", "250 mm", "10 rad/s", "60 rpm",
/// "2 kN"); a bare number is SI. `quantity` is what is expected: "length", "angle",
/// "angular speed", ... Throws std::invalid_argument naming what is wrong.
double parseQuantity(const std::string& text, const std::string& quantity);

/// Loads and checks a model file. Throws ModelError (file:line:column, element, problem).
Mechanism loadMechanism(const std::string& path);

/// Same, from text; `sourceName` is used in error messages in place of a file name.
Mechanism loadMechanismFromString(const std::string& text, const std::string& sourceName = "<string>");

}  // namespace dyad
