// Forward execution of a plan (docs/numerics.md): the Jacobian
// ordered by group is block lower-triangular, so each group solves its own square block
// J_kk with the earlier groups' bodies known. Numeric groups: damped Newton on the
// group's rows; velocities J_kk q̇_k = ẋ − Σ_known J q̇ and accelerations
// J_kk q̈_k = ẍ − c − Σ_known J q̈ reuse the LU of J_kk at the converged positions.
//
// Every numeric solve works on the scaled block Js = D_r J D_c: angle-type rows are
// multiplied by the length scale L and phi columns divided by it, so that all entries are
// lengths/lengths and rcond is a meaningful singularity measure.
#include "dyad/assur/kinematics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/linear_algebra.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/log.hpp"

namespace dyad {

namespace {

constexpr int kMaxIterations = 30;
constexpr int kLineSearchHalvings = 12;

/// The scale used for absolute residual tolerances: the mechanism's extent or its
/// distance from the origin, whichever is larger (round-off grows with coordinates).
double positionScale(const Mechanism& mechanism)
{
    double scale = mechanism.lengthScale();
    for (const Point& p : mechanism.points()) scale = std::max(scale, p.position.cwiseAbs().maxCoeff());
    return scale;
}

bool allFinite(const Eigen::VectorXd& v) { return v.allFinite(); }

Outcome failure(StepStatus status, const Mechanism& mechanism, const Group& group, const char* stage,
                std::string_view measureName, double measure)
{
    return Outcome{status, group.label(mechanism), stage, measureName, measure};
}

void checkDrivers(const Plan& plan, std::span<const double> values, const char* what)
{
    if (values.size() != plan.actuators.size())
        throw std::invalid_argument(fmt::format("{}: {} driver values given for a plan with {} actuators", what,
                                                values.size(), plan.actuators.size()));
    for (std::size_t k = 0; k < values.size(); ++k)
        if (!std::isfinite(values[k]))
            throw std::invalid_argument(fmt::format("{}: driver value {} is not finite", what, k));
}

void checkGroup(const Mechanism& mechanism, const Group& group)
{
    if (group.rows.size() != 3 * group.links.size())
        throw std::invalid_argument(fmt::format("group {} has {} rows for {} unknowns", group.label(mechanism),
                                                group.rows.size(), 3 * group.links.size()));
}

/// Saves the group's coordinates (x, y, phi per body) into `q`.
void saveCoordinates(const Group& group, std::span<const BodyState> bodies, Eigen::VectorXd& q)
{
    for (std::size_t k = 0; k < group.links.size(); ++k) {
        const BodyState& b = bodies[group.links[k].index()];
        q.segment<3>(static_cast<Eigen::Index>(3 * k)) << b.r.x(), b.r.y(), b.phi;
    }
}

/// Sets the group's coordinates to base + lambda·step.
void setCoordinates(const Group& group, std::span<BodyState> bodies, const Eigen::VectorXd& base,
                    const Eigen::VectorXd& step, double lambda)
{
    for (std::size_t k = 0; k < group.links.size(); ++k) {
        BodyState& b = bodies[group.links[k].index()];
        const auto i = static_cast<Eigen::Index>(3 * k);
        b.r = Vec2(base[i] + lambda * step[i], base[i + 1] + lambda * step[i + 1]);
        b.setAngle(base[i + 2] + lambda * step[i + 2]);
    }
}

/// Levenberg–Marquardt step on the scaled system, for when the Newton direction fails
/// (numerically singular J): y = −(JsᵀJs + μ I)⁻¹ Jsᵀ Fs.
Eigen::VectorXd levenbergMarquardtStep(const Eigen::MatrixXd& scaledJacobian, const Eigen::VectorXd& scaledResidual,
                                       double mu)
{
    const Eigen::MatrixXd normal = scaledJacobian.transpose() * scaledJacobian +
                                   mu * Eigen::MatrixXd::Identity(scaledJacobian.cols(), scaledJacobian.cols());
    return -normal.ldlt().solve(scaledJacobian.transpose() * scaledResidual);
}

/// Scaled size of an (unscaled) coordinate step: phi entries count × L.
double stepSize(const Eigen::VectorXd& step, double length)
{
    double sum = 0.0;
    for (Eigen::Index i = 0; i < step.size(); ++i) {
        const double v = (i % 3 == 2) ? step[i] * length : step[i];
        sum += v * v;
    }
    return std::sqrt(sum);
}

/// Damped Newton on the group's rows. Converged when ‖Φ‖ ≤ 1e-13·scale and the next
/// Newton step is negligible or no longer shrinking (at a singular root Newton only
/// converges linearly; iterating on brings the state within ~sqrt(eps) of the
/// singularity, so that the rcond test below recognises an exact toggle).
Outcome solveNumericPositions(const Mechanism& mechanism, const Plan& plan, std::size_t g, std::span<BodyState> bodies,
                              GroupWorkspace& w, std::span<const double> x, double scale, const SolveOptions& options)
{
    const Group& group = plan.groups[g];
    const double length = mechanism.lengthScale();
    const double floor = 1e-13 * scale;  // the default rule's tolerance
    const bool custom = options.tolerance > 0.0 && options.tolerance * scale > floor;
    const double tolerance = custom ? options.tolerance * scale : floor;
    Eigen::VectorXd& base = w.rhs;  // the rhs buffer holds the Newton base point during the position solve

    assembleGroup(mechanism, plan, group, bodies, x, w, true);
    double residualNorm = w.residual.norm();
    double minResidual = residualNorm;
    double previousStep = std::numeric_limits<double>::infinity();
    double residualFiveAgo = residualNorm;
    std::array<double, 4> recent{};  // minResidual of the last four iterations (stall test)
    for (int iteration = 0;; ++iteration) {
        if (!std::isfinite(residualNorm))
            return failure(StepStatus::noConvergence, mechanism, group, "position", kNewtonResidual, minResidual);
        w.lu.compute(w.jacobian);
        solveWith(w.lu, w.residual, w.step,
                  w.scratch);  // linear_algebra.hpp: no allocation (lu.solve in place allocates)
        w.step = -w.step;
        const bool finiteStep = allFinite(w.step);
        if (finiteStep) unscaleColumns(w.step, length);
        const double size = finiteStep ? stepSize(w.step, length) : std::numeric_limits<double>::infinity();
        if (custom && residualNorm <= tolerance) break;  // SolveOptions::tolerance: stop at once
        if (residualNorm <= floor &&
            (!finiteStep || size <= 1e-10 * scale || size >= 0.9 * previousStep || iteration == kMaxIterations))
            break;
        if (iteration == kMaxIterations) {
            // Stalled well above zero: the equations have no real solution nearby.
            const bool stalled = minResidual >= 0.5 * residualFiveAgo;
            return failure(stalled ? StepStatus::cannotAssemble : StepStatus::noConvergence, mechanism, group,
                           "position", kNewtonResidual, minResidual);
        }
        if (iteration == kMaxIterations - 5) residualFiveAgo = minResidual;
        // Stalled far from zero for four iterations (less than halving): no solution nearby.
        if (iteration >= 8 && minResidual > 1e3 * tolerance && minResidual > 0.5 * recent[iteration % 4])
            return failure(StepStatus::cannotAssemble, mechanism, group, "position", kNewtonResidual, minResidual);
        recent[static_cast<std::size_t>(iteration % 4)] = minResidual;
        previousStep = size;

        saveCoordinates(group, bodies, base);
        bool accepted = false;
        if (finiteStep) {
            double lambda = 1.0;
            for (int h = 0; h <= kLineSearchHalvings && !accepted; ++h, lambda *= 0.5) {
                setCoordinates(group, bodies, base, w.step, lambda);
                assembleGroup(mechanism, plan, group, bodies, x, w, false);
                const double trial = w.residual.norm();
                if (std::isfinite(trial) && (trial <= (1.0 - 1e-4 * lambda) * residualNorm || trial <= tolerance)) {
                    residualNorm = trial;
                    accepted = true;
                }
            }
        }
        if (!accepted) {
            // Newton direction useless (numerically singular Jacobian): Levenberg–Marquardt.
            setCoordinates(group, bodies, base, w.step, 0.0);
            assembleGroup(mechanism, plan, group, bodies, x, w, true);
            const Eigen::MatrixXd jacobian = w.jacobian;
            const Eigen::VectorXd residual = w.residual;
            double mu = 1e-8 * std::max(1.0, jacobian.squaredNorm());
            for (int attempt = 0; attempt < 12 && !accepted; ++attempt, mu *= 10.0) {
                w.step = levenbergMarquardtStep(jacobian, residual, mu);
                if (!allFinite(w.step)) continue;
                unscaleColumns(w.step, length);
                setCoordinates(group, bodies, base, w.step, 1.0);
                assembleGroup(mechanism, plan, group, bodies, x, w, false);
                const double trial = w.residual.norm();
                if (std::isfinite(trial) && trial < residualNorm) {
                    residualNorm = trial;
                    accepted = true;
                }
            }
            if (!accepted) {
                setCoordinates(group, bodies, base, w.step, 0.0);
                assembleGroup(mechanism, plan, group, bodies, x, w, true);
                residualNorm = w.residual.norm();
                if (residualNorm <= 1e-10 * scale) {  // stalled at the round-off floor: accept
                    w.lu.compute(w.jacobian);
                    break;
                }
                return failure(StepStatus::cannotAssemble, mechanism, group, "position", kNewtonResidual,
                               std::min(minResidual, residualNorm));
            }
        }
        minResidual = std::min(minResidual, residualNorm);
        assembleGroup(mechanism, plan, group, bodies, x, w, true);
    }

    const double rcond =
        reciprocalCondition(w.lu, w.jacobian, w.scratch);  // linear_algebra.hpp: lu.rcond() without allocating
    if (!(rcond >= kSingularRcond)) return failure(StepStatus::singular, mechanism, group, "position", "rcond", rcond);
    return Outcome::success();
}

/// Right-hand side of the velocity (order 1) or acceleration (order 2) system of a
/// numeric group, in scaled rows, into w.rhs.
void kinematicRhs(const Mechanism& mechanism, const Plan& plan, const Group& group, std::span<const BodyState> bodies,
                  std::span<const double> rates, int order, GroupWorkspace& w)
{
    const double length = mechanism.lengthScale();
    for (std::size_t i = 0; i < group.rows.size(); ++i) {
        const Row& row = plan.rows[group.rows[i]];
        const int driver = driverIndex(plan, row);
        const double x = 0.0;  // the residual is not needed
        const RowTerms terms = evaluateRow(mechanism, row, bodies, x);
        double value = driver >= 0 ? rates[static_cast<std::size_t>(driver)] : 0.0;
        if (order == 2) value -= terms.quadratic;
        for (int side = 0; side < 2; ++side) {
            const LinkId link = row.links[side];
            if (link == kGround || columnInGroup(group, link) >= 0) continue;
            const BodyState& b = bodies[link.index()];
            const auto& d = side == 0 ? terms.d0 : terms.d1;
            if (order == 1)
                value -= d[0] * b.v.x() + d[1] * b.v.y() + d[2] * b.omega;
            else
                value -= d[0] * b.a.x() + d[1] * b.a.y() + d[2] * b.alpha;
        }
        w.rhs[static_cast<Eigen::Index>(i)] = value * rowScale(row, length);
    }
}

Outcome solveNumericRates(const Mechanism& mechanism, const Plan& plan, std::size_t g, std::span<BodyState> bodies,
                          GroupWorkspace& w, std::span<const double> rates, int order)
{
    const Group& group = plan.groups[g];
    const char* stage = order == 1 ? "velocity" : "acceleration";
    const double rcond =
        reciprocalCondition(w.lu, w.jacobian, w.scratch);  // linear_algebra.hpp: lu.rcond() without allocating
    if (!(rcond >= kSingularRcond)) return failure(StepStatus::singular, mechanism, group, stage, "rcond", rcond);
    kinematicRhs(mechanism, plan, group, bodies, rates, order, w);
    w.step = w.lu.solve(w.rhs);
    if (!allFinite(w.step)) return failure(StepStatus::singular, mechanism, group, stage, "rcond", rcond);
    unscaleColumns(w.step, mechanism.lengthScale());
    for (std::size_t k = 0; k < group.links.size(); ++k) {
        BodyState& b = bodies[group.links[k].index()];
        const auto i = static_cast<Eigen::Index>(3 * k);
        if (order == 1) {
            b.v = Vec2(w.step[i], w.step[i + 1]);
            b.omega = w.step[i + 2];
        }
        else {
            b.a = Vec2(w.step[i], w.step[i + 1]);
            b.alpha = w.step[i + 2];
        }
    }
    return Outcome::success();
}

using Stage = KinematicStage;

constexpr std::size_t index(Stage stage) { return static_cast<std::size_t>(stage); }

/// The numeric solve of one stage of group g.
Outcome solveNumericStage(const Mechanism& mechanism, const Plan& plan, std::size_t g, std::span<BodyState> bodies,
                          GroupWorkspace& w, std::span<const double> values, Stage stage, double& scale,
                          const SolveOptions& options)
{
    switch (stage) {
    case Stage::position:
        if (scale < 0.0) scale = positionScale(mechanism);  // computed once per call (it loops over every point)
        return solveNumericPositions(mechanism, plan, g, bodies, w, values, scale, options);
    case Stage::velocity: return solveNumericRates(mechanism, plan, g, bodies, w, values, 1);
    case Stage::acceleration: return solveNumericRates(mechanism, plan, g, bodies, w, values, 2);
    }
    return Outcome::success();
}

/// A closed-form group of a plan without cached layouts (built by hand): each stage derives
/// the layout again. Kept out of line, off the hot path.
[[gnu::noinline]] Outcome solveUncachedStages(const Mechanism& mechanism, const Plan& plan, const Group& group,
                                              std::span<BodyState> bodies,
                                              const std::array<std::span<const double>, 3>& values, Stage first,
                                              Stage last, Stage& failedStage)
{
    for (std::size_t k = index(first); k <= index(last); ++k) {
        failedStage = static_cast<Stage>(k);
        const std::span<const double> v = values[k];
        Outcome outcome = failedStage == Stage::position ? solveClosedFormPositions(mechanism, plan, group, bodies, v)
                          : failedStage == Stage::velocity
                              ? solveClosedFormVelocities(mechanism, plan, group, bodies, v)
                              : solveClosedFormAccelerations(mechanism, plan, group, bodies, v);
        if (!outcome.ok()) return outcome;
    }
    return Outcome::success();
}

/// Stages `first` … `last` of every group, group by group (a fused pass: each group's
/// later stages need only its own positions and the earlier groups' states). On a failure
/// the result equals that of solving the stages one after the other over all groups: the
/// first stage to fail is reported (a position failure before any rate failure), every
/// earlier stage is completed for all groups, and the driver values are stored only for
/// the stages that succeeded everywhere.
Outcome solveStages(const Mechanism& mechanism, const Plan& plan, Data& data,
                    const std::array<std::span<const double>, 3>& values, Stage first, Stage last, const char* caller,
                    const SolveOptions& options = {})
{
    static constexpr const char* kNames[] = {"solvePositions", "solveVelocities", "solveAccelerations"};
    checkData(mechanism, plan, data, caller);
    for (std::size_t k = index(first); k <= index(last); ++k) checkDrivers(plan, values[k], kNames[k]);
    double scale = -1.0;
    Outcome failure;
    std::size_t failedAt = index(last) + 1;  // the first stage that failed in some group
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        if (failedAt <= index(first)) break;  // nothing left to solve in the later groups
        const Stage upTo = static_cast<Stage>(failedAt - 1);
        Stage failedStage = first;
        Outcome outcome = solveGroupKinematics(mechanism, plan, g, data.bodies, data.groups[g], values, first, upTo,
                                               data.x, scale, options, failedStage);
        if (!outcome.ok()) {
            failedAt = index(failedStage);
            failure = std::move(outcome);
        }
    }
    std::vector<double>* stored[] = {&data.x, &data.xd, &data.xdd};
    for (std::size_t k = index(first); k < failedAt; ++k) stored[k]->assign(values[k].begin(), values[k].end());
    return failure;
}

Outcome solveStage(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> values,
                   Stage stage, const SolveOptions& options = {})
{
    std::array<std::span<const double>, 3> all{};
    all[index(stage)] = values;
    static constexpr const char* kNames[] = {"solvePositions", "solveVelocities", "solveAccelerations"};
    return solveStages(mechanism, plan, data, all, stage, stage, kNames[index(stage)], options);
}

}  // namespace

