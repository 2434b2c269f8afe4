// The paper's analysis (§2): one motion, the forces under every actuator, compared.
#include "dyad/dynamics/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/log.hpp"
#include "dyad/dynamics/program.hpp"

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

/// The measure whose sign change between two steps is a dead point between them: the rate
/// ratio (1 DOF) or the determinant of the dimensionless rate matrix R̂ (n DOF, R̂ as in
/// convertEfforts). nullopt when the rates were not computed or the matrix is not square.
std::optional<double> rateSignMeasure(const ForceStep& f, std::size_t actuators, std::span<const double> motionScales,
                                      std::span<const double> setScales)
{
    const std::size_t dof = motionScales.size();
    if (actuators != dof || f.rates.size() != actuators * dof) return std::nullopt;
    if (dof == 1) return f.rates[0];
    Eigen::MatrixXd scaled(static_cast<Eigen::Index>(dof), static_cast<Eigen::Index>(dof));
    for (std::size_t k = 0; k < dof; ++k)
        for (std::size_t i = 0; i < dof; ++i)
            scaled(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) =
                f.rates[k * dof + i] * motionScales[i] / setScales[k];
    const double determinant = scaled.determinant();
    if (!std::isfinite(determinant)) return std::nullopt;
    return determinant;
}

/// The dead points of set `s` over the sweep (DeadPoint): at the steps whose status says so,
/// and between two steps where the rate measure changes sign.
void findDeadPoints(Analysis& analysis, std::size_t s, std::span<const double> motionScales,
                    std::span<const double> setScales)
{
    const std::size_t n = analysis.sets[s].actuators.size();
    const auto forceAt = [&](std::size_t k) -> const ForceStep* {
        const AnalysisStep& step = analysis.steps[k];
        return step.kinematics.ok() && step.forces.size() > s ? &step.forces[s] : nullptr;
    };
    const auto isDead = [&](const ForceStep* f) { return f && f->outcome.status == StepStatus::deadPoint; };
    for (std::size_t k = 0; k < analysis.steps.size(); ++k) {
        const ForceStep* here = forceAt(k);
        if (isDead(here)) {
            const double measure = n == 1 && !here->rateRatios.empty() ? here->rateRatios[0] : here->rateConditioning;
            analysis.deadPoints.push_back({s, k, false, 0.0, analysis.steps[k].coordinates, measure, measure});
            continue;
        }
        if (k + 1 >= analysis.steps.size()) continue;
        const ForceStep* next = forceAt(k + 1);
        if (!here || !next || isDead(next)) continue;
        const auto m0 = rateSignMeasure(*here, n, motionScales, setScales);
        const auto m1 = rateSignMeasure(*next, n, motionScales, setScales);
        if (!m0 || !m1 || !(*m0 * *m1 < 0.0)) continue;
        // The zero of the straight line through (k, m0) and (k + 1, m1).
        const double t = *m0 / (*m0 - *m1);
        const std::vector<double>& x0 = analysis.steps[k].coordinates;
        const std::vector<double>& x1 = analysis.steps[k + 1].coordinates;
        std::vector<double> x(x0.size());
        for (std::size_t d = 0; d < x.size(); ++d) x[d] = x0[d] + t * (x1[d] - x0[d]);
        analysis.deadPoints.push_back({s, k, true, t, std::move(x), *m0, *m1});
    }
}

}  // namespace

std::optional<double> convertEffort(double effort, double rateFrom, double rateTo, double tolerance)
{
    if (!(std::abs(rateTo) > tolerance * std::abs(rateFrom))) return std::nullopt;
    return effort * rateFrom / rateTo;
}

