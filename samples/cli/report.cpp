// `dyad report MODEL [--json F]`: the main job. Structure (groups in solving order per
// actuator), conditioning per actuator, efforts with dead points, and the measured
// comparison of reactions between every pair of actuators next to the prediction.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "format.hpp"

namespace dyad::cli {

namespace {

using nlohmann::ordered_json;

/// Relative tolerance under which two reactions count as equal.
constexpr double kEqualTolerance = 1e-9;

struct EffortRange {
    double min = 0.0, max = 0.0;
    bool any = false;
};

struct EffortSummary {
    std::vector<EffortRange> ranges;  ///< by set actuator
    std::vector<std::size_t> deadPoints;
    double virtualPower = 0.0;  ///< max virtual power residual over the steps solved
    bool anyResidual = false;
};

EffortSummary summarize(const Analysis& analysis, std::size_t set)
{
    EffortSummary s;
    s.ranges.resize(analysis.sets[set].actuators.size());
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const AnalysisStep& step = analysis.steps[k];
        if (step.forces.size() <= set) continue;
        const ForceStep& f = step.forces[set];
        if (f.outcome.status == StepStatus::deadPoint) s.deadPoints.push_back(k);
        bool solved = !f.efforts.empty();
        for (std::size_t a = 0; a < f.efforts.size() && a < s.ranges.size(); ++a) {
            if (!f.efforts[a]) {
                solved = false;
                continue;
            }
            EffortRange& r = s.ranges[a];
            const double e = *f.efforts[a];
            r.min = r.any ? std::min(r.min, e) : e;
            r.max = r.any ? std::max(r.max, e) : e;
            r.any = true;
        }
        if (solved) {
            s.virtualPower = std::max(s.virtualPower, f.virtualPowerResidual);
            s.anyResidual = true;
        }
    }
    return s;
}

/// "−1.2 … 3.4 N·m" or "none solved".
std::string rangeText(const EffortRange& r, const Actuator& a)
{
    if (!r.any) return "none solved";
    return fmt::format("{:.4g} … {:.4g} {}", r.min, r.max, effortUnit(a));
}

std::string verdict(bool predictedDifferent, double difference, double tolerance)
{
    const bool equal = difference <= tolerance;
    if (!predictedDifferent) return equal ? "same (as predicted)" : "DIFFERS: prediction violated";
    return equal ? "conditioning but equal" : "differs (as predicted)";
}

bool contains(const std::vector<JointId>& joints, JointId j)
{
    return std::find(joints.begin(), joints.end(), j) != joints.end();
}

std::string pairName(const Analysis& analysis, const PairComparison& pair)
{
    return analysis.sets[pair.first].name + "~" + analysis.sets[pair.second].name;
}

ordered_json toJson(const Mechanism& m, const Analysis& analysis)
{
    ordered_json out;
    out["model"] = m.name();
    out["file"] = m.sourceFile();
    out["dof"] = m.mobility();
    out["analysis"] = std::string(toString(m.analysis()));
    out["warnings"] = warningsJson(m);
    ordered_json motion = ordered_json::array();
    for (const Driver& d : m.motion().drivers)
        motion.push_back({{"by", m.actuator(d.actuator).name},
                          {"from", d.from},
                          {"to", d.to},
                          {"steps", m.motion().steps},
                          {"speed", d.speed},
                          {"acceleration", d.acceleration},
                          {"unit", coordinateUnit(m.actuator(d.actuator))}});
    out["motion"] = motion;
    ordered_json plans = ordered_json::object();
    ordered_json conditioningJson = ordered_json::object();
    for (std::size_t s = 0; s < analysis.sets.size(); ++s) {
        ordered_json groups = ordered_json::array();
        for (const Group& g : analysis.forcePlans[s].groups) {
            std::vector<JointId> joints = g.internalJoints;
            joints.insert(joints.end(), g.externalJoints.begin(), g.externalJoints.end());
            std::sort(joints.begin(), joints.end());
            groups.push_back({{"kind", std::string(toString(g.kind))},
                              {"class", g.assurClass},
                              {"links", linkNames(m, g.links)},
                              {"joints", jointNames(m, joints)},
                              {"internal_joints", jointNames(m, g.internalJoints)},
                              {"external_joints", jointNames(m, g.externalJoints)},
                              {"drivers",
                               [&] {
                                   std::vector<std::string> names;
                                   for (ActuatorId a : g.drivers) names.push_back(m.actuator(a).name);
                                   return names;
                               }()},
                              {"depends_on", g.dependsOn},
                              {"solver", std::string(toString(g.solver))},
                              {"branch", g.branch}});
        }
        plans[analysis.sets[s].name] = groups;
        const ConditioningSet& c = analysis.conditioning[s];
        conditioningJson[analysis.sets[s].name] = {{"acted_links", linkNames(m, c.actedLinks)},
                                                   {"conditioning", jointNames(m, c.conditioning)},
                                                   {"non_conditioning", jointNames(m, c.nonConditioning)}};
    }
    out["plans"] = plans;
    out["conditioning"] = conditioningJson;

    if (m.analysis() != AnalysisMode::kinematic) {
        ordered_json efforts = ordered_json::object();
        for (std::size_t s = 0; s < analysis.sets.size(); ++s) {
            const EffortSummary e = summarize(analysis, s);
            const ActuatorSet& set = analysis.sets[s];
            const bool single = set.actuators.size() == 1;
            ordered_json dead = ordered_json::array();
            for (std::size_t k : e.deadPoints) {
                const ForceStep& f = analysis.steps[k].forces[s];
                const std::vector<double>& x = analysis.steps[k].coordinates;
                if (single)
                    dead.push_back({{"step", k},
                                    {"coordinate", x.empty() ? 0.0 : finiteOrZero(x[0])},
                                    {"rate_ratio", f.rateRatios.empty() ? 0.0 : finiteOrZero(f.rateRatios[0])}});
                else {
                    ordered_json coordinates = ordered_json::array();
                    for (double v : x) coordinates.push_back(finiteOrZero(v));
                    dead.push_back({{"step", k},
                                    {"coordinates", coordinates},
                                    {"rate_conditioning", finiteOrZero(f.rateConditioning)}});
                }
            }
            const auto range = [](const EffortRange& r) {
                return std::pair{r.any ? ordered_json(finiteOrZero(r.min)) : ordered_json(),
                                 r.any ? ordered_json(finiteOrZero(r.max)) : ordered_json()};
            };
            if (single) {
                const auto [min, max] = range(e.ranges[0]);
                efforts[set.name] = {{"min", min},
                                     {"max", max},
                                     {"unit", effortUnit(m.actuator(set.actuators[0]))},
                                     {"dead_points", dead},
                                     {"virtual_power_residual", finiteOrZero(e.virtualPower)}};
                continue;
            }
            // n DOF: one range per actuator of the set.
            ordered_json actuators = ordered_json::object();
            for (std::size_t k = 0; k < set.actuators.size(); ++k) {
                const Actuator& a = m.actuator(set.actuators[k]);
                const auto [min, max] = range(e.ranges[k]);
                actuators[a.name] = {{"min", min}, {"max", max}, {"unit", effortUnit(a)}};
            }
            efforts[set.name] = {{"actuators", actuators},
                                 {"dead_points", dead},
                                 {"virtual_power_residual", finiteOrZero(e.virtualPower)}};
        }
        out["efforts"] = efforts;
        ordered_json joints = ordered_json::object();
        ordered_json pairs = ordered_json::object();
        for (std::size_t j = 0; j < m.joints().size(); ++j) {
            ordered_json perPair = ordered_json::object();
            for (const PairComparison& pair : analysis.pairs)
                perPair[pairName(analysis, pair)] = finiteOrZero(pair.maxDifference[j]);
            joints[m.joints()[j].name] = perPair;
        }
        for (const PairComparison& pair : analysis.pairs) {
            const double tolerance = kEqualTolerance * pair.scale;
            ordered_json verdicts = ordered_json::object();
            bool violated = false;
            for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
                const bool predicted = contains(pair.predictedConditioning, JointId{j});
                const std::string v = verdict(predicted, pair.maxDifference[j], tolerance);
                violated = violated || (!predicted && pair.maxDifference[j] > tolerance);
                verdicts[m.joints()[j].name] = v;
            }
            pairs[pairName(analysis, pair)] = {{"predicted_conditioning", jointNames(m, pair.predictedConditioning)},
                                               {"tolerance", tolerance},
                                               {"joints", verdicts},
                                               {"prediction_confirmed", !violated}};
        }
        out["comparison"] = {{"joints", joints}, {"pairs", pairs}};
    }
    ordered_json problems = ordered_json::array();
    std::size_t ok = 0;
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const Outcome& o = analysis.steps[k].kinematics;
        if (o.ok()) {
            ++ok;
            continue;
        }
        problems.push_back({{"step", k}, {"status", std::string(toString(o.status))}, {"detail", describe(o)}});
    }
    out["steps"] = {{"total", analysis.steps.size()}, {"ok", ok}, {"problems", problems}};
    return out;
}

