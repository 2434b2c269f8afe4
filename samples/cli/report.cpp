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
#include "progress.hpp"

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
    std::vector<EffortRange> ranges;           ///< by set actuator
    std::vector<const DeadPoint*> deadPoints;  ///< at a step and between steps, by step
    std::optional<double> virtualPower;        ///< max virtual power residual over the steps where it was computed
};

EffortSummary summarize(const Analysis& analysis, std::size_t set)
{
    EffortSummary s;
    const SetSummary& summary = analysis.summaries[set];
    s.ranges.resize(analysis.sets[set].actuators.size());
    for (const DeadPoint& d : analysis.deadPoints)
        if (d.set == set) s.deadPoints.push_back(&d);
    for (std::size_t a = 0; a < s.ranges.size() && a < summary.minEffort.size(); ++a) {
        if (!summary.minEffort[a] || !summary.maxEffort[a]) continue;
        s.ranges[a] = {*summary.minEffort[a], *summary.maxEffort[a], true};
    }
    s.virtualPower = summary.maxVirtualPowerResidual;
    return s;
}

/// The motion's coordinates at a dead point: "motor = 180.00°" (at a step) or
/// "motor ≈ 187.35°" (interpolated between steps).
std::string deadPointPlace(const Mechanism& m, const DeadPoint& d)
{
    std::string text;
    for (std::size_t k = 0; k < d.coordinates.size() && k < m.motion().drivers.size(); ++k) {
        const Actuator& a = m.actuator(m.motion().drivers[k].actuator);
        text += fmt::format("{}{} {} {}", k ? ", " : "", a.name, d.betweenSteps ? "≈" : "=",
                            formatCoordinate(a, d.coordinates[k]));
    }
    return text;
}

/// "at step 18 (motor = 180.00°)" or "between steps 37 and 38 (motor ≈ 187.35°)".
std::string deadPointText(const Mechanism& m, const DeadPoint& d)
{
    if (d.betweenSteps) return fmt::format("between steps {} and {} ({})", d.step, d.step + 1, deadPointPlace(m, d));
    return fmt::format("at step {} ({})", d.step, deadPointPlace(m, d));
}

/// "−1.2 … 3.4 N·m" or "none solved".
std::string rangeText(const EffortRange& r, const Actuator& a)
{
    if (!r.any) return "none solved";
    return fmt::format("{:.4g} … {:.4g} {}", r.min, r.max, effortUnit(a));
}

std::string verdict(const PairComparison& pair, bool predictedDifferent, double difference, double tolerance)
{
    if (pair.stepsCompared == 0) return "not compared";
    const bool equal = difference <= tolerance;
    if (!predictedDifferent) return equal ? "same (as predicted)" : "DIFFERS: prediction violated";
    return equal ? "conditioning but equal" : "differs (as predicted)";
}

bool contains(const std::vector<JointId>& joints, JointId j)
{
    return std::find(joints.begin(), joints.end(), j) != joints.end();
}

