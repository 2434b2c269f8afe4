#include "format.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <numbers>

#include "dyad/core/load.hpp"
#include "dyad/core/log.hpp"

namespace dyad::cli {

namespace {
bool angular(const Actuator& a)
{
    return a.type == ActuatorType::angle || a.type == ActuatorType::orientation || a.type == ActuatorType::torque;
}
}  // namespace

std::string effortUnit(const Actuator& actuator) { return angular(actuator) ? "N·m" : "N"; }
std::string coordinateUnit(const Actuator& actuator) { return angular(actuator) ? "rad" : "m"; }

std::string formatCoordinate(const Actuator& actuator, double value)
{
    if (angular(actuator)) return fmt::format("{:.2f}°", value * 180.0 / std::numbers::pi);
    return fmt::format("{:.4g} m", value);
}

std::string joinNames(const std::vector<std::string>& names)
{
    if (names.empty()) return "—";
    std::string text;
    for (const auto& n : names) text += (text.empty() ? "" : ", ") + n;
    return text;
}

std::vector<std::string> jointNames(const Mechanism& mechanism, const std::vector<JointId>& joints)
{
    std::vector<std::string> names;
    for (JointId j : joints) names.push_back(mechanism.joint(j).name);
    return names;
}

std::vector<std::string> linkNames(const Mechanism& mechanism, const std::vector<LinkId>& links)
{
    std::vector<std::string> names;
    for (LinkId l : links) names.push_back(mechanism.link(l).name);
    return names;
}

Method parseMethod(const std::string& text)
{
    if (text == "numeric") return Method::numeric;
    if (text == "global") return Method::global;
    return Method::plan;
}

double finiteOrZero(double value)
{
    if (std::isfinite(value)) return value;
    logger()->error("a non-finite number reached an output and was replaced by 0 (this is a bug)");
    return 0.0;
}

int reportFailure(const std::exception& error, std::ostream& err)
{
    if (dynamic_cast<const ModelError*>(&error) != nullptr || dynamic_cast<const UsageError*>(&error) != nullptr) {
        err << "dyad: error: " << error.what() << '\n';
        return 2;
    }
    err << "dyad: internal error: " << error.what() << '\n';
    return 3;
}

ActuatorId findActuator(const Mechanism& mechanism, const std::string& name, const std::string& option)
{
    std::vector<std::string> names;
    for (const Actuator& a : mechanism.actuators()) {
        if (a.name == name) return mechanism.actuatorId(name);
        names.push_back(a.name);
    }
    std::string listed;
    constexpr std::size_t kListed = 20;
    for (std::size_t k = 0; k < names.size() && k < kListed; ++k)
        listed += (k == 0 ? "" : k + 1 == names.size() ? " and " : ", ") + echoed(names[k]);
    if (names.size() > kListed) listed += fmt::format(" and {} more", names.size() - kListed);
    const std::string suggestion = didYouMean(name, names);
    throw UsageError(fmt::format("{}: unknown actuator {} ({}the model's actuators are {})", option, echoed(name),
                                 suggestion.empty() ? "" : fmt::format("did you mean {}? ", echoed(suggestion)),
                                 listed));
}

nlohmann::ordered_json warningsJson(const Mechanism& mechanism)
{
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const Warning& w : mechanism.warnings())
        list.push_back({{"where", toString(w.where)}, {"element", w.element}, {"message", w.message}});
    return list;
}

void writeOutput(const std::string& file, const std::function<void(std::ostream&)>& writer)
{
    if (file == "-") {
        writer(std::cout);
        return;
    }
    std::ofstream out(file);
    if (!out) throw UsageError(fmt::format("cannot write {}", echoed(file)));
    writer(out);
}

}  // namespace dyad::cli