EffortConversion convertEfforts(std::span<const double> efforts, const Eigen::MatrixXd& rates,
                                std::span<const double> scalesFrom, std::span<const double> scalesTo, double tolerance)
{
    const auto n = static_cast<std::size_t>(rates.rows());
    if (static_cast<std::size_t>(rates.cols()) != n)
        throw std::invalid_argument(
            fmt::format("convertEfforts: the rate matrix is {}×{}, not square", rates.rows(), rates.cols()));
    if (efforts.size() != n)
        throw std::invalid_argument(
            fmt::format("convertEfforts: {} efforts for a rate matrix with {} columns", efforts.size(), n));
    if (!scalesFrom.empty() && scalesFrom.size() != n)
        throw std::invalid_argument(
            fmt::format("convertEfforts: {} scalesFrom for {} actuators", scalesFrom.size(), n));
    if (!scalesTo.empty() && scalesTo.size() != n)
        throw std::invalid_argument(fmt::format("convertEfforts: {} scalesTo for {} actuators", scalesTo.size(), n));
    for (std::size_t k = 0; k < n; ++k)
        if (!std::isfinite(efforts[k]))
            throw std::invalid_argument(fmt::format("convertEfforts: effort {} is not finite", k));
    const auto from = [&](std::size_t k) { return scalesFrom.empty() ? 1.0 : scalesFrom[k]; };
    const auto to = [&](std::size_t k) { return scalesTo.empty() ? 1.0 : scalesTo[k]; };

    EffortConversion result;
    result.efforts.assign(n, std::nullopt);
    if (n == 0) {
        result.rateConditioning = 1.0;
        return result;
    }
    // Dimensionless R̂ = diag(1/s_to)·R·diag(s_from): rates per unit of each coordinate.
    Eigen::MatrixXd scaled(rates.rows(), rates.cols());
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) {
            const auto r = static_cast<Eigen::Index>(i), c = static_cast<Eigen::Index>(j);
            scaled(r, c) = rates(r, c) * from(j) / to(i);
        }
    double measure = 0.0;
    if (scaled.allFinite()) {
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled);
        const Eigen::VectorXd& sigma = svd.singularValues();  // descending
        measure = sigma[sigma.size() - 1] / std::max(1.0, sigma[0]);
    }
    result.rateConditioning = std::isfinite(measure) ? measure : 0.0;
    const auto dead = [&] {
        result.efforts.assign(n, std::nullopt);
        result.outcome =
            Outcome{StepStatus::deadPoint, "", "virtual power", "rate conditioning", result.rateConditioning};
        return result;
    };
    if (!(result.rateConditioning >= tolerance)) return dead();
    // τ_to = R^{−T}·τ_from, solved in the dimensionless form R̂ᵀ·(s_to ∘ τ_to) = s_from ∘ τ_from.
    Eigen::VectorXd rhs(scaled.rows());
    for (std::size_t k = 0; k < n; ++k) rhs[static_cast<Eigen::Index>(k)] = efforts[k] * from(k);
    const Eigen::VectorXd y = scaled.transpose().partialPivLu().solve(rhs);
    if (!y.allFinite()) return dead();
    for (std::size_t k = 0; k < n; ++k) result.efforts[k] = y[static_cast<Eigen::Index>(k)] / to(k);
    return result;
}

