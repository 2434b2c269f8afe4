// The paper's analysis (§2): one motion, the forces under every actuator, compared.
#include "dyad/dynamics/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "dyad/assur/constraints.hpp"
#include "dyad/assur/equations.hpp"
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
    // actuators, where the swap still drives the mechanism (checked by tryDecompose()).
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
            if (!tryDecompose(mechanism, swapped, Method::plan).ok()) continue;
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

namespace {

/// An actuator's driver row (the last of constraintRows for it alone): the rate of its
/// coordinate is J·q̇ of this row (driver rows: Φ = g(q) − x; force: e·v_P; torque: ω).
Row actuatorRow(const Mechanism& mechanism, ActuatorId id)
{
    return constraintRows(mechanism, std::span<const ActuatorId>(&id, 1)).back();
}

/// actuatorRate from the actuator's row, built once.
double rowRate(const Mechanism& mechanism, const Row& row, std::span<const BodyState> bodies)
{
    const RowTerms terms = evaluateRow(mechanism, row, bodies, 0.0);
    double rate = 0.0;
    for (int side = 0; side < 2; ++side) {
        const LinkId link = row.links[side];
        if (link == kGround) continue;
        const BodyState& b = bodies[link.index()];
        const auto& d = side == 0 ? terms.d0 : terms.d1;
        rate += d[0] * b.v.x() + d[1] * b.v.y() + d[2] * b.omega;
    }
    return rate;
}

/// actuatorRateMatrix with the `to` actuators' rows and the unit-rate vector given (sized
/// once for a sweep: nothing is allocated here).
Outcome rateMatrix(const Mechanism& mechanism, const Plan& motionPlan, const Data& state, std::span<const Row> to,
                   Data& buffer, std::vector<double>& unit, Eigen::MatrixXd& rates)
{
    const std::size_t dof = motionPlan.actuators.size();
    rates.resize(static_cast<Eigen::Index>(to.size()), static_cast<Eigen::Index>(dof));
    // Only what a velocity solve reads: the positions, the driver coordinates and the
    // factorizations of the numeric groups at these positions (same sizes: no allocation).
    std::copy(state.bodies.begin(), state.bodies.end(), buffer.bodies.begin());
    std::copy(state.x.begin(), state.x.end(), buffer.x.begin());
    for (std::size_t g = 0; g < motionPlan.groups.size(); ++g)
        if (motionPlan.groups[g].solver == SolverKind::numeric) buffer.groups[g].lu = state.groups[g].lu;
    for (std::size_t i = 0; i < dof; ++i) {
        std::fill(unit.begin(), unit.end(), 0.0);
        unit[i] = 1.0;
        const Outcome outcome = solveVelocities(mechanism, motionPlan, buffer, unit);
        if (!outcome.ok()) return outcome;
        for (std::size_t k = 0; k < to.size(); ++k)
            rates(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i)) =
                rowRate(mechanism, to[k], buffer.bodies);
    }
    return Outcome::success();
}

}  // namespace

Outcome actuatorRateMatrix(const Mechanism& mechanism, const Plan& motionPlan, const Data& state,
                           std::span<const ActuatorId> to, Data& buffer, Eigen::MatrixXd& rates)
{
    checkData(mechanism, motionPlan, state, "actuatorRateMatrix");
    checkData(mechanism, motionPlan, buffer, "actuatorRateMatrix");
    std::vector<Row> rows;
    for (ActuatorId id : to) rows.push_back(actuatorRow(mechanism, id));
    std::vector<double> unit(motionPlan.actuators.size(), 0.0);
    return rateMatrix(mechanism, motionPlan, state, rows, buffer, unit, rates);
}

namespace {

/// What the sweep needs per actuator set, built once before it: the compiled force
/// program and its state, the set actuators' rows and coordinate units, the rate matrix.
struct SetSolver {
    Program program;
    ProgramState state;
    std::vector<Row> rows;
    std::vector<double> scales;
    bool isMotion = false;  ///< the set is the motion's drivers (its rate matrix is I)
    Eigen::MatrixXd rates;  ///< ∂x_set/∂x_motion at the current step

    SetSolver(const Mechanism& mechanism, const Plan& plan, const ActuatorSet& set,
              const std::vector<ActuatorId>& drivers)
        : program(compile(mechanism, plan)), state(program), isMotion(set.actuators == drivers)
    {
        for (ActuatorId id : set.actuators) {
            rows.push_back(actuatorRow(mechanism, id));
            scales.push_back(coordinateScale(mechanism, id));
        }
        if (isMotion)
            rates = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(set.actuators.size()),
                                              static_cast<Eigen::Index>(drivers.size()));
    }
};