/// The joints the pair rule predicts invariant for a pair (every joint not predicted to differ).
std::vector<JointId> pairInvariant(const Mechanism& m, const PairComparison& pair)
{
    std::vector<JointId> invariant;
    for (std::uint32_t j = 0; j < m.joints().size(); ++j)
        if (!contains(pair.predictedConditioning, JointId{j})) invariant.push_back(JointId{j});
    return invariant;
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
                              {"name", groupName(g)},
                              {"class", g.assurClass > 0 ? ordered_json(g.assurClass) : ordered_json(nullptr)},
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
        const auto optionalNumber = [](std::optional<double> v) {
            return v && std::isfinite(*v) ? ordered_json(*v) : ordered_json(nullptr);
        };
        ordered_json efforts = ordered_json::object();
        for (std::size_t s = 0; s < analysis.sets.size(); ++s) {
            const EffortSummary e = summarize(analysis, s);
            const ActuatorSet& set = analysis.sets[s];
            const bool single = set.actuators.size() == 1;
            ordered_json dead = ordered_json::array();
            for (const DeadPoint* d : e.deadPoints) {
                ordered_json entry;
                entry["kind"] = d->betweenSteps ? "between steps" : "at step";
                if (d->betweenSteps)
                    entry["steps"] = {d->step, d->step + 1};
                else
                    entry["step"] = d->step;
                if (single) {
                    entry["coordinate"] =
                        d->coordinates.empty() ? ordered_json(nullptr) : optionalNumber(d->coordinates[0]);
                    if (d->betweenSteps)
                        entry["rate_ratios"] = {optionalNumber(d->measure), optionalNumber(d->measureAfter)};
                    else
                        entry["rate_ratio"] = optionalNumber(d->measure);
                }
                else {
                    ordered_json coordinates = ordered_json::array();
                    for (double v : d->coordinates) coordinates.push_back(optionalNumber(v));
                    entry["coordinates"] = coordinates;
                    if (d->betweenSteps)
                        entry["rate_determinants"] = {optionalNumber(d->measure), optionalNumber(d->measureAfter)};
                    else
                        entry["rate_conditioning"] = optionalNumber(d->measure);
                }
                dead.push_back(entry);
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
                                     {"virtual_power_residual", optionalNumber(e.virtualPower)}};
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
                                 {"virtual_power_residual", optionalNumber(e.virtualPower)}};
        }
        out["efforts"] = efforts;
        ordered_json joints = ordered_json::object();
        ordered_json pairs = ordered_json::object();
        for (std::size_t j = 0; j < m.joints().size(); ++j) {
            ordered_json perPair = ordered_json::object();
            for (const PairComparison& pair : analysis.pairs)
                perPair[pairName(analysis, pair)] =
                    pair.stepsCompared > 0 ? optionalNumber(pair.maxDifference[j]) : ordered_json(nullptr);
            joints[m.joints()[j].name] = perPair;
        }
        for (const PairComparison& pair : analysis.pairs) {
            const double tolerance = kEqualTolerance * pair.scale;
            ordered_json verdicts = ordered_json::object();
            bool violated = false;
            for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
                const bool predicted = contains(pair.predictedConditioning, JointId{j});
                violated = violated || (!predicted && pair.maxDifference[j] > tolerance);
                verdicts[m.joints()[j].name] = verdict(pair, predicted, pair.maxDifference[j], tolerance);
            }
            const bool compared = pair.stepsCompared > 0;
            pairs[pairName(analysis, pair)] = {
                {"predicted_conditioning", jointNames(m, pair.predictedConditioning)},
                {"predicted_invariant", jointNames(m, pairInvariant(m, pair))},
                {"steps_compared", pair.stepsCompared},
                {"tolerance", compared ? ordered_json(tolerance) : ordered_json(nullptr)},
                {"joints", verdicts},
                {"prediction_confirmed", compared ? ordered_json(!violated) : ordered_json(nullptr)}};
        }
        out["comparison"] = {{"joints", joints}, {"pairs", pairs}};
    }
    ordered_json problems = ordered_json::array();
    for (const auto& [k, o] : analysis.failures)
        problems.push_back({{"step", k}, {"status", std::string(toString(o.status))}, {"detail", describe(o)}});
    out["steps"] = {
        {"total", analysis.stepCount}, {"ok", analysis.stepCount - analysis.failures.size()}, {"problems", problems}};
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
            std::cout << fmt::format("    {}. {:<28} joints {:<16} {}\n", g + 1, groupLabel(m, group),
                                     joinNames(jointNames(m, joints)), toString(group.solver));
        }
        const ConditioningSet& c = analysis.conditioning[s];
        std::cout << fmt::format("  acts on: {}\n", joinNames(linkNames(m, c.actedLinks)));
        std::cout << fmt::format("  conditioning joints:              {}\n", joinNames(jointNames(m, c.conditioning)));
        std::cout << fmt::format("  not conditioned by this actuator: {}\n",
                                 joinNames(jointNames(m, c.nonConditioning)));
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
            if (e.deadPoints.empty()) std::cout << ", no dead points";
            if (e.virtualPower) std::cout << fmt::format(" (virtual power residual {:.1e})", *e.virtualPower);
            std::cout << '\n';
            if (!e.deadPoints.empty()) {
                std::vector<std::string> where;
                for (const DeadPoint* d : e.deadPoints) where.push_back(deadPointText(m, *d));
                std::cout << fmt::format("  dead points: {}\n", joinNames(where));
            }
        }
    }
    if (m.analysis() != AnalysisMode::kinematic && !analysis.pairs.empty()) {
        std::cout << "\nReactions that depend on the choice of actuator\n";
        std::cout
            << "  pair rule: the reaction at a joint is the same under the two actuators of a pair when the joint\n"
               "  lies, in both plans, outside the groups holding a body that either actuator acts on and outside\n"
               "  the groups those rest on; a joint that neither actuator conditions alone may still differ\n";
        for (const PairComparison& pair : analysis.pairs) {
            const double tolerance = kEqualTolerance * pair.scale;
            const std::string name =
                fmt::format("{} ~ {}", analysis.sets[pair.first].name, analysis.sets[pair.second].name);
            if (pair.stepsCompared == 0)
                std::cout << fmt::format("  {}: not compared (no step solved under both)\n", name);
            else
                std::cout << fmt::format("  {}: compared over {} of {} steps\n", name, pair.stepsCompared,
                                         analysis.stepCount);
            std::cout << fmt::format("    predicted to differ (conditioning for the pair): {}\n",
                                     joinNames(jointNames(m, pair.predictedConditioning)));
            std::cout << fmt::format("    predicted the same (invariant for the pair):     {}\n",
                                     joinNames(jointNames(m, pairInvariant(m, pair))));
            if (pair.stepsCompared == 0) {
                std::cout << "    verdict: not compared\n";
                continue;
            }
            std::cout << fmt::format("    {:<10} {:<16} {:>14}  {}\n", "joint", "prediction", "max |ΔR|", "measured");
            bool violated = false;
            for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
                const bool predicted = contains(pair.predictedConditioning, JointId{j});
                violated = violated || (!predicted && pair.maxDifference[j] > tolerance);
                std::cout << fmt::format("    {:<10} {:<16} {:>12.3e} N  {}\n", m.joints()[j].name,
                                         predicted ? "conditioning" : "invariant", pair.maxDifference[j],
                                         verdict(pair, predicted, pair.maxDifference[j], tolerance));
            }
            std::cout << fmt::format("    verdict: {}\n", violated ? "PREDICTION VIOLATED" : "prediction confirmed");
        }
    }
    std::cout << fmt::format("\nSteps: {} of {} solved\n", analysis.stepCount - analysis.failures.size(),
                             analysis.stepCount);
    for (const auto& [k, outcome] : analysis.failures)
        std::cout << fmt::format("  step {}: {}\n", k, describe(outcome));
}

}  // namespace

