// Shared helpers of the dyad tool's outputs.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "dyad/assur/plan.hpp"
#include "dyad/core/mechanism.hpp"

namespace dyad::cli {

/// "N·m" for angle-type actuators, "N" for linear ones.
std::string effortUnit(const Actuator& actuator);
/// "rad" or "m": the unit of the actuator's coordinate.
std::string coordinateUnit(const Actuator& actuator);
/// A coordinate for humans: degrees for angles, metres otherwise.
std::string formatCoordinate(const Actuator& actuator, double value);
/// "O, P, Q" (or "—" when empty).
std::string joinNames(const std::vector<std::string>& names);
std::vector<std::string> jointNames(const Mechanism& mechanism, const std::vector<JointId>& joints);
std::vector<std::string> linkNames(const Mechanism& mechanism, const std::vector<LinkId>& links);
/// The --method option: "plan" (default), "numeric" or "global" (CLI11 checks the word).
Method parseMethod(const std::string& text);
/// A finite number, or 0 with a warning if something upstream produced NaN/inf (never printed).
double finiteOrZero(double value);

/// Bad input to the tool itself (an unknown --actuator, a --step outside the sweep, a file
/// that cannot be written): exit 2 like a ModelError. Every other exception is a bug: exit 3.
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// What main does with an exception that reached it: prints "dyad: error: ..." and returns 2
/// for bad input (a ModelError, a UsageError), or "dyad: internal error: ..." and 3 for
/// anything else (a misuse of the library by the tool: a bug).
int reportFailure(const std::exception& error, std::ostream& err);

/// The actuator named by `option` (--actuator NAME), or a UsageError that lists the model's
/// actuators: "--actuator: unknown actuator 'motr' (did you mean 'motor'?; the actuators are ...)".
ActuatorId findActuator(const Mechanism& mechanism, const std::string& name, const std::string& option);

/// The loader's warnings as JSON: [{where: "FILE:LINE:COL", element, message}].
nlohmann::ordered_json warningsJson(const Mechanism& mechanism);

/// Runs `writer` on the file (`-`: standard output); a file that cannot be written is a UsageError.
void writeOutput(const std::string& file, const std::function<void(std::ostream&)>& writer);

}  // namespace dyad::cli