Outcome solveGroupKinematics(const Mechanism& mechanism, const Plan& plan, std::size_t g, std::span<BodyState> bodies,
                             GroupWorkspace& workspace, const std::array<std::span<const double>, 3>& values,
                             KinematicStage first, KinematicStage last, std::span<const double> positionsSolvedFor,
                             double& scale, const SolveOptions& options, KinematicStage& failedStage)
{
    if (g >= plan.groups.size())
        throw std::invalid_argument(
            fmt::format("solveGroupKinematics: group {} of a plan with {} groups", g, plan.groups.size()));
    const Group& group = plan.groups[g];
    checkGroup(mechanism, group);
    const auto unknowns = static_cast<Eigen::Index>(group.rows.size());
    if (bodies.size() != mechanism.links().size() || workspace.jacobian.rows() != unknowns ||
        workspace.jacobian.cols() != unknowns)
        throw std::invalid_argument(fmt::format(
            "solveGroupKinematics: group {} ({}) has {} unknowns, its workspace is {}×{} ({} body states for {} links)",
            g, group.label(mechanism), unknowns, workspace.jacobian.rows(), workspace.jacobian.cols(), bodies.size(),
            mechanism.links().size()));
    Stage numericFrom = first;
    if (group.solver == SolverKind::closedForm) {
        // The cached layout is passed straight on (no lookup per group and stage).
        const bool cached = plan.closedForms.size() == plan.groups.size() && plan.closedForms[g];
        Outcome outcome = cached
                              ? solveClosedFormStages(mechanism, plan, group, *plan.closedForms[g], bodies, values,
                                                      first, last, failedStage)
                              : solveUncachedStages(mechanism, plan, group, bodies, values, first, last, failedStage);
        if (outcome.ok()) return outcome;
        if (outcome.status != StepStatus::noConvergence) return outcome;
        // A closed form that does not handle this group: solve it numerically instead.
        logger()->debug("closed form of {} unavailable ({}), solving it numerically", group.label(mechanism),
                        describe(outcome));
        numericFrom = failedStage;
        if (numericFrom != Stage::position) {
            // The numeric rates need the LU at the current positions.
            const std::span<const double> x = first == Stage::position ? values[0] : positionsSolvedFor;
            assembleGroup(mechanism, plan, group, bodies, x, workspace, true);
            workspace.lu.compute(workspace.jacobian);
        }
    }
    for (std::size_t k = index(numericFrom); k <= index(last); ++k) {
        failedStage = static_cast<Stage>(k);
        Outcome outcome =
            solveNumericStage(mechanism, plan, g, bodies, workspace, values[k], failedStage, scale, options);
        if (!outcome.ok()) return outcome;
    }
    return Outcome::success();
}