/// The sweep's state across steps: one SetSolver per set, the motion's efforts at this
/// step, the buffers of the unit-rate velocity solves.
struct Sweep {
    const Mechanism& mechanism;
    Analysis& analysis;
    std::vector<SetSolver> sets;
    std::vector<double> motionScales;
    Data rateBuffer;           ///< velocity-only copy for the unit-rate solves (the sweep's Data stays untouched)
    std::vector<double> unit;  ///< the unit rates of the motion drivers
    std::vector<double> motionEfforts, zeros;
    bool motionSolved = false;  ///< at this step: the motion set's forces solved (motionEfforts valid)

    Sweep(const Mechanism& m, Analysis& a)
        : mechanism(m),
          analysis(a),
          rateBuffer(m, a.motionPlan),
          unit(a.motionPlan.actuators.size(), 0.0),
          motionEfforts(a.motionPlan.actuators.size(), 0.0),
          zeros(a.motionPlan.actuators.size(), 0.0)
    {
        const std::vector<ActuatorId>& drivers = a.motionPlan.actuators;
        for (ActuatorId id : drivers) motionScales.push_back(coordinateScale(m, id));
        sets.reserve(a.sets.size());
        for (std::size_t s = 0; s < a.sets.size(); ++s) sets.emplace_back(m, a.forcePlans[s], a.sets[s], drivers);
    }
};

/// The virtual-power conversion of the motion's efforts to one set (convertEfforts): its
/// rate conditioning, whether it is regular, and the converted efforts.
struct Conversion {
    bool ok = false;
    double rateConditioning = 1.0;
    std::vector<std::optional<double>> efforts;
};

/// convertEfforts for one DOF without an SVD or an LU: R̂ = r·s_from/s_to, conditioning
/// |R̂|/max(1, |R̂|), τ_to = (τ_from·s_from/R̂)/s_to (the same operations on a 1×1 matrix).
Conversion convertScalar(double effort, double rate, double scaleFrom, double scaleTo)
{
    Conversion result;
    const double scaled = rate * scaleFrom / scaleTo;
    double measure = 0.0;
    if (std::isfinite(scaled)) {
        const double sigma = std::abs(scaled);
        measure = sigma / std::max(1.0, sigma);
    }
    result.rateConditioning = std::isfinite(measure) ? measure : 0.0;
    if (!(result.rateConditioning >= kDeadPointRatio)) return result;
    const double y = effort * scaleFrom / scaled;
    if (!std::isfinite(y)) return result;
    result.ok = true;
    result.efforts.assign(1, y / scaleTo);
    return result;
}

Conversion convertToSet(const Sweep& sweep, const SetSolver& solver)
{
    const std::vector<double>& from = sweep.motionSolved ? sweep.motionEfforts : sweep.zeros;
    if (solver.rates.size() == 1)
        return convertScalar(from[0], solver.rates(0, 0), sweep.motionScales[0], solver.scales[0]);
    EffortConversion conversion =
        convertEfforts(from, solver.rates, sweep.motionScales, solver.scales, kDeadPointRatio);
    return {conversion.outcome.ok(), conversion.rateConditioning, std::move(conversion.efforts)};
}

/// Virtual power per unit rate of each motion driver i: Σ_k τ_k·R_ki = τ_motion,i (made
/// dimensionless by the coordinate unit s_i, so that one scale serves): the largest
/// mismatch relative to the largest power term.
double virtualPowerResidual(const Sweep& sweep, const SetSolver& solver, std::span<const double> efforts)
{
    double worst = 0.0, scale = 1e-300;
    for (std::size_t i = 0; i < sweep.motionScales.size(); ++i) {
        double power = 0.0;
        for (std::size_t k = 0; k < efforts.size(); ++k)
            power += efforts[k] * solver.rates(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i));
        const double s = sweep.motionScales[i];
        worst = std::max(worst, std::abs(power - sweep.motionEfforts[i]) * s);
        scale = std::max({scale, std::abs(power) * s, std::abs(sweep.motionEfforts[i]) * s});
    }
    return worst / scale;
}