void printText(const Mechanism& m, const Analysis& analysis)
{
    std::cout << fmt::format("{}\n", m.name());
    std::cout << fmt::format("  file: {}\n  {} moving links, {} joints, {} actuators, DOF {} (Grübler)\n",
                             m.sourceFile(), m.movingLinkCount(), m.joints().size(), m.actuators().size(),
                             m.mobility());
    for (const Driver& d : m.motion().drivers) {
        const Actuator& a = m.actuator(d.actuator);
        std::cout << fmt::format("  motion: {} from {} to {} in {} steps; analysis: {}\n", a.name,
                                 formatCoordinate(a, d.from), formatCoordinate(a, d.to), m.motion().steps,
                                 toString(m.analysis()));
    }
    for (std::size_t s = 0; s < analysis.sets.size(); ++s) {
        const ActuatorSet& set = analysis.sets[s];
        std::string types;
        for (ActuatorId id : set.actuators)
            types += (types.empty() ? "" : "+") + std::string(toString(m.actuator(id).type));
        std::cout << fmt::format("\n{} {} ({}){}\n", set.actuators.size() == 1 ? "Actuator" : "Actuator set", set.name,
                                 types, s == 0 ? " — prescribes the motion" : "");
        std::cout << "  groups in solving order:\n";
        const Plan& plan = analysis.forcePlans[s];
        for (std::size_t g = 0; g < plan.groups.size(); ++g) {
            const Group& group = plan.groups[g];
            std::vector<JointId> joints = group.internalJoints;
            joints.insert(joints.end(), group.externalJoints.begin(), group.externalJoints.end());
            std::sort(joints.begin(), joints.end());
            std::cout << fmt::format("    {}. {:<28} joints {:<16} {}\n", g + 1, group.label(m),
                                     joinNames(jointNames(m, joints)), toString(group.solver));
        }
        const ConditioningSet& c = analysis.conditioning[s];
        std::cout << fmt::format("  acts on: {}\n", joinNames(linkNames(m, c.actedLinks)));
        std::cout << fmt::format("  conditioning joints:     {}\n", joinNames(jointNames(m, c.conditioning)));
        std::cout << fmt::format("  non-conditioning joints: {}\n", joinNames(jointNames(m, c.nonConditioning)));
        if (m.analysis() != AnalysisMode::kinematic) {
            const EffortSummary e = summarize(analysis, s);
            if (set.actuators.size() == 1)
                std::cout << fmt::format("  effort: {}", rangeText(e.ranges[0], m.actuator(set.actuators[0])));
            else {
                std::vector<std::string> parts;
                for (std::size_t k = 0; k < set.actuators.size(); ++k) {
                    const Actuator& a = m.actuator(set.actuators[k]);
                    parts.push_back(fmt::format("{} {}", a.name, rangeText(e.ranges[k], a)));
                }
                std::string joined;
                for (const std::string& part : parts) joined += (joined.empty() ? "" : "; ") + part;
                std::cout << "  efforts: " << joined;
            }
            if (e.deadPoints.empty())
                std::cout << ", no dead points";
            else {
                std::vector<std::string> where;
                for (std::size_t k : e.deadPoints) where.push_back(fmt::format("step {}", k));
                std::cout << fmt::format(", dead points at {}", joinNames(where));
            }
            if (s > 0 && e.anyResidual) std::cout << fmt::format(" (virtual power residual {:.1e})", e.virtualPower);
            std::cout << '\n';
        }
    }
    if (m.analysis() != AnalysisMode::kinematic && !analysis.pairs.empty()) {
        std::cout << "\nReactions that depend on the choice of actuator\n";
        for (const PairComparison& pair : analysis.pairs) {
            const double tolerance = kEqualTolerance * pair.scale;
            std::cout << fmt::format("  {} ~ {}: predicted to differ at {}\n", analysis.sets[pair.first].name,
                                     analysis.sets[pair.second].name,
                                     joinNames(jointNames(m, pair.predictedConditioning)));
            std::cout << fmt::format("    {:<10} {:<16} {:>14}  {}\n", "joint", "prediction", "max |ΔR|", "measured");
            bool violated = false;
            for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
                const bool predicted = contains(pair.predictedConditioning, JointId{j});
                violated = violated || (!predicted && pair.maxDifference[j] > tolerance);
                std::cout << fmt::format("    {:<10} {:<16} {:>12.3e} N  {}\n", m.joints()[j].name,
                                         predicted ? "conditioning" : "invariant", pair.maxDifference[j],
                                         verdict(predicted, pair.maxDifference[j], tolerance));
            }
            std::cout << fmt::format("    verdict: {}\n", violated ? "PREDICTION VIOLATED" : "prediction confirmed");
        }
    }
    std::size_t failed = 0;
    for (const AnalysisStep& step : analysis.steps) failed += step.kinematics.ok() ? 0 : 1;
    std::cout << fmt::format("\nSteps: {} of {} solved\n", analysis.steps.size() - failed, analysis.steps.size());
    for (std::size_t k = 0; k < analysis.steps.size(); ++k)
        if (!analysis.steps[k].kinematics.ok())
            std::cout << fmt::format("  step {}: {}\n", k, describe(analysis.steps[k].kinematics));
}

}  // namespace

int runReport(const Options& options)
{
    const Mechanism m = loadMechanism(options.model);
    AnalysisOptions analysisOptions;
    analysisOptions.method = parseMethod(options.method);
    const Analysis analysis = analyze(m, analysisOptions);
    if (!options.jsonFile.empty())
        writeOutput(options.jsonFile, [&](std::ostream& o) { o << toJson(m, analysis).dump(2) << '\n'; });
    else
        printText(m, analysis);
    std::size_t failed = 0, dead = 0;
    for (const AnalysisStep& step : analysis.steps) {
        failed += step.kinematics.ok() ? 0 : 1;
        for (const ForceStep& f : step.forces) dead += f.outcome.status == StepStatus::deadPoint ? 1 : 0;
    }
    if (failed + dead == 0) return 0;
    std::cerr << fmt::format("dyad: {}: {} of {} steps not solved, {} dead-point step(s) (see the report)\n",
                             m.sourceFile(), failed, analysis.steps.size(), dead);
    return 1;
}

}  // namespace dyad::cli