int driverIndex(const Plan& plan, const Row& row)
{
    if (!row.actuator) return -1;
    for (std::size_t k = 0; k < plan.actuators.size(); ++k)
        if (plan.actuators[k] == *row.actuator) return static_cast<int>(k);
    return -1;
}

int columnInGroup(const Group& group, LinkId link)
{
    for (std::size_t k = 0; k < group.links.size(); ++k)
        if (group.links[k] == link) return static_cast<int>(3 * k);
    return -1;
}

void assembleGroup(const Mechanism& mechanism, const Plan& plan, const Group& group, std::span<const BodyState> bodies,
                   std::span<const double> x, GroupWorkspace& w, bool jacobian)
{
    const double length = mechanism.lengthScale();
    if (jacobian) w.jacobian.setZero();
    for (std::size_t i = 0; i < group.rows.size(); ++i) {
        const Row& row = plan.rows[group.rows[i]];
        const int driver = driverIndex(plan, row);
        const double value =
            driver >= 0 && static_cast<std::size_t>(driver) < x.size() ? x[static_cast<std::size_t>(driver)] : 0.0;
        const RowTerms terms = evaluateRow(mechanism, row, bodies, value);
        const double rs = rowScale(row, length);
        const auto r = static_cast<Eigen::Index>(i);
        w.residual[r] = rs * terms.residual;
        if (!jacobian) continue;
        for (int side = 0; side < 2; ++side) {
            const LinkId link = row.links[side];
            if (link == kGround) continue;
            const int column = columnInGroup(group, link);
            if (column < 0) continue;
            const auto& d = side == 0 ? terms.d0 : terms.d1;
            w.jacobian(r, column) += rs * d[0];
            w.jacobian(r, column + 1) += rs * d[1];
            w.jacobian(r, column + 2) += rs * d[2] / length;
        }
    }
}