Outcome actuatorRateMatrix(const Mechanism& mechanism, const Plan& motionPlan, const Data& state,
                           std::span<const ActuatorId> to, Data& buffer, Eigen::MatrixXd& rates)
{
    if (state.groups.size() != motionPlan.groups.size() || buffer.groups.size() != motionPlan.groups.size() ||
        state.bodies.size() != mechanism.links().size() || buffer.bodies.size() != mechanism.links().size() ||
        state.x.size() != motionPlan.actuators.size())
        throw std::invalid_argument("actuatorRateMatrix: the Data was not built for this plan");
    const std::size_t dof = motionPlan.actuators.size();
    rates.resize(static_cast<Eigen::Index>(to.size()), static_cast<Eigen::Index>(dof));
    // Only what a velocity solve reads: the positions, the driver coordinates and the
    // factorizations of the numeric groups at these positions (same sizes: no allocation).
    std::copy(state.bodies.begin(), state.bodies.end(), buffer.bodies.begin());
    std::copy(state.x.begin(), state.x.end(), buffer.x.begin());
    for (std::size_t g = 0; g < motionPlan.groups.size(); ++g)
        if (motionPlan.groups[g].solver == SolverKind::numeric) buffer.groups[g].lu = state.groups[g].lu;
    std::vector<double> unit(dof, 0.0);
    for (std::size_t i = 0; i < dof; ++i) {
        std::fill(unit.begin(), unit.end(), 0.0);
        unit[i] = 1.0;
        const Outcome outcome = solveVelocities(mechanism, motionPlan, buffer, unit);
        if (!outcome.ok()) return outcome;
        for (std::size_t k = 0; k < to.size(); ++k)
            rates(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) = actuatorRate(mechanism, to[k], buffer);
    }
    return Outcome::success();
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
    // Conditioning is a property of the mechanism and the actuators (paper §2.2), not of
    // the solver: it is read off the Assur decomposition whatever the method. The global
    // method's plan has a single group holding every body, which would make every joint
    // conditioning, so its sets are decomposed once more into Assur groups for that.
    std::vector<Plan> structuralPlans;
    for (const ActuatorSet& set : analysis.sets) {
        analysis.forcePlans.push_back(set.actuators == motionActuators
                                          ? analysis.motionPlan
                                          : decompose(mechanism, set.actuators, options.method));
        if (options.method == Method::global)
            structuralPlans.push_back(decompose(mechanism, set.actuators, Method::plan));
        const Plan& structure = options.method == Method::global ? structuralPlans.back() : analysis.forcePlans.back();
        analysis.conditioning.push_back(conditioning(mechanism, structure, set.actuators));
    }
    const std::vector<Plan>& groupPlans = options.method == Method::global ? structuralPlans : analysis.forcePlans;

    std::vector<Program> programs;
    std::vector<ProgramState> forceStates;
    programs.reserve(analysis.forcePlans.size());
    forceStates.reserve(analysis.forcePlans.size());
    for (const Plan& plan : analysis.forcePlans) {
        programs.push_back(compile(mechanism, plan));
        forceStates.emplace_back(programs.back());
    }
    // The columns of every rate matrix: the motion plan's drivers, in its order.
    const std::vector<ActuatorId>& drivers = analysis.motionPlan.actuators;
    const std::size_t dof = drivers.size();
    const auto scalesOf = [&](const std::vector<ActuatorId>& ids) {
        std::vector<double> scales;
        for (ActuatorId id : ids) scales.push_back(coordinateScale(mechanism, id));
        return scales;
    };
    const std::vector<double> motionScales = scalesOf(drivers);
    std::vector<std::vector<double>> setScales;
    for (const ActuatorSet& set : analysis.sets) setScales.push_back(scalesOf(set.actuators));
    // Velocity-only buffer for the unit-rate solves (the sweep's own Data stays untouched).
    Data rateBuffer(mechanism, analysis.motionPlan);
    std::vector<Eigen::MatrixXd> rateMatrices(analysis.sets.size());
    std::vector<double> motionEfforts(dof, 0.0);

    SweepOptions sweepOptions;
    sweepOptions.storeBodies = false;
    sweepOptions.onStep = [&](int k, const Data& data, const Outcome& outcome) {
        AnalysisStep step;
        // The prescribed coordinates, also at a failed step (data.x is where the state stayed).
        step.coordinates.resize(mechanism.motion().drivers.size());
        for (std::size_t d = 0; d < step.coordinates.size(); ++d)
            step.coordinates[d] = mechanism.motion().coordinate(d, k);
        step.kinematics = outcome;
        step.bodies = data.bodies;
        if (forces && outcome.ok()) {
            bool motionSolved = false;
            for (std::size_t s = 0; s < analysis.sets.size(); ++s) {
                const ActuatorSet& set = analysis.sets[s];
                const std::size_t n = set.actuators.size();
                ForceStep force;
                force.outcome = solveForces(programs[s], forceStates[s], data.bodies);
                const std::span<const double> efforts = forceStates[s].efforts();
                force.reactions.assign(forceStates[s].reactions().begin(), forceStates[s].reactions().end());
                // ∂x_set/∂x_motion from velocity solves at unit rate of each motion driver — the
                // distribution of virtual displacements (paper §2.1). The motion set's is I.
                Eigen::MatrixXd& rates = rateMatrices[s];
                Outcome rateOutcome = Outcome::success();
                if (set.actuators == drivers)
                    rates = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(dof));
                else
                    rateOutcome =
                        actuatorRateMatrix(mechanism, analysis.motionPlan, data, set.actuators, rateBuffer, rates);
                const bool square = n == dof;
                EffortConversion conversion;
                if (rateOutcome.ok()) {
                    for (Eigen::Index k = 0; k < rates.rows(); ++k)
                        for (Eigen::Index i = 0; i < rates.cols(); ++i) force.rates.push_back(rates(k, i));
                    if (dof == 1) force.rateRatios.assign(force.rates.begin(), force.rates.end());
                    if (square) {
                        // The motion's efforts when solved, else zeros: the dead-point measure
                        // does not depend on them.
                        const std::vector<double> zeros(dof, 0.0);
                        conversion = convertEfforts(motionSolved ? motionEfforts : zeros, rates, motionScales,
                                                    setScales[s], kDeadPointRatio);
                        force.rateConditioning = conversion.rateConditioning;
                    }
                }
                const bool dead = force.outcome.status == StepStatus::deadPoint ||
                                  (rateOutcome.ok() && square && !conversion.outcome.ok());
                if (dead && force.outcome.ok()) {
                    force.outcome = dof == 1 ? Outcome{StepStatus::deadPoint, set.name, "rates", "rate ratio",
                                                       force.rateRatios.empty() ? 0.0 : force.rateRatios[0]}
                                             : Outcome{StepStatus::deadPoint, set.name, "rates", "rate conditioning",
                                                       force.rateConditioning};
                }
                for (std::size_t k = 0; k < n; ++k)
                    force.efforts.push_back(force.outcome.ok() ? std::optional<double>(efforts[k]) : std::nullopt);
                const bool solved = force.outcome.ok();
                if (s == 0 && solved && set.actuators == drivers) {
                    motionEfforts.assign(efforts.begin(), efforts.end());
                    motionSolved = true;
                }
                force.convertedEfforts.assign(n, std::nullopt);
                if (motionSolved && solved && rateOutcome.ok() && square && conversion.outcome.ok())
                    force.convertedEfforts = conversion.efforts;
                // The cross-check of another set against the motion's (the motion set itself has none).
                if (motionSolved && solved && rateOutcome.ok() && square && set.actuators != drivers) {
                    // Virtual power per unit rate of each motion driver i: Σ_k τ_k·R_ki = τ_motion,i
                    // (made dimensionless by the coordinate unit s_i, so that one scale serves).
                    double worst = 0.0, scale = 1e-300;
                    for (std::size_t i = 0; i < dof; ++i) {
                        double power = 0.0;
                        for (std::size_t k = 0; k < n; ++k)
                            power += efforts[k] * rates(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i));
                        worst = std::max(worst, std::abs(power - motionEfforts[i]) * motionScales[i]);
                        scale = std::max(
                            {scale, std::abs(power) * motionScales[i], std::abs(motionEfforts[i]) * motionScales[i]});
                    }
                    force.virtualPowerResidual = worst / scale;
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
                // Pair rule (docs/theory.md): every acted body of both sets, in both plans.
                pair.predictedConditioning = pairConditioning(mechanism, groupPlans[a], groupPlans[b],
                                                              analysis.sets[a].actuators, analysis.sets[b].actuators);
                pair.maxDifference.assign(mechanism.joints().size(), 0.0);
                for (const AnalysisStep& step : analysis.steps) {
                    if (step.forces.empty() || !step.forces[a].outcome.ok() || !step.forces[b].outcome.ok()) continue;
                    ++pair.stepsCompared;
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
        for (std::size_t s = 0; s < analysis.sets.size(); ++s) findDeadPoints(analysis, s, motionScales, setScales[s]);
    }
    return analysis;
}

}  // namespace dyad