/// The forces under set s at this step (ForceStep), in the motion's state `data`.
ForceStep solveSet(Sweep& sweep, std::size_t s, const Data& data)
{
    const ActuatorSet& set = sweep.analysis.sets[s];
    SetSolver& solver = sweep.sets[s];
    const std::size_t n = set.actuators.size();
    const std::size_t dof = sweep.motionScales.size();
    ForceStep force;
    force.outcome = solveForces(solver.program, solver.state, data.bodies);
    const std::span<const double> efforts = solver.state.efforts();
    force.reactions.assign(solver.state.reactions().begin(), solver.state.reactions().end());
    // ∂x_set/∂x_motion from velocity solves at unit rate of each motion driver — the
    // distribution of virtual displacements (paper §2.1). The motion set's is I.
    const Outcome rateOutcome = solver.isMotion ? Outcome::success()
                                                : rateMatrix(sweep.mechanism, sweep.analysis.motionPlan, data,
                                                             solver.rows, sweep.rateBuffer, sweep.unit, solver.rates);
    const bool square = n == dof;
    Conversion conversion;
    if (rateOutcome.ok()) {
        force.rates.resize(n * dof);
        for (std::size_t k = 0; k < n; ++k)
            for (std::size_t i = 0; i < dof; ++i)
                force.rates[k * dof + i] = solver.rates(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i));
        if (dof == 1) force.rateRatios = force.rates;
        if (square) {
            conversion = convertToSet(sweep, solver);
            force.rateConditioning = conversion.rateConditioning;
        }
    }
    const bool dead = force.outcome.status == StepStatus::deadPoint || (rateOutcome.ok() && square && !conversion.ok);
    if (dead && force.outcome.ok())
        force.outcome =
            dof == 1 ? Outcome{StepStatus::deadPoint, set.name, "rates", "rate ratio",
                               force.rateRatios.empty() ? 0.0 : force.rateRatios[0]}
                     : Outcome{StepStatus::deadPoint, set.name, "rates", "rate conditioning", force.rateConditioning};
    const bool solved = force.outcome.ok();
    force.efforts.resize(n);
    for (std::size_t k = 0; k < n; ++k) force.efforts[k] = solved ? std::optional<double>(efforts[k]) : std::nullopt;
    if (s == 0 && solved && solver.isMotion) {
        std::copy(efforts.begin(), efforts.end(), sweep.motionEfforts.begin());
        sweep.motionSolved = true;
    }
    const bool compared = sweep.motionSolved && solved && rateOutcome.ok() && square;
    if (compared && conversion.ok)
        force.convertedEfforts = std::move(conversion.efforts);
    else
        force.convertedEfforts.assign(n, std::nullopt);
    // The cross-check of another set against the motion's (the motion set itself has none).
    if (compared && !solver.isMotion) force.virtualPowerResidual = virtualPowerResidual(sweep, solver, efforts);
    return force;
}

/// One step of the sweep: the prescribed coordinates (also at a failed step), the motion,
/// and the forces under every set.
void recordStep(Sweep& sweep, int k, const Data& data, const Outcome& outcome, bool forces)
{
    const Mechanism& mechanism = sweep.mechanism;
    AnalysisStep& step = sweep.analysis.steps.emplace_back();
    step.coordinates.resize(mechanism.motion().drivers.size());
    for (std::size_t d = 0; d < step.coordinates.size(); ++d) step.coordinates[d] = mechanism.motion().coordinate(d, k);
    step.kinematics = outcome;
    step.bodies = data.bodies;
    if (!forces || !outcome.ok()) return;
    sweep.motionSolved = false;
    step.forces.reserve(sweep.sets.size());
    for (std::size_t s = 0; s < sweep.sets.size(); ++s) step.forces.push_back(solveSet(sweep, s, data));
}

/// The largest reaction magnitude over the sweep's solved force steps.
double largestReaction(const Analysis& analysis, double length)
{
    double scale = 0.0;
    for (const AnalysisStep& step : analysis.steps)
        for (const ForceStep& f : step.forces)
            if (f.outcome.ok())
                for (const JointReaction& r : f.reactions) scale = std::max(scale, reactionMagnitude(r, length));
    return scale;
}