void unscaleColumns(Eigen::VectorXd& v, double length)
{
    for (Eigen::Index i = 2; i < v.size(); i += 3) v[i] /= length;
}

namespace {

void checkBodies(const Mechanism& mechanism, const Data& data, const char* function)
{
    if (data.bodies.size() != mechanism.links().size())
        throw std::invalid_argument(fmt::format("{}: the Data holds {} body states for {} links", function,
                                                data.bodies.size(), mechanism.links().size()));
}

}  // namespace

double actuatorCoordinate(const Mechanism& mechanism, ActuatorId id, const Data& data)
{
    checkBodies(mechanism, data, "actuatorCoordinate");
    const Actuator& actuator = mechanism.actuator(id);
    const auto& bodies = data.bodies;
    switch (actuator.type) {
    case ActuatorType::angle: {
        const Joint& joint = mechanism.joint(actuator.joint);
        return drawnCoordinate(mechanism, id) + bodies[joint.links[1].index()].phi - bodies[joint.links[0].index()].phi;
    }
    case ActuatorType::orientation: return mechanism.link(actuator.link).theta0 + bodies[actuator.link.index()].phi;
    case ActuatorType::distance: {
        const Vec2 p0 =
            bodies[actuator.links[0].index()].position(mechanism.local(actuator.links[0], actuator.points[0]));
        const Vec2 p1 =
            bodies[actuator.links[1].index()].position(mechanism.local(actuator.links[1], actuator.points[1]));
        return (p1 - p0).norm();
    }
    case ActuatorType::slide: {
        const Joint& joint = mechanism.joint(actuator.joint);
        const BodyState& a = bodies[joint.links[0].index()];
        const BodyState& b = bodies[joint.links[1].index()];
        const Vec2 q = a.position(mechanism.local(joint.links[0], joint.at));
        const Vec2 p = b.position(mechanism.local(joint.links[1], joint.at));
        return a.turn(joint.axis).dot(p - q);
    }
    case ActuatorType::force:
    case ActuatorType::torque: break;
    }
    throw std::invalid_argument(
        fmt::format("actuator '{}' is a {} actuator and has no coordinate", actuator.name, toString(actuator.type)));
}

