// Shared helpers of the dyad tool's outputs.
#pragma once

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

}  // namespace dyad::cli