/// Sets a and b compared: the predicted conditioning and the measured differences.
PairComparison comparePair(const Mechanism& mechanism, const Analysis& analysis, const std::vector<Plan>& groupPlans,
                           std::size_t a, std::size_t b, double scale)
{
    const double length = mechanism.lengthScale();
    PairComparison pair;
    pair.first = a;
    pair.second = b;
    pair.scale = scale > 0.0 ? scale : 1.0;
    // Pair rule (docs/theory.md): every acted body of both sets, in both plans.
    pair.predictedConditioning = pairConditioning(mechanism, groupPlans[a], groupPlans[b], analysis.sets[a].actuators,
                                                  analysis.sets[b].actuators);
    pair.maxDifference.assign(mechanism.joints().size(), 0.0);
    for (const AnalysisStep& step : analysis.steps) {
        if (step.forces.empty() || !step.forces[a].outcome.ok() || !step.forces[b].outcome.ok()) continue;
        ++pair.stepsCompared;
        for (std::size_t j = 0; j < mechanism.joints().size(); ++j) {
            const JointReaction& ra = step.forces[a].reactions[j];
            const JointReaction& rb = step.forces[b].reactions[j];
            const double difference = (ra.force - rb.force).norm() + std::abs(ra.moment - rb.moment) / length;
            pair.maxDifference[j] = std::max(pair.maxDifference[j], difference);
        }
    }
    return pair;
}

std::vector<ActuatorId> motionActuators(const Mechanism& mechanism)
{
    std::vector<ActuatorId> actuators;
    for (const Driver& d : mechanism.motion().drivers) actuators.push_back(d.actuator);
    if (actuators.empty())
        throw ModelError(mechanism.motion().where, "motion", "no actuator prescribes the motion (`by:` is missing)");
    return actuators;
}

/// The force plans of every set and their conditioning. Conditioning is a property of
/// the mechanism and the actuators (paper §2.2), not of the solver: it is read off the
/// Assur decomposition whatever the method. The global method's plan has a single group
/// holding every body, which would make every joint conditioning, so its sets are
/// decomposed once more into Assur groups for that (returned; empty for other methods).
std::vector<Plan> decomposeSets(const Mechanism& mechanism, const std::vector<ActuatorId>& drivers, Method method,
                                Analysis& analysis)
{
    std::vector<Plan> structuralPlans;
    for (const ActuatorSet& set : analysis.sets) {
        analysis.forcePlans.push_back(set.actuators == drivers ? analysis.motionPlan
                                                               : decompose(mechanism, set.actuators, method));
        if (method == Method::global) structuralPlans.push_back(decompose(mechanism, set.actuators, Method::plan));
        const Plan& structure = method == Method::global ? structuralPlans.back() : analysis.forcePlans.back();
        analysis.conditioning.push_back(conditioning(mechanism, structure, set.actuators));
    }
    return structuralPlans;
}

}  // namespace

Analysis analyze(const Mechanism& mechanism, const AnalysisOptions& options)
{
    Analysis analysis;
    const std::vector<ActuatorId> drivers = motionActuators(mechanism);
    analysis.motionPlan = decompose(mechanism, drivers, options.method);
    const bool forces = mechanism.analysis() != AnalysisMode::kinematic;
    analysis.sets = actuatorSets(mechanism, drivers, options);
    const std::vector<Plan> structuralPlans = decomposeSets(mechanism, drivers, options.method, analysis);
    const std::vector<Plan>& groupPlans = options.method == Method::global ? structuralPlans : analysis.forcePlans;

    Sweep sweep(mechanism, analysis);
    analysis.steps.reserve(static_cast<std::size_t>(std::max(mechanism.motion().steps, 0)));
    SweepOptions sweepOptions;
    sweepOptions.storeBodies = false;
    sweepOptions.storeSteps = false;  // recorded by onStep
    sweepOptions.onStep = [&](int k, const Data& data, const Outcome& outcome) {
        recordStep(sweep, k, data, outcome, forces);
        if (options.onProgress)
            options.onProgress(analysis.steps.size(), static_cast<std::size_t>(mechanism.motion().steps));
    };
    (void)dyad::sweep(mechanism, analysis.motionPlan, sweepOptions);
    if (!forces) return analysis;

    // Pairwise comparison of reactions against the prediction, then the dead points.
    const double scale = largestReaction(analysis, mechanism.lengthScale());
    for (std::size_t a = 0; a < analysis.sets.size(); ++a)
        for (std::size_t b = a + 1; b < analysis.sets.size(); ++b)
            analysis.pairs.push_back(comparePair(mechanism, analysis, groupPlans, a, b, scale));
    for (std::size_t s = 0; s < analysis.sets.size(); ++s)
        findDeadPoints(analysis, s, sweep.motionScales, sweep.sets[s].scales);
    return analysis;
}

}  // namespace dyad
