// Reference writers of `analyze --csv/--json`, written the plain way: one std::ostream
// insertion or nlohmann tree per value (samples/cli/analysis_output.cpp has the fast ones).
// tests/test_cli.cpp checks that the buffered writers produce the same bytes.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "dyad/dynamics/analysis.hpp"
#include "format.hpp"

namespace dyad::cli::reference {

using nlohmann::ordered_json;

/// The moving link a point is reported on: the first moving link listing it.
inline std::optional<LinkId> carrier(const Mechanism& m, PointId p)
{
    for (std::uint32_t l = 1; l < m.links().size(); ++l)
        if (m.links()[l].hasPoint(p)) return LinkId{l};
    return std::nullopt;
}

/// The dead points of the analysis by set and step: [set][step] → the dead point at that
/// step, and the one between that step and the next (Analysis::deadPoints).
struct DeadPointIndex {
    std::vector<std::vector<const DeadPoint*>> at, afterStep;
    explicit DeadPointIndex(const Analysis& analysis)
        : at(analysis.sets.size(), std::vector<const DeadPoint*>(analysis.steps.size(), nullptr)), afterStep(at)
    {
        for (const DeadPoint& d : analysis.deadPoints) (d.betweenSteps ? afterStep : at)[d.set][d.step] = &d;
    }
};

struct Column {
    std::string header;
    std::function<std::optional<double>(const AnalysisStep&)> value;
};

inline std::vector<Column> columns(const Mechanism& m, const Analysis& analysis, const DeadPointIndex& deadPoints)
{
    std::vector<Column> cols;
    for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
        const Actuator& a = m.actuator(m.motion().drivers[d].actuator);
        cols.push_back({fmt::format("{} [{}]", a.name, coordinateUnit(a)),
                        [d](const AnalysisStep& s) -> std::optional<double> { return s.coordinates[d]; }});
    }
    const auto kinematic = [](auto get) {
        return [get](const AnalysisStep& s) -> std::optional<double> {
            if (!s.kinematics.ok()) return std::nullopt;
            return get(s);
        };
    };
    for (std::uint32_t l = 1; l < m.links().size(); ++l) {
        const Link& link = m.links()[l];
        const double theta0 = link.theta0;
        const auto body = [l](const AnalysisStep& s) -> const BodyState& { return s.bodies[l]; };
        cols.push_back({link.name + ".x [m]", kinematic([=](const AnalysisStep& s) { return body(s).r.x(); })});
        cols.push_back({link.name + ".y [m]", kinematic([=](const AnalysisStep& s) { return body(s).r.y(); })});
        cols.push_back(
            {link.name + ".theta [rad]", kinematic([=](const AnalysisStep& s) { return theta0 + body(s).phi; })});
        cols.push_back({link.name + ".vx [m/s]", kinematic([=](const AnalysisStep& s) { return body(s).v.x(); })});
        cols.push_back({link.name + ".vy [m/s]", kinematic([=](const AnalysisStep& s) { return body(s).v.y(); })});
        cols.push_back({link.name + ".omega [rad/s]", kinematic([=](const AnalysisStep& s) { return body(s).omega; })});
        cols.push_back({link.name + ".ax [m/s²]", kinematic([=](const AnalysisStep& s) { return body(s).a.x(); })});
        cols.push_back({link.name + ".ay [m/s²]", kinematic([=](const AnalysisStep& s) { return body(s).a.y(); })});
        cols.push_back(
            {link.name + ".alpha [rad/s²]", kinematic([=](const AnalysisStep& s) { return body(s).alpha; })});
    }
    for (std::uint32_t p = 0; p < m.points().size(); ++p) {
        const auto on = carrier(m, PointId{p});
        const std::string& name = m.points()[p].name;
        if (!on) {
            const Vec2 fixed = m.points()[p].position;
            cols.push_back({"p_" + name + ".x [m]", [fixed](const AnalysisStep&) { return fixed.x(); }});
            cols.push_back({"p_" + name + ".y [m]", [fixed](const AnalysisStep&) { return fixed.y(); }});
            continue;
        }
        const Vec2 local = m.local(*on, PointId{p});
        const std::uint32_t l = on->index();
        cols.push_back({"p_" + name + ".x [m]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].position(local).x(); })});
        cols.push_back({"p_" + name + ".y [m]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].position(local).y(); })});
        cols.push_back({"v_" + name + ".x [m/s]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].velocity(local).x(); })});
        cols.push_back({"v_" + name + ".y [m/s]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].velocity(local).y(); })});
        cols.push_back({"a_" + name + ".x [m/s²]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].acceleration(local).x(); })});
        cols.push_back({"a_" + name + ".y [m/s²]",
                        kinematic([=](const AnalysisStep& s) { return s.bodies[l].acceleration(local).y(); })});
    }
    if (m.analysis() == AnalysisMode::kinematic) return cols;
    for (std::size_t set = 0; set < analysis.sets.size(); ++set) {
        const std::string& setName = analysis.sets[set].name;
        for (std::size_t k = 0; k < analysis.sets[set].actuators.size(); ++k) {
            const Actuator& a = m.actuator(analysis.sets[set].actuators[k]);
            const std::string prefix = analysis.sets[set].actuators.size() == 1 ? setName : setName + "." + a.name;
            cols.push_back({fmt::format("{}.effort [{}]", prefix, effortUnit(a)),
                            [set, k](const AnalysisStep& s) -> std::optional<double> {
                                if (s.forces.size() <= set) return std::nullopt;
                                return s.forces[set].efforts[k];
                            }});
            if (analysis.sets[set].actuators.size() == 1) {
                cols.push_back(
                    {fmt::format("{}.rate_ratio", prefix), [set, k](const AnalysisStep& s) -> std::optional<double> {
                         if (s.forces.size() <= set || s.forces[set].rateRatios.size() <= k) return std::nullopt;
                         return s.forces[set].rateRatios[k];
                     }});
                continue;
            }
            // n DOF: row k of ∂x_set/∂x_motion, one column per motion driver.
            const std::size_t dof = m.motion().drivers.size();
            for (std::size_t i = 0; i < dof; ++i) {
                const std::string& driver = m.actuator(analysis.motionPlan.actuators[i]).name;
                cols.push_back({fmt::format("{}.rate[{}]", prefix, driver),
                                [set, k, i, dof](const AnalysisStep& s) -> std::optional<double> {
                                    if (s.forces.size() <= set) return std::nullopt;
                                    const std::span<const double> rates = s.forces[set].rates;
                                    if (rates.size() <= k * dof + i) return std::nullopt;
                                    return rates[k * dof + i];
                                }});
            }
        }
        if (analysis.sets[set].actuators.size() > 1)
            cols.push_back({setName + ".rate_conditioning", [set](const AnalysisStep& s) -> std::optional<double> {
                                if (s.forces.size() <= set || s.forces[set].rates.empty()) return std::nullopt;
                                return s.forces[set].rateConditioning;
                            }});
        // Dead points: 1 at a dead-point step (0 at another step with forces), and where one lies
        // between this step and the next, its motion coordinates (interpolated), else empty.
        const std::vector<const DeadPoint*>& at = deadPoints.at[set];
        const std::vector<const DeadPoint*>& after = deadPoints.afterStep[set];
        cols.push_back({setName + ".dead_point", [set, &at, &analysis](const AnalysisStep& s) -> std::optional<double> {
                            if (s.forces.size() <= set) return std::nullopt;
                            const auto k = s.index;
                            return at[k] ? 1.0 : 0.0;
                        }});
        const std::size_t drivers = m.motion().drivers.size();
        for (std::size_t d = 0; d < drivers; ++d) {
            const Actuator& driver = m.actuator(m.motion().drivers[d].actuator);
            const std::string header =
                drivers == 1
                    ? fmt::format("{}.dead_point_before_next [{}]", setName, coordinateUnit(driver))
                    : fmt::format("{}.dead_point_before_next[{}] [{}]", setName, driver.name, coordinateUnit(driver));
            cols.push_back({header, [d, &after, &analysis](const AnalysisStep& s) -> std::optional<double> {
                                const auto k = s.index;
                                if (!after[k] || after[k]->coordinates.size() <= d) return std::nullopt;
                                return after[k]->coordinates[d];
                            }});
        }
        if (set > 0)
            cols.push_back({setName + ".virtual_power_residual", [set](const AnalysisStep& s) -> std::optional<double> {
                                if (s.forces.size() <= set) return std::nullopt;
                                return s.forces[set].virtualPowerResidual;
                            }});
        for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
            const Joint& joint = m.joints()[j];
            const auto reaction = [set, j](auto get) {
                return [set, j, get](const AnalysisStep& s) -> std::optional<double> {
                    if (s.forces.size() <= set) return std::nullopt;
                    const ForceStep& f = s.forces[set];
                    if (!(f.outcome.ok() || f.outcome.status == StepStatus::deadPoint) || f.reactions.size() <= j)
                        return std::nullopt;
                    if (f.outcome.status == StepStatus::deadPoint) return std::nullopt;
                    return get(f.reactions[j]);
                };
            };
            const std::string base = setName + "." + joint.name;
            cols.push_back({base + ".fx [N]", reaction([](const JointReaction& r) { return r.force.x(); })});
            cols.push_back({base + ".fy [N]", reaction([](const JointReaction& r) { return r.force.y(); })});
            if (joint.type != JointType::revolute)
                cols.push_back({base + ".fn [N]", reaction([](const JointReaction& r) { return r.normal; })});
            if (joint.type == JointType::prismatic)
                cols.push_back({base + ".m [N·m]", reaction([](const JointReaction& r) { return r.moment; })});
        }
    }
    return cols;
}

inline std::string statusOf(const AnalysisStep& step)
{
    if (!step.kinematics.ok()) return std::string(toString(step.kinematics.status));
    for (const ForceStep& f : step.forces)
        if (!f.outcome.ok()) return std::string(toString(f.outcome.status));
    return "ok";
}

inline std::string csvQuote(const std::string& text)
{
    if (text.find_first_of(",\"\n") == std::string::npos) return text;
    std::string quoted = "\"";
    for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
}

inline void writeCsv(std::ostream& out, const Mechanism& m, const Analysis& analysis)
{
    const DeadPointIndex deadPoints(analysis);
    const std::vector<Column> cols = columns(m, analysis, deadPoints);
    out << "step,status";
    for (const Column& c : cols) out << ',' << csvQuote(c.header);
    out << '\n';
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const AnalysisStep& step = analysis.steps[k];
        out << k << ',' << statusOf(step);
        for (const Column& c : cols) {
            out << ',';
            const std::optional<double> v = c.value(step);
            if (v && std::isfinite(*v)) out << fmt::format("{:.12g}", *v);
        }
        out << '\n';
    }
}

inline ordered_json number(std::optional<double> v)
{
    if (v && std::isfinite(*v)) return *v;
    return nullptr;
}

/// Streams the document step by step (one step's tree in memory at a time, so that a long
/// sweep needs no more than its Analysis): the same JSON as one dump of the whole tree.
/// A dead point as JSON: the set, where it lies (a step, or between two steps, located by
/// interpolation), the motion's coordinates there.
inline ordered_json deadPointJson(const Analysis& analysis, const DeadPoint& d)
{
    ordered_json entry;
    entry["actuator"] = analysis.sets[d.set].name;
    entry["kind"] = d.betweenSteps ? "between steps" : "at step";
    if (d.betweenSteps) {
        entry["steps"] = {d.step, d.step + 1};
        entry["fraction"] = number(d.fraction);
    }
    else
        entry["step"] = d.step;
    ordered_json coordinates = ordered_json::array();
    for (double v : d.coordinates) coordinates.push_back(number(v));
    entry["coordinates"] = coordinates;
    return entry;
}

inline void writeJson(std::ostream& out, const Mechanism& m, const Analysis& analysis)
{
    const DeadPointIndex deadPoints(analysis);
    ordered_json sets = ordered_json::array();
    for (const ActuatorSet& s : analysis.sets) sets.push_back(s.name);
    out << "{\n \"model\": " << ordered_json(m.name()).dump() << ",\n \"file\": " << ordered_json(m.sourceFile()).dump()
        << ",\n \"analysis\": " << ordered_json(std::string(toString(m.analysis()))).dump()
        << ",\n \"warnings\": " << warningsJson(m).dump() << ",\n \"actuators\": " << sets.dump() << ",\n \"steps\": [";
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const AnalysisStep& step = analysis.steps[k];
        ordered_json s;
        s["step"] = k;
        s["status"] = statusOf(step);
        if (!step.kinematics.ok()) s["problem"] = describe(step.kinematics);
        s["coordinates"] = step.coordinates;
        const bool ok = step.kinematics.ok();
        ordered_json links = ordered_json::object();
        for (std::uint32_t l = 1; l < m.links().size(); ++l) {
            const BodyState& b = step.bodies[l];
            const auto v = [ok](double x) { return ok ? number(x) : ordered_json(nullptr); };
            links[m.links()[l].name] = {
                {"x", v(b.r.x())},  {"y", v(b.r.y())},  {"theta", v(m.links()[l].theta0 + b.phi)},
                {"vx", v(b.v.x())}, {"vy", v(b.v.y())}, {"omega", v(b.omega)},
                {"ax", v(b.a.x())}, {"ay", v(b.a.y())}, {"alpha", v(b.alpha)}};
        }
        s["links"] = links;
        ordered_json points = ordered_json::object();
        for (std::uint32_t p = 0; p < m.points().size(); ++p) {
            const auto on = carrier(m, PointId{p});
            const auto vec = [ok](const Vec2& x) {
                return ok ? ordered_json::array({number(x.x()), number(x.y())}) : ordered_json(nullptr);
            };
            if (!on) {
                points[m.points()[p].name] = {
                    {"p", vec(m.points()[p].position)}, {"v", vec(Vec2::Zero())}, {"a", vec(Vec2::Zero())}};
                continue;
            }
            const BodyState& b = step.bodies[on->index()];
            const Vec2 local = m.local(*on, PointId{p});
            points[m.points()[p].name] = {
                {"p", vec(b.position(local))}, {"v", vec(b.velocity(local))}, {"a", vec(b.acceleration(local))}};
        }
        s["points"] = points;
        if (!step.forces.empty()) {
            ordered_json actuators = ordered_json::object();
            for (std::size_t set = 0; set < analysis.sets.size(); ++set) {
                const ForceStep& f = step.forces[set];
                ordered_json a;
                a["status"] = std::string(toString(f.outcome.status));
                if (!f.outcome.ok()) a["problem"] = describe(f.outcome);
                ordered_json efforts = ordered_json::array();
                for (const auto& e : f.efforts) efforts.push_back(number(e));
                a["effort"] = efforts.size() == 1 ? efforts[0] : efforts;
                const std::size_t n = analysis.sets[set].actuators.size();
                if (n == 1) {
                    ordered_json ratios = ordered_json::array();
                    for (double r : f.rateRatios) ratios.push_back(number(r));
                    a["rate_ratio"] = ratios.size() == 1 ? ratios[0] : ratios;
                }
                else {
                    // ∂x_set/∂x_motion by rows (set actuators) and columns (motion drivers).
                    ordered_json rates = ordered_json::array();
                    const std::size_t dof = n == 0 ? 0 : f.rates.size() / n;
                    for (std::size_t k = 0; k < n && dof > 0; ++k) {
                        ordered_json row = ordered_json::array();
                        for (std::size_t i = 0; i < dof; ++i) row.push_back(number(f.rates[k * dof + i]));
                        rates.push_back(row);
                    }
                    a["rates"] = f.rates.empty() ? ordered_json(nullptr) : rates;
                    a["rate_conditioning"] = f.rates.empty() ? ordered_json(nullptr) : number(f.rateConditioning);
                }
                a["dead_point"] = deadPoints.at[set][k] != nullptr;
                const DeadPoint* next = deadPoints.afterStep[set][k];
                a["dead_point_before_next"] = next ? deadPointJson(analysis, *next) : ordered_json(nullptr);
                if (set > 0) {
                    ordered_json converted = ordered_json::array();
                    for (const auto& c : f.convertedEfforts) converted.push_back(number(c));
                    a["converted_effort"] = converted.size() == 1 ? converted[0] : converted;
                    a["virtual_power_residual"] = number(f.virtualPowerResidual);
                }
                const bool solved = f.outcome.ok();
                ordered_json reactions = ordered_json::object();
                for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
                    const Joint& joint = m.joints()[j];
                    const JointReaction& r = f.reactions[j];
                    const auto v = [solved](double x) { return solved ? number(x) : ordered_json(nullptr); };
                    ordered_json rj = {{"fx", v(r.force.x())}, {"fy", v(r.force.y())}};
                    if (joint.type != JointType::revolute) rj["fn"] = v(r.normal);
                    if (joint.type == JointType::prismatic) rj["m"] = v(r.moment);
                    reactions[joint.name] = rj;
                }
                a["reactions"] = reactions;
                actuators[analysis.sets[set].name] = a;
            }
            s["actuators"] = actuators;
        }
        std::string text = s.dump(1);
        for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 3))
            text.replace(at, 1, "\n  ");
        out << (k == 0 ? "\n  " : ",\n  ") << text;
    }
    ordered_json list = ordered_json::array();
    for (const DeadPoint& d : analysis.deadPoints) list.push_back(deadPointJson(analysis, d));
    out << (analysis.steps.empty() ? "]" : "\n ]") << ",\n \"dead_points\": " << list.dump() << "\n}\n";
}

}  // namespace dyad::cli::reference
