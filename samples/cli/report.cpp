// `dyad report MODEL [--json]`: the main job. Structure (groups in solving order per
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

struct EffortSummary {
    double min = 0.0, max = 0.0;
    bool any = false;
    std::vector<std::size_t> deadPoints;
    double virtualPower = 0.0;
};

EffortSummary summarize(const Analysis& analysis, std::size_t set)
{
    EffortSummary s;
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const AnalysisStep& step = analysis.steps[k];
        if (step.forces.size() <= set) continue;
        const ForceStep& f = step.forces[set];
        if (f.outcome.status == StepStatus::deadPoint) s.deadPoints.push_back(k);
        if (f.efforts.empty() || !f.efforts[0]) continue;
        const double e = *f.efforts[0];
        s.min = s.any ? std::min(s.min, e) : e;
        s.max = s.any ? std::max(s.max, e) : e;
        s.any = true;
        s.virtualPower = std::max(s.virtualPower, f.virtualPowerResidual);
    }
    return s;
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
                              {"drivers", [&] {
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
            const Actuator& a = m.actuator(analysis.sets[s].actuators[0]);
            ordered_json dead = ordered_json::array();
            for (std::size_t k : e.deadPoints) {
                const ForceStep& f = analysis.steps[k].forces[s];
                dead.push_back({{"step", k},
                                {"coordinate", analysis.steps[k].coordinates.empty()
                                                   ? 0.0
                                                   : finiteOrZero(analysis.steps[k].coordinates[0])},
                                {"rate_ratio", f.rateRatios.empty() ? 0.0 : finiteOrZero(f.rateRatios[0])}});
            }
            efforts[analysis.sets[s].name] = {{"min", e.any ? ordered_json(finiteOrZero(e.min)) : ordered_json()},
                                              {"max", e.any ? ordered_json(finiteOrZero(e.max)) : ordered_json()},
                                              {"unit", effortUnit(a)},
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
        const Actuator& a = m.actuator(set.actuators[0]);
        std::cout << fmt::format("\nActuator {} ({}){}\n", set.name, toString(a.type),
                                 s == 0 ? " — prescribes the motion" : "");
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
            if (e.any)
                std::cout << fmt::format("  effort: {:.4g} … {:.4g} {}", e.min, e.max, effortUnit(a));
            else
                std::cout << "  effort: none solved";
            if (e.deadPoints.empty())
                std::cout << ", no dead points";
            else {
                std::vector<std::string> where;
                for (std::size_t k : e.deadPoints) where.push_back(fmt::format("step {}", k));
                std::cout << fmt::format(", dead points at {}", joinNames(where));
            }
            if (s > 0 && e.any) std::cout << fmt::format(" (virtual power residual {:.1e})", e.virtualPower);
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
    if (options.json)
        std::cout << toJson(m, analysis).dump(2) << '\n';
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