int runReport(const Options& options)
{
    const Mechanism m = loadMechanism(options.model);
    AnalysisOptions analysisOptions;
    analysisOptions.method = parseMethod(options.method);
    analysisOptions.threads = options.threads;
    analysisOptions.keepSteps = false;  // the report prints the summaries only
    TerminalProgress progress(options.quiet);
    analysisOptions.onProgress = [&](std::size_t done, std::size_t total) { progress.update("report", done, total); };
    const Analysis analysis = analyze(m, analysisOptions);
    progress.finish();
    if (!options.jsonFile.empty())
        writeOutput(options.jsonFile, [&](std::ostream& o) { o << toJson(m, analysis).dump(2) << '\n'; });
    else
        printText(m, analysis);
    const std::size_t failed = analysis.failures.size();
    std::size_t dead = 0, between = 0;
    for (const SetSummary& summary : analysis.summaries) dead += summary.deadPointSteps;
    for (const DeadPoint& d : analysis.deadPoints) between += d.betweenSteps ? 1 : 0;
    if (failed + dead + between == 0) return 0;
    std::cerr << fmt::format(
        "dyad: {}: {} of {} steps not solved, {} dead-point step(s), {} dead point(s) between steps (see the "
        "report)\n",
        m.sourceFile(), failed, analysis.stepCount, dead, between);
    return 1;
}

}  // namespace dyad::cli
