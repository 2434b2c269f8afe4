// The paper's analysis (§2): one motion, the forces under every actuator, compared.
#include "dyad/dynamics/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/log.hpp"

namespace dyad {

namespace {

/// The unit a coordinate's rate is measured in, for dimensionless rate ratios: angles in
/// radians, lengths in the mechanism's length scale.
double coordinateScale(const Mechanism& mechanism, ActuatorId id)
{
    switch (mechanism.actuator(id).type) {
    case ActuatorType::angle:
    case ActuatorType::orientation:
    case ActuatorType::torque: return 1.0;
    case ActuatorType::distance:
    case ActuatorType::slide:
    case ActuatorType::force: return mechanism.lengthScale();
    }
    return 1.0;
}

/// Below this dimensionless rate ratio an actuator is at a dead point: its effort would
/// be more than a million times the motion's.
constexpr double kDeadPointRatio = 1e-6;

std::vector<ActuatorSet> actuatorSets(const Mechanism& mechanism, const std::vector<ActuatorId>& motionActuators,
                                      const AnalysisOptions& options)
{
    const auto wanted = [&](ActuatorId id) {
        return options.only.empty() || std::find(options.only.begin(), options.only.end(), id) != options.only.end();
    };
    std::vector<ActuatorSet> sets;
    if (motionActuators.size() == 1) {
        // The motion's actuator first, then the others in file order.
        sets.push_back({mechanism.actuator(motionActuators[0]).name, motionActuators});
        for (std::uint32_t a = 0; a < mechanism.actuators().size(); ++a) {
            const ActuatorId id{a};
            if (id == motionActuators[0] || !wanted(id)) continue;
            sets.push_back({mechanism.actuator(id).name, {id}});
        }
        return sets;
    }
    // n DOF: the motion's set, then each other actuator swapped in for one of the motion's
    // actuators, where the swap still drives the mechanism (checked by decompose()).
    std::string name;
    for (ActuatorId id : motionActuators) name += (name.empty() ? "" : "+") + mechanism.actuator(id).name;
    sets.push_back({name, motionActuators});
    for (std::uint32_t a = 0; a < mechanism.actuators().size(); ++a) {
        const ActuatorId id{a};
        if (std::find(motionActuators.begin(), motionActuators.end(), id) != motionActuators.end() || !wanted(id))
            continue;
        for (std::size_t k = 0; k < motionActuators.size(); ++k) {
            std::vector<ActuatorId> swapped = motionActuators;
            swapped[k] = id;
            try {
                (void)decompose(mechanism, swapped, Method::plan);
            }
            catch (const ModelError&) {
                continue;
            }
            std::string setName;
            for (ActuatorId s : swapped) setName += (setName.empty() ? "" : "+") + mechanism.actuator(s).name;
            sets.push_back({setName, swapped});
        }
    }
    return sets;
}

double reactionMagnitude(const JointReaction& r, double length) { return r.force.norm() + std::abs(r.moment) / length; }

}  // namespace

std::optional<double> convertEffort(double effort, double rateFrom, double rateTo, double tolerance)
{
    if (!(std::abs(rateTo) > tolerance * std::abs(rateFrom))) return std::nullopt;
    return effort * rateFrom / rateTo;
}

Analysis analyze(const Mechanism& mechanism, const AnalysisOptions& options)
{
    Analysis analysis;
    std::vector<ActuatorId> motionActuators;
    for (const Driver& d : mechanism.motion().drivers) motionActuators.push_back(d.actuator);
    if (motionActuators.empty())
        throw ModelError(mechanism.motion().where, "motion", "no actuator prescribes the motion (`by:` is missing)");
    analysis.motionPlan = decompose(mechanism, motionActuators, options.method);

    const bool forces = mechanism.analysis() != AnalysisMode::kinematic;
    analysis.sets = actuatorSets(mechanism, motionActuators, options);
    for (const ActuatorSet& set : analysis.sets) {
        analysis.forcePlans.push_back(set.actuators == motionActuators ? analysis.motionPlan
                                                                        : decompose(mechanism, set.actuators,
                                                                                    options.method));
        analysis.conditioning.push_back(conditioning(mechanism, analysis.forcePlans.back(), set.actuators));
    }

    std::vector<ForceData> forceData;
    for (const Plan& plan : analysis.forcePlans) forceData.emplace_back(mechanism, plan);
    const std::size_t dof = motionActuators.size();
    Data unitRates(mechanism, analysis.motionPlan);
    std::vector<double> unit(dof, 0.0);

    SweepOptions sweepOptions;
    sweepOptions.storeBodies = false;
    sweepOptions.onStep = [&](int, const Data& data, const Outcome& outcome) {
        AnalysisStep step;
        step.coordinates = data.x;
        step.kinematics = outcome;
        step.bodies = data.bodies;
        if (forces && outcome.ok()) {
            // Rates of every actuator coordinate per unit rate of the motion (1 DOF) — the
            // distribution of virtual displacements (paper §2.1).
            std::vector<double> motionEffortPower;
            unitRates = data;  // same sizes: copies the factorizations too, no allocation
            Outcome unitOutcome = Outcome::success();
            if (dof == 1) {
                unit[0] = 1.0;
                unitOutcome = solveVelocities(mechanism, analysis.motionPlan, unitRates, unit);
            }
            double motionEffort = 0.0;
            for (std::size_t s = 0; s < analysis.sets.size(); ++s) {
                const ActuatorSet& set = analysis.sets[s];
                ForceStep force;
                force.outcome = solveReactions(mechanism, analysis.forcePlans[s], data.bodies, mechanism.analysis(),
                                               forceData[s]);
                force.reactions = forceData[s].reactions;
                for (std::size_t k = 0; k < set.actuators.size(); ++k) {
                    const ActuatorId id = set.actuators[k];
                    double ratio = 1.0;
                    if (dof == 1 && unitOutcome.ok()) ratio = actuatorRate(mechanism, id, unitRates);
                    force.rateRatios.push_back(ratio);
                    const double normalized =
                        ratio * coordinateScale(mechanism, id) / coordinateScale(mechanism, motionActuators[0]);
                    const bool dead = force.outcome.status == StepStatus::deadPoint ||
                                      (dof == 1 && std::abs(normalized) < kDeadPointRatio);
                    if (dead) {
                        if (force.outcome.ok())
                            force.outcome = Outcome{StepStatus::deadPoint, set.name, "rates", "rate ratio", ratio};
                        force.efforts.push_back(std::nullopt);
                    }
                    else if (force.outcome.ok()) {
                        force.efforts.push_back(forceData[s].efforts[k]);
                    }
                    else {
                        force.efforts.push_back(std::nullopt);
                    }
                }
                if (dof == 1 && s == 0 && force.efforts[0]) motionEffort = *force.efforts[0];
                if (dof == 1 && s > 0 && force.efforts[0]) {
                    // Virtual power: τ·ẋ equals the motion actuator's τ_m·ẋ_m (ẋ_m = 1).
                    const double scale = std::max({std::abs(motionEffort), std::abs(*force.efforts[0] * force.rateRatios[0]),
                                                   1e-300});
                    force.virtualPowerResidual = std::abs(*force.efforts[0] * force.rateRatios[0] - motionEffort) / scale;
                }
                step.forces.push_back(std::move(force));
            }
        }
        analysis.steps.push_back(std::move(step));
    };
    (void)sweep(mechanism, analysis.motionPlan, sweepOptions);

    // Pairwise comparison of reactions against the prediction.
    if (forces) {
        const double length = mechanism.lengthScale();
        double scale = 0.0;
        for (const AnalysisStep& step : analysis.steps)
            for (const ForceStep& f : step.forces)
                if (f.outcome.ok())
                    for (const JointReaction& r : f.reactions) scale = std::max(scale, reactionMagnitude(r, length));
        for (std::size_t a = 0; a < analysis.sets.size(); ++a) {
            for (std::size_t b = a + 1; b < analysis.sets.size(); ++b) {
                PairComparison pair;
                pair.first = a;
                pair.second = b;
                pair.scale = scale > 0.0 ? scale : 1.0;
                if (dof == 1)
                    pair.predictedConditioning =
                        pairConditioning(mechanism, analysis.forcePlans[a], analysis.forcePlans[b],
                                         analysis.sets[a].actuators[0], analysis.sets[b].actuators[0]);
                pair.maxDifference.assign(mechanism.joints().size(), 0.0);
                for (const AnalysisStep& step : analysis.steps) {
                    if (step.forces.empty() || !step.forces[a].outcome.ok() || !step.forces[b].outcome.ok()) continue;
                    for (std::size_t j = 0; j < mechanism.joints().size(); ++j) {
                        const JointReaction& ra = step.forces[a].reactions[j];
                        const JointReaction& rb = step.forces[b].reactions[j];
                        const double difference =
                            (ra.force - rb.force).norm() + std::abs(ra.moment - rb.moment) / length;
                        pair.maxDifference[j] = std::max(pair.maxDifference[j], difference);
                    }
                }
                analysis.pairs.push_back(std::move(pair));
            }
        }
    }
    return analysis;
}

}  // namespace dyad