double actuatorRate(const Mechanism& mechanism, ActuatorId id, const Data& data)
{
    checkBodies(mechanism, data, "actuatorRate");
    // The rate of a coordinate is J·q̇ of its row (driver rows: Φ = g(q) − x; force: e·v_P;
    // torque: ω), with the row's geometry from evaluateRow.
    const std::vector<Row> rows = constraintRows(mechanism, std::span<const ActuatorId>(&id, 1));
    const Row& row = rows.back();
    const RowTerms terms = evaluateRow(mechanism, row, data.bodies, 0.0);
    double rate = 0.0;
    for (int side = 0; side < 2; ++side) {
        const LinkId link = row.links[side];
        if (link == kGround) continue;
        const BodyState& b = data.bodies[link.index()];
        const auto& d = side == 0 ? terms.d0 : terms.d1;
        rate += d[0] * b.v.x() + d[1] * b.v.y() + d[2] * b.omega;
    }
    return rate;
}

Outcome solvePositions(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x)
{
    return solveStage(mechanism, plan, data, x, Stage::position);
}

Outcome solvePositions(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x,
                       const SolveOptions& options)
{
    return solveStage(mechanism, plan, data, x, Stage::position, options);
}

Outcome solveVelocities(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> xd)
{
    return solveStage(mechanism, plan, data, xd, Stage::velocity);
}

Outcome solveAccelerations(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> xdd)
{
    return solveStage(mechanism, plan, data, xdd, Stage::acceleration);
}

Outcome solveRates(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> xd,
                   std::span<const double> xdd)
{
    return solveStages(mechanism, plan, data, {std::span<const double>{}, xd, xdd}, Stage::velocity,
                       Stage::acceleration, "solveRates");
}

Outcome solveKinematics(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x,
                        std::span<const double> xd, std::span<const double> xdd)
{
    return solveStages(mechanism, plan, data, {x, xd, xdd}, Stage::position, Stage::acceleration, "solveKinematics");
}

Outcome solveKinematics(const Mechanism& mechanism, const Plan& plan, Data& data, std::span<const double> x,
                        std::span<const double> xd, std::span<const double> xdd, const SolveOptions& options)
{
    return solveStages(mechanism, plan, data, {x, xd, xdd}, Stage::position, Stage::acceleration, "solveKinematics",
                       options);
}

}  // namespace dyad
