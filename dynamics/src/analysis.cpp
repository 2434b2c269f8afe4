// The paper's analysis (§2): one motion, the forces under every actuator, compared.
#include "dyad/dynamics/analysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <mutex>
#include <stdexcept>

#include "dyad/assur/constraints.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/log.hpp"
#include "dyad/dynamics/program.hpp"

#ifdef DYAD_HAS_TBB
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>
#endif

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
/// once for a sweep: nothing is allocated here), in the state of positions `bodies` and
/// driver coordinates `x`; `factorized` holds the factorizations of the plan's numeric
/// groups at these positions (nullptr: the plan has none). `solvedFor`: the driver rates
/// that the velocities in `bodies` were solved for (empty: they were not); with one driver
/// and a finite non-zero rate ẋ the rows' rates are those of `bodies` divided by ẋ
/// (velocities are linear in ẋ), without a velocity solve.
Outcome rateMatrix(const Mechanism& mechanism, const Plan& motionPlan, std::span<const BodyState> bodies,
                   std::span<const double> x, const Data* factorized, std::span<const Row> to, Data& buffer,
                   std::vector<double>& unit, Eigen::MatrixXd& rates, std::span<const double> solvedFor = {})
{
    const std::size_t dof = motionPlan.actuators.size();
    rates.resize(static_cast<Eigen::Index>(to.size()), static_cast<Eigen::Index>(dof));
    if (dof == 1 && solvedFor.size() == 1 && std::isfinite(solvedFor[0]) && std::isfinite(1.0 / solvedFor[0])) {
        for (std::size_t k = 0; k < to.size(); ++k)
            rates(static_cast<Eigen::Index>(k), 0) = rowRate(mechanism, to[k], bodies) / solvedFor[0];
        return Outcome::success();
    }
    unit.resize(dof);
    // Only what a velocity solve reads: the positions, the driver coordinates and the
    // factorizations of the numeric groups at these positions (same sizes: no allocation).
    std::copy(bodies.begin(), bodies.end(), buffer.bodies.begin());
    std::copy(x.begin(), x.end(), buffer.x.begin());
    if (factorized)
        for (std::size_t g = 0; g < motionPlan.groups.size(); ++g)
            if (motionPlan.groups[g].solver == SolverKind::numeric) buffer.groups[g].lu = factorized->groups[g].lu;
    // A row reads the states of its own two links only, and a group's velocities need the
    // earlier groups' only (plan order): the groups up to the last one holding a link of
    // the rows are solved.
    std::size_t solved = 0;
    for (const Row& row : to)
        for (const LinkId link : row.links)
            for (std::size_t g = solved; link != kGround && g < motionPlan.groups.size(); ++g) {
                const std::vector<LinkId>& links = motionPlan.groups[g].links;
                if (std::find(links.begin(), links.end(), link) != links.end()) solved = g + 1;
            }
    const std::array<std::span<const double>, 3> values{std::span<const double>{}, unit, std::span<const double>{}};
    constexpr KinematicStage velocity = KinematicStage::velocity;
    for (std::size_t i = 0; i < dof; ++i) {
        std::fill(unit.begin(), unit.end(), 0.0);
        unit[i] = 1.0;
        // solveVelocities group by group (the groups up to `solved`), without its checks of
        // the Data and the rates: the buffer is the plan's, the unit rates are finite.
        double scale = -1.0;
        for (std::size_t g = 0; g < solved; ++g) {
            KinematicStage failed = velocity;
            Outcome outcome = solveGroupKinematics(mechanism, motionPlan, g, buffer.bodies, buffer.groups[g], values,
                                                   velocity, velocity, buffer.x, scale, SolveOptions{}, failed);
            if (!outcome.ok()) return outcome;
        }
        std::copy(unit.begin(), unit.end(), buffer.xd.begin());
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
    return rateMatrix(mechanism, motionPlan, state.bodies, state.x, &state, rows, buffer, unit, rates);
}

namespace {

/// What the force pass needs per actuator set, built once before the sweep and shared
/// read-only by every thread: the compiled force program, the set actuators' rows and
/// coordinate units.
struct SetSolver {
    Program program;
    std::vector<Row> rows;
    std::vector<double> scales;
    bool isMotion = false;  ///< the set is the motion's drivers (its rate matrix is I)

    SetSolver(const Mechanism& mechanism, const Plan& plan, const ActuatorSet& set,
              const std::vector<ActuatorId>& drivers)
        : program(compile(mechanism, plan)), isMotion(set.actuators == drivers)
    {
        for (ActuatorId id : set.actuators) {
            rows.push_back(actuatorRow(mechanism, id));
            scales.push_back(coordinateScale(mechanism, id));
        }
    }
};

/// Steps per task of the force pass: one task solves the forces of a block of steps under
/// every set and measures the block's pair differences (a block of the record).
constexpr std::size_t kForceBlock = StepRecord::kBlockSteps;

/// A value's extremes over a run of steps. A NaN is kept (min and max both NaN) once met:
/// merging the runs of consecutive blocks in order gives the extremes of the whole run,
/// whatever the blocks (the first value reaching the minimum or maximum is the one kept).
struct Extremes {
    double min = 0.0, max = 0.0;
    bool any = false;

    void add(double v)
    {
        if (!any || std::isnan(v)) {
            if (!any || !std::isnan(min)) min = max = v;
            any = true;
            return;
        }
        if (std::isnan(min)) return;
        if (v < min) min = v;
        if (v > max) max = v;
    }
    void merge(const Extremes& other)
    {
        if (!other.any) return;
        if (!any) {
            *this = other;
            return;
        }
        if (std::isnan(min)) return;
        if (std::isnan(other.min)) {
            *this = other;
            return;
        }
        if (other.min < min) min = other.min;
        if (other.max > max) max = other.max;
    }
};

/// What the dead-point search reads of one set at one step (findDeadPoints).
struct RateTrace {
    bool solved = false;         ///< the step's kinematics solved (its forces were solved)
    bool dead = false;           ///< the forces' status is deadPoint
    double deadMeasure = 0.0;    ///< the rate ratio (1 DOF, rates solved) or the rate conditioning
    std::optional<double> sign;  ///< rateSignMeasure
};

/// Without the steps kept, the bodies of the blocks of steps whose forces are not solved
/// yet: a buffer per block in flight, taken by the sweep's thread when the block begins and
/// given back by the task that solved it, for the next block (no memory per step kept).
class BodyBuffers {
public:
    /// A buffer for the next block (on the sweep's thread), empty with room for `size` bodies.
    std::vector<BodyState>* take(std::size_t size)
    {
        std::vector<BodyState>* buffer = nullptr;
        {
            const std::lock_guard<std::mutex> lock(mutex_);
            if (!free_.empty()) {
                buffer = free_.back();
                free_.pop_back();
            }
        }
        if (buffer == nullptr) buffer = &buffers_.emplace_back();  // only the sweep's thread adds buffers
        buffer->clear();
        buffer->reserve(size);
        return buffer;
    }
    /// A block's buffer given back once its forces are solved (on any thread).
    void giveBack(std::vector<BodyState>* buffer)
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        free_.push_back(buffer);
    }

private:
    std::deque<std::vector<BodyState>> buffers_;  ///< stable addresses as it grows
    std::mutex mutex_;
    std::vector<std::vector<BodyState>*> free_;
};

/// The sweep's shared part: the sets' solvers, the motion drivers' units, and the buffers
/// of the unit-rate velocity solves, which read the sweep's Data and so run on the
/// sweep's thread. With the steps kept the motion of every step is appended to the record
/// (Analysis::steps) and the force pass reads it there; without, the force pass reads a
/// block's bodies from its buffer (BodyBuffers), reused once the block is solved.
struct Sweep {
    const Mechanism& mechanism;
    Analysis& analysis;
    std::vector<SetSolver> sets;
    std::vector<double> motionScales;
    StepRecord::Shape shape;   ///< what a step holds per set (the record's shape)
    Data rateBuffer;           ///< velocity-only copy for the unit-rate solves (the sweep's Data stays untouched)
    std::vector<double> unit;  ///< the unit rates of the motion drivers
    Eigen::MatrixXd rates;     ///< the rate matrix of the unit-rate solves, before it is recorded
    std::vector<double> zeros;
    std::vector<double> coordinates;                         ///< the current step's prescribed coordinates
    std::vector<std::pair<std::size_t, std::size_t>> pairs;  ///< the compared pairs of sets, in Analysis::pairs order
    /// No group of the motion plan is numeric: a velocity solve needs the positions and the
    /// driver coordinates only, so the rate matrices are solved with the forces, from the
    /// recorded bodies and `driverValues` (by step, dof values each).
    bool ratesWithForces = false;
    std::vector<double> driverValues;
    bool keepSteps = true;
    std::size_t steps = 0;
    BodyBuffers bodyBuffers;                           ///< without the steps kept
    std::vector<std::vector<BodyState>*> blockBodies;  ///< without the steps kept: by block, its buffer
    std::vector<char> solved;                          ///< by step: the kinematics solved
    /// With the rates solved on the sweep's thread: by step, the rates of every set
    /// (Shape::rateAt) and whether each set's were solved (by step, then set).
    std::vector<double> recordedRates;
    std::vector<unsigned char> ratesSolved;
    std::vector<RateTrace> traces;  ///< by step, then set

    Sweep(const Mechanism& m, Analysis& a, bool keep, std::size_t stepCount, bool forces)
        : mechanism(m),
          analysis(a),
          rateBuffer(m, a.motionPlan),
          unit(a.motionPlan.actuators.size(), 0.0),
          zeros(a.motionPlan.actuators.size(), 0.0),
          coordinates(m.motion().drivers.size(), 0.0),
          keepSteps(keep),
          steps(stepCount)
    {
        const std::vector<ActuatorId>& drivers = a.motionPlan.actuators;
        for (ActuatorId id : drivers) motionScales.push_back(coordinateScale(m, id));
        sets.reserve(a.sets.size());
        for (std::size_t s = 0; s < a.sets.size(); ++s) sets.emplace_back(m, a.forcePlans[s], a.sets[s], drivers);
        for (std::size_t first = 0; first < a.sets.size(); ++first)
            for (std::size_t second = first + 1; second < a.sets.size(); ++second) pairs.emplace_back(first, second);
        ratesWithForces = std::none_of(a.motionPlan.groups.begin(), a.motionPlan.groups.end(),
                                       [](const Group& g) { return g.solver == SolverKind::numeric; });
        std::vector<std::size_t> actuators;
        for (const SetSolver& solver : sets) actuators.push_back(solver.rows.size());
        shape = StepRecord::Shape(m.motion().drivers.size(), rateBuffer.bodies.size(), m.joints().size(),
                                  forces ? std::move(actuators) : std::vector<std::size_t>{});
        if (keep) a.steps = StepRecord(shape, steps, forces);
        solved.assign(steps, 0);
        if (!forces) return;
        if (!keep) blockBodies.assign((steps + StepRecord::kBlockSteps - 1) / StepRecord::kBlockSteps, nullptr);
        traces.resize(steps * sets.size());
        if (ratesWithForces) {
            driverValues.assign(steps * drivers.size(), 0.0);
            return;
        }
        recordedRates.assign(steps * shape.rateWidth, 0.0);
        ratesSolved.assign(steps * sets.size(), 0);
    }
};

/// One thread's workspace of the force pass: per set a program state and the rate matrix
/// of the current step; the motion set's efforts at this step; without the steps kept,
/// the forces of the current step (reused from step to step).
struct ForceWorkspace {
    std::vector<ProgramState> states;
    std::vector<Eigen::MatrixXd> rates;
    std::vector<double> motionEfforts;
    bool motionSolved = false;  ///< at this step: the motion set's forces solved (motionEfforts valid)
    Data rateBuffer;            ///< the unit-rate solves' buffers (Sweep::ratesWithForces)
    std::vector<double> unit;
    Eigen::MatrixXd unitRates;
    StepRecord::ForceBlock scratch;  ///< one step's forces, without the steps kept

    explicit ForceWorkspace(const Sweep& sweep)
        : rates(sweep.sets.size()),
          motionEfforts(sweep.motionScales.size(), 0.0),
          rateBuffer(sweep.mechanism, sweep.analysis.motionPlan),
          unit(sweep.motionScales.size(), 0.0)
    {
        states.reserve(sweep.sets.size());
        for (const SetSolver& solver : sweep.sets) states.emplace_back(solver.program);
        if (!sweep.keepSteps) scratch.resize(sweep.shape, 1);
    }
};

/// What a block of steps contributes to the comparisons and the sets' summaries: the
/// largest reaction magnitude of its solved force steps; per pair the steps compared and
/// the largest differences; per set its efforts' and residuals' extremes and its step
/// counts. Views into BlockStorage (sized once for the sweep).
struct BlockSummary {
    double largestReaction = 0.0;
    std::span<std::size_t> compared;   ///< by pair
    std::span<double> maxDifference;   ///< by pair, then JointId
    std::span<Extremes> efforts;       ///< by set, then set actuator (StepRecord::Shape::effortAt)
    std::span<Extremes> residuals;     ///< by set: the virtual-power residual
    std::span<std::size_t> solved;     ///< by set: steps whose forces solved
    std::span<std::size_t> deadSteps;  ///< by set: steps at a dead point
};

/// The arrays behind every block's BlockSummary.
struct BlockStorage {
    std::vector<std::size_t> counts;
    std::vector<double> differences;
    std::vector<Extremes> extremes;

    BlockStorage(const Sweep& sweep, std::vector<BlockSummary>& blocks)
    {
        const std::size_t pairs = sweep.pairs.size(), joints = sweep.mechanism.joints().size();
        const std::size_t sets = sweep.sets.size();
        const std::size_t effortCount = sweep.shape.effortWidth;
        const std::size_t countsPerBlock = pairs + 2 * sets, extremesPerBlock = effortCount + sets;
        counts.assign(blocks.size() * countsPerBlock, 0);
        differences.assign(blocks.size() * pairs * joints, 0.0);
        extremes.assign(blocks.size() * extremesPerBlock, Extremes{});
        for (std::size_t b = 0; b < blocks.size(); ++b) {
            const std::span<std::size_t> blockCounts = std::span(counts).subspan(b * countsPerBlock, countsPerBlock);
            const std::span<Extremes> blockExtremes =
                std::span(extremes).subspan(b * extremesPerBlock, extremesPerBlock);
            blocks[b].compared = blockCounts.subspan(0, pairs);
            blocks[b].solved = blockCounts.subspan(pairs, sets);
            blocks[b].deadSteps = blockCounts.subspan(pairs + sets, sets);
            blocks[b].maxDifference = std::span(differences).subspan(b * pairs * joints, pairs * joints);
            blocks[b].efforts = blockExtremes.subspan(0, effortCount);
            blocks[b].residuals = blockExtremes.subspan(effortCount, sets);
        }
    }
};

/// The virtual-power conversion of the motion's efforts to one set (convertEfforts): its
/// rate conditioning, whether it is regular, and the converted efforts (one DOF: `scalar`,
/// without a vector).
struct Conversion {
    bool ok = false;
    double rateConditioning = 1.0;
    std::vector<std::optional<double>> efforts;  ///< n DOF
    bool isScalar = false;
    double scalar = 0.0;  ///< one DOF: the converted effort
};

/// convertEfforts for one DOF without an SVD or an LU: R̂ = r·s_from/s_to, conditioning
/// |R̂|/max(1, |R̂|), τ_to = (τ_from·s_from/R̂)/s_to (the same operations on a 1×1 matrix).
Conversion convertScalar(double effort, double rate, double scaleFrom, double scaleTo)
{
    Conversion result;
    result.isScalar = true;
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
    result.scalar = y / scaleTo;
    return result;
}

Conversion convertToSet(const Sweep& sweep, const ForceWorkspace& workspace, std::size_t s)
{
    const std::vector<double>& from = workspace.motionSolved ? workspace.motionEfforts : sweep.zeros;
    const Eigen::MatrixXd& rates = workspace.rates[s];
    const SetSolver& solver = sweep.sets[s];
    if (rates.size() == 1) return convertScalar(from[0], rates(0, 0), sweep.motionScales[0], solver.scales[0]);
    EffortConversion conversion = convertEfforts(from, rates, sweep.motionScales, solver.scales, kDeadPointRatio);
    Conversion result;
    result.ok = conversion.outcome.ok();
    result.rateConditioning = conversion.rateConditioning;
    result.efforts = std::move(conversion.efforts);
    return result;
}

/// Virtual power per unit rate of each motion driver i: Σ_k τ_k·R_ki = τ_motion,i (made
/// dimensionless by the coordinate unit s_i, so that one scale serves): the largest
/// mismatch relative to the largest power term.
double virtualPowerResidual(const Sweep& sweep, const ForceWorkspace& workspace, std::size_t s,
                            std::span<const double> efforts)
{
    const Eigen::MatrixXd& rates = workspace.rates[s];
    double worst = 0.0, scale = 1e-300;
    for (std::size_t i = 0; i < sweep.motionScales.size(); ++i) {
        double power = 0.0;
        for (std::size_t k = 0; k < efforts.size(); ++k)
            power += efforts[k] * rates(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i));
        const double s_i = sweep.motionScales[i];
        worst = std::max(worst, std::abs(power - workspace.motionEfforts[i]) * s_i);
        scale = std::max({scale, std::abs(power) * s_i, std::abs(workspace.motionEfforts[i]) * s_i});
    }
    return worst / scale;
}

/// ∂x_set/∂x_motion of every set at this step, from velocity solves at unit rate of each
/// motion driver — the distribution of virtual displacements (paper §2.1); the motion
/// set's is I. Written to `rates` (a step's rates of every set, StepRecord::Shape::rateAt)
/// and `solved` (by set: 0 where the velocity solve failed). In the positions `bodies` and
/// driver coordinates `x` of the step (`factorized`: as rateMatrix), with the buffers given.
/// The velocities in `bodies` are the sweep's, solved for the motion's speed: with one
/// driver the rates are theirs divided by that speed (rateMatrix's `solvedFor`).
void recordRates(const Sweep& sweep, std::span<const BodyState> bodies, std::span<const double> x,
                 const Data* factorized, Data& buffer, std::vector<double>& unit, Eigen::MatrixXd& unitRates,
                 std::span<double> rates, std::span<unsigned char> solved)
{
    const std::size_t dof = sweep.motionScales.size();
    const double speed = sweep.mechanism.motion().drivers[0].speed;
    const std::span<const double> solvedFor = dof == 1 ? std::span<const double>(&speed, 1) : std::span<const double>{};
    for (std::size_t s = 0; s < sweep.sets.size(); ++s) {
        const SetSolver& solver = sweep.sets[s];
        const std::size_t n = solver.rows.size();
        const std::span<double> setRates = rates.subspan(sweep.shape.rateAt[s], n * dof);
        solved[s] = 1;
        if (solver.isMotion) {
            std::fill(setRates.begin(), setRates.end(), 0.0);
            for (std::size_t k = 0; k < std::min(n, dof); ++k) setRates[k * dof + k] = 1.0;
            continue;
        }
        if (!rateMatrix(sweep.mechanism, sweep.analysis.motionPlan, bodies, x, factorized, solver.rows, buffer, unit,
                        unitRates, solvedFor)
                 .ok()) {
            solved[s] = 0;
            continue;
        }
        for (std::size_t k = 0; k < n; ++k)
            for (std::size_t i = 0; i < dof; ++i)
                setRates[k * dof + i] = unitRates(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(i));
    }
}

/// The forces under set s at local step i of `block`, in the motion's state `bodies`, with
/// the rates recordRates left there.
void solveSet(const Sweep& sweep, ForceWorkspace& workspace, std::size_t s, std::span<const BodyState> bodies,
              StepRecord::ForceBlock& block, std::size_t i)
{
    const StepRecord::Shape& shape = sweep.shape;
    const ActuatorSet& set = sweep.analysis.sets[s];
    const SetSolver& solver = sweep.sets[s];
    ProgramState& state = workspace.states[s];
    const std::size_t n = set.actuators.size();
    const std::size_t dof = sweep.motionScales.size();
    const std::size_t at = i * shape.sets() + s;
    Outcome outcome = solveForces(solver.program, state, bodies);
    const std::span<const double> efforts = state.efforts();
    const std::span<const JointReaction> reactions = state.reactions();
    std::copy_n(reactions.begin(), std::min(reactions.size(), shape.joints),
                block.reactions.begin() + static_cast<std::ptrdiff_t>(at * shape.joints));
    const bool ratesSolved = block.ratesSolved[at] != 0;
    const std::span<const double> rates =
        std::span<const double>(block.rates).subspan(i * shape.rateWidth + shape.rateAt[s], n * dof);
    const bool square = n == dof;
    double& rateConditioning = block.rateConditioning[at];
    std::optional<double>& residual = block.virtualPowerResidual[at];
    rateConditioning = 1.0;
    residual.reset();
    Conversion conversion;
    if (ratesSolved) {
        Eigen::MatrixXd& matrix = workspace.rates[s];
        matrix.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(dof));
        for (std::size_t k = 0; k < n; ++k)
            for (std::size_t d = 0; d < dof; ++d)
                matrix(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d)) = rates[k * dof + d];
        if (square) {
            conversion = convertToSet(sweep, workspace, s);
            rateConditioning = conversion.rateConditioning;
        }
    }
    const bool dead = outcome.status == StepStatus::deadPoint || (ratesSolved && square && !conversion.ok);
    if (dead && outcome.ok())
        outcome = dof == 1
                      ? Outcome{StepStatus::deadPoint, set.name, "rates", "rate ratio", ratesSolved ? rates[0] : 0.0}
                      : Outcome{StepStatus::deadPoint, set.name, "rates", "rate conditioning", rateConditioning};
    block.setOutcome(shape, i, s, outcome);
    const bool solved = outcome.ok();
    const std::size_t effortAt = i * shape.effortWidth + shape.effortAt[s];
    for (std::size_t k = 0; k < n; ++k)
        block.efforts[effortAt + k] = solved ? std::optional<double>(efforts[k]) : std::nullopt;
    if (s == 0 && solved && solver.isMotion) {
        std::copy(efforts.begin(), efforts.end(), workspace.motionEfforts.begin());
        workspace.motionSolved = true;
    }
    const bool compared = workspace.motionSolved && solved && ratesSolved && square;
    for (std::size_t k = 0; k < n; ++k) {
        std::optional<double>& converted = block.convertedEfforts[effortAt + k];
        if (compared && conversion.ok && conversion.isScalar)
            converted = conversion.scalar;
        else if (compared && conversion.ok)
            converted = conversion.efforts[k];
        else
            converted.reset();
    }
    // The cross-check of another set against the motion's (the motion set itself has none).
    if (compared && !solver.isMotion) residual = virtualPowerResidual(sweep, workspace, s, efforts);
}

/// One step of the sweep, on the sweep's thread: the prescribed coordinates (also at a
/// failed step), the motion, and the rates of every set (their forces: solveBlock).
void recordStep(Sweep& sweep, int k, const Data& data, const Outcome& outcome, bool forces)
{
    const Mechanism& mechanism = sweep.mechanism;
    const auto index = static_cast<std::size_t>(k);
    sweep.solved[index] = outcome.ok() ? 1 : 0;
    if (!outcome.ok()) sweep.analysis.failures.emplace_back(index, outcome);
    if (sweep.keepSteps) {
        for (std::size_t d = 0; d < sweep.coordinates.size(); ++d)
            sweep.coordinates[d] = mechanism.motion().coordinate(d, k);
        sweep.analysis.steps.append(sweep.coordinates, outcome, data.bodies);
    }
    else if (forces) {
        // Every step's bodies (a failed step's too: a block's steps are at their offsets).
        const std::size_t block = index / StepRecord::kBlockSteps;
        if (index % StepRecord::kBlockSteps == 0)
            sweep.blockBodies[block] = sweep.bodyBuffers.take(StepRecord::kBlockSteps * data.bodies.size());
        std::vector<BodyState>& bodies = *sweep.blockBodies[block];
        bodies.insert(bodies.end(), data.bodies.begin(), data.bodies.end());
    }
    if (!forces || !outcome.ok()) return;
    const std::size_t dof = sweep.motionScales.size();
    if (sweep.ratesWithForces) {
        std::copy(data.x.begin(), data.x.end(), sweep.driverValues.begin() + static_cast<std::ptrdiff_t>(index * dof));
        return;
    }
    // The numeric groups' factorizations at this step are in the sweep's Data.
    const std::size_t sets = sweep.sets.size();
    recordRates(sweep, data.bodies, data.x, &data, sweep.rateBuffer, sweep.unit, sweep.rates,
                std::span(sweep.recordedRates).subspan(index * sweep.shape.rateWidth, sweep.shape.rateWidth),
                std::span(sweep.ratesSolved).subspan(index * sets, sets));
}

/// The forces of step k under every set (the step's rates first, where they were not
/// recorded with the step), at local step i of `block`.
void solveStep(const Sweep& sweep, ForceWorkspace& workspace, std::size_t k, std::span<const BodyState> bodies,
               StepRecord::ForceBlock& block, std::size_t i)
{
    const std::size_t dof = sweep.motionScales.size();
    const std::size_t sets = sweep.sets.size(), width = sweep.shape.rateWidth;
    const std::span<double> rates = std::span(block.rates).subspan(i * width, width);
    const std::span<unsigned char> solved = std::span(block.ratesSolved).subspan(i * sets, sets);
    if (sweep.ratesWithForces)
        recordRates(sweep, bodies, std::span<const double>(sweep.driverValues).subspan(k * dof, dof), nullptr,
                    workspace.rateBuffer, workspace.unit, workspace.unitRates, rates, solved);
    else {
        std::copy_n(sweep.recordedRates.begin() + static_cast<std::ptrdiff_t>(k * width), width, rates.begin());
        std::copy_n(sweep.ratesSolved.begin() + static_cast<std::ptrdiff_t>(k * sets), sets, solved.begin());
    }
    workspace.motionSolved = false;
    for (std::size_t s = 0; s < sets; ++s) solveSet(sweep, workspace, s, bodies, block, i);
}

/// The forces of steps [begin, end) under every set (the steps recorded with their rates),
/// and what the block contributes to the pair comparisons and the sets' summaries. Each
/// step depends on its own motion only: any split of the steps into blocks and threads
/// gives the same values.
void solveBlock(Sweep& sweep, ForceWorkspace& workspace, std::size_t begin, std::size_t end, BlockSummary& summary)
{
    const Mechanism& mechanism = sweep.mechanism;
    const double length = mechanism.lengthScale();
    const std::size_t joints = mechanism.joints().size();
    const std::size_t setCount = sweep.sets.size();
    const StepRecord::Shape& shape = sweep.shape;
    StepRecord::ForceBlock* kept = sweep.keepSteps ? &sweep.analysis.steps.forces(begin / kForceBlock) : nullptr;
    std::vector<BodyState>* buffer = kept ? nullptr : sweep.blockBodies[begin / kForceBlock];
    if (kept) kept->resize(shape, end - begin);
    for (std::size_t k = begin; k < end; ++k) {
        if (sweep.solved[k] == 0) continue;
        StepRecord::ForceBlock& block = kept ? *kept : workspace.scratch;
        const std::size_t i = kept ? k - begin : 0;
        if (!kept) block.failures.clear();
        const std::span<const BodyState> bodies =
            kept ? sweep.analysis.steps.bodiesOf(k)
                 : std::span<const BodyState>(*buffer).subspan((k - begin) * shape.links, shape.links);
        solveStep(sweep, workspace, k, bodies, block, i);
        for (std::size_t s = 0; s < setCount; ++s) {
            const ForceStep f = block.view<false>(shape, i, s);
            const std::size_t n = sweep.sets[s].rows.size();
            RateTrace& trace = sweep.traces[k * setCount + s];
            trace.solved = true;
            trace.dead = f.outcome.status == StepStatus::deadPoint;
            trace.deadMeasure = n == 1 && !f.rateRatios.empty() ? f.rateRatios[0] : f.rateConditioning;
            trace.sign = rateSignMeasure(f, n, sweep.motionScales, sweep.sets[s].scales);
            if (trace.dead) ++summary.deadSteps[s];
            if (f.virtualPowerResidual) summary.residuals[s].add(*f.virtualPowerResidual);
            if (!f.outcome.ok()) continue;
            ++summary.solved[s];
            for (std::size_t a = 0; a < n; ++a)
                if (f.efforts[a]) summary.efforts[shape.effortAt[s] + a].add(*f.efforts[a]);
            for (const JointReaction& r : f.reactions)
                summary.largestReaction = std::max(summary.largestReaction, reactionMagnitude(r, length));
        }
        for (std::size_t p = 0; p < sweep.pairs.size(); ++p) {
            const ForceStep fa = block.view<false>(shape, i, sweep.pairs[p].first);
            const ForceStep fb = block.view<false>(shape, i, sweep.pairs[p].second);
            if (!fa.outcome.ok() || !fb.outcome.ok()) continue;
            ++summary.compared[p];
            const std::span<double> maxDifference = summary.maxDifference.subspan(p * joints, joints);
            for (std::size_t j = 0; j < joints; ++j) {
                const JointReaction& ra = fa.reactions[j];
                const JointReaction& rb = fb.reactions[j];
                const double difference = (ra.force - rb.force).norm() + std::abs(ra.moment - rb.moment) / length;
                maxDifference[j] = std::max(maxDifference[j], difference);
            }
        }
    }
    if (buffer) sweep.bodyBuffers.giveBack(buffer);
}

/// The dead points of set `s` over the sweep (DeadPoint): at the steps whose status says so,
/// and between two steps where the rate measure changes sign.
void findDeadPoints(const Sweep& sweep, std::size_t s)
{
    Analysis& analysis = sweep.analysis;
    const Motion& motion = sweep.mechanism.motion();
    const std::size_t setCount = sweep.sets.size();
    const auto coordinatesAt = [&](std::size_t k) {
        std::vector<double> x(motion.drivers.size());
        for (std::size_t d = 0; d < x.size(); ++d) x[d] = motion.coordinate(d, static_cast<int>(k));
        return x;
    };
    for (std::size_t k = 0; k < sweep.steps; ++k) {
        const RateTrace& here = sweep.traces[k * setCount + s];
        if (here.solved && here.dead) {
            analysis.deadPoints.push_back({s, k, false, 0.0, coordinatesAt(k), here.deadMeasure, here.deadMeasure});
            continue;
        }
        if (k + 1 >= sweep.steps) continue;
        const RateTrace& next = sweep.traces[(k + 1) * setCount + s];
        if (!here.solved || !next.solved || next.dead) continue;
        const std::optional<double>& m0 = here.sign;
        const std::optional<double>& m1 = next.sign;
        if (!m0 || !m1 || !(*m0 * *m1 < 0.0)) continue;
        // The zero of the straight line through (k, m0) and (k + 1, m1).
        const double t = *m0 / (*m0 - *m1);
        const std::vector<double> x0 = coordinatesAt(k);
        const std::vector<double> x1 = coordinatesAt(k + 1);
        std::vector<double> x(x0.size());
        for (std::size_t d = 0; d < x.size(); ++d) x[d] = x0[d] + t * (x1[d] - x0[d]);
        analysis.deadPoints.push_back({s, k, true, t, std::move(x), *m0, *m1});
    }
}

/// The sets' summaries: the blocks' extremes and counts combined in block order (the same
/// whatever the blocks).
void summarizeSets(const Sweep& sweep, std::span<const BlockSummary> blocks)
{
    for (std::size_t s = 0; s < sweep.sets.size(); ++s) {
        const std::size_t n = sweep.sets[s].rows.size();
        SetSummary& summary = sweep.analysis.summaries.emplace_back();
        std::vector<Extremes> efforts(n);
        Extremes residual;
        for (const BlockSummary& block : blocks) {
            summary.solvedSteps += block.solved[s];
            summary.deadPointSteps += block.deadSteps[s];
            residual.merge(block.residuals[s]);
            for (std::size_t a = 0; a < n; ++a) efforts[a].merge(block.efforts[sweep.shape.effortAt[s] + a]);
        }
        for (const Extremes& e : efforts) {
            summary.minEffort.push_back(e.any ? std::optional<double>(e.min) : std::nullopt);
            summary.maxEffort.push_back(e.any ? std::optional<double>(e.max) : std::nullopt);
        }
        if (residual.any) summary.maxVirtualPowerResidual = residual.max;
    }
}

/// The predicted conditioning of every pair (pair rule, docs/theory.md: every acted body
/// of both sets, in both plans), in Sweep::pairs order.
std::vector<std::vector<JointId>> predictPairs(const Sweep& sweep, const std::vector<Plan>& groupPlans)
{
    std::vector<std::vector<JointId>> predicted;
    for (const auto& [a, b] : sweep.pairs)
        predicted.push_back(pairConditioning(sweep.mechanism, groupPlans[a], groupPlans[b],
                                             sweep.analysis.sets[a].actuators, sweep.analysis.sets[b].actuators));
    return predicted;
}

/// The pairs compared: the predicted conditioning (predictPairs) and the blocks'
/// measurements combined (maxima and counts: the same whatever the blocks).
void comparePairs(const Sweep& sweep, std::vector<std::vector<JointId>>& predicted,
                  std::span<const BlockSummary> blocks)
{
    const Mechanism& mechanism = sweep.mechanism;
    Analysis& analysis = sweep.analysis;
    double scale = 0.0;
    for (const BlockSummary& block : blocks) scale = std::max(scale, block.largestReaction);
    for (std::size_t p = 0; p < sweep.pairs.size(); ++p) {
        const auto [a, b] = sweep.pairs[p];
        PairComparison& pair = analysis.pairs.emplace_back();
        pair.first = a;
        pair.second = b;
        pair.scale = scale > 0.0 ? scale : 1.0;
        pair.predictedConditioning = std::move(predicted[p]);
        pair.maxDifference.assign(mechanism.joints().size(), 0.0);
        for (const BlockSummary& block : blocks) {
            pair.stepsCompared += block.compared[p];
            for (std::size_t j = 0; j < pair.maxDifference.size(); ++j)
                pair.maxDifference[j] =
                    std::max(pair.maxDifference[j], block.maxDifference[p * pair.maxDifference.size() + j]);
        }
    }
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

unsigned analysisThreads(unsigned threads)
{
#ifdef DYAD_HAS_TBB
    const auto available = std::max(static_cast<unsigned>(tbb::this_task_arena::max_concurrency()), 1u);
    return threads == 0 ? available : std::min(threads, available);
#else
    (void)threads;
    return 1;
#endif
}

#ifdef DYAD_HAS_TBB
/// A job handed to a task. The task reaches it through an atomic (acquire/release), so
/// that the hand-over oneTBB does inside libtbb (not instrumented) is visible to
/// ThreadSanitizer, as Relay in batch.cpp; its end is released to the caller through `done`.
class JobTask {
public:
    JobTask(const std::function<void()>* job, std::atomic<std::size_t>* done)
    {
        job_.store(job, std::memory_order_release);
        done_.store(done, std::memory_order_release);
    }
    JobTask(const JobTask& other)
    {
        job_.store(other.job_.load(std::memory_order_acquire), std::memory_order_release);
        done_.store(other.done_.load(std::memory_order_acquire), std::memory_order_release);
    }
    JobTask& operator=(const JobTask&) = delete;
    ~JobTask() = default;
    void operator()() const
    {
        (*job_.load(std::memory_order_acquire))();
        (void)done_.load(std::memory_order_acquire)->fetch_add(1, std::memory_order_acq_rel);
    }

private:
    std::atomic<const std::function<void()>*> job_;
    std::atomic<std::atomic<std::size_t>*> done_;
};

/// The tasks of SweepOptions::parallelFor, handed over as JobTask hands its job: the caller's
/// writes before the loop are acquired by every task, each task's writes released to the caller.
class IndexTask {
public:
    struct Context {
        const std::function<void(std::size_t)>* task;
        std::atomic<std::size_t> done{0};
    };
    explicit IndexTask(Context* context) { context_.store(context, std::memory_order_release); }
    IndexTask(const IndexTask& other)
    {
        context_.store(other.context_.load(std::memory_order_acquire), std::memory_order_release);
    }
    IndexTask& operator=(const IndexTask&) = delete;
    ~IndexTask() = default;
    void operator()(std::size_t i) const
    {
        Context* context = context_.load(std::memory_order_acquire);
        (*context->task)(i);
        (void)context->done.fetch_add(1, std::memory_order_acq_rel);
    }

private:
    std::atomic<Context*> context_;
};

/// The sweep on the calling thread, each block of recorded steps handed to a task as soon
/// as it is recorded: the force solves run on the other threads while the motion goes on,
/// as does `beside` (work that does not depend on the sweep).
void sweepInParallel(const Mechanism& mechanism, Sweep& sweep, SweepOptions& sweepOptions,
                     const std::function<void(int, const Data&, const Outcome&)>& record, unsigned threads,
                     std::vector<BlockSummary>& blocks, const std::function<void()>& beside)
{
    const std::size_t steps = sweep.steps;
    tbb::enumerable_thread_specific<ForceWorkspace> workspaces([&] { return ForceWorkspace(sweep); });
    std::vector<std::function<void()>> jobs(blocks.size());
    std::atomic<std::size_t> done{0};
    tbb::task_arena arena(static_cast<int>(threads));
    arena.execute([&] {
        tbb::task_group group;
        group.run(JobTask(&beside, &done));
        std::size_t handed = 0;  // blocks handed to tasks
        const auto handOut = [&](std::size_t end) {
            const std::size_t block = handed++;
            jobs[block] = [&sweep, &workspaces, &blocks, block, end] {
                solveBlock(sweep, workspaces.local(), block * kForceBlock, end, blocks[block]);
            };
            group.run(JobTask(&jobs[block], &done));
        };
        sweepOptions.onStep = [&](int k, const Data& data, const Outcome& outcome) {
            record(k, data, outcome);
            const auto recorded = static_cast<std::size_t>(k) + 1;
            if (recorded % kForceBlock == 0 || recorded == steps) handOut(recorded);
        };
        // The sweep's chunks of steps (closed-form plans) on every thread of the arena; a
        // thread waiting for them takes force blocks meanwhile.
        sweepOptions.parallelFor = [](std::size_t count, const std::function<void(std::size_t)>& task) {
            IndexTask::Context context{&task};
            tbb::parallel_for(std::size_t{0}, count, IndexTask(&context));
            (void)context.done.load(std::memory_order_acquire);
        };
        try {
            (void)dyad::sweep(mechanism, sweep.analysis.motionPlan, sweepOptions);
        }
        catch (...) {
            group.cancel();
            (void)group.wait();
            throw;
        }
        (void)group.wait();
    });
    (void)done.load(std::memory_order_acquire);
}
#endif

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

    const auto steps = static_cast<std::size_t>(std::max(mechanism.motion().steps, 0));
    analysis.stepCount = steps;
    Sweep sweep(mechanism, analysis, options.keepSteps, steps, forces);
    // The motion and the rates step after step on this thread; the forces of each block of
    // steps (solveBlock) on this thread right after it, or on the others while the motion
    // goes on.
    std::vector<BlockSummary> blocks(forces ? (steps + kForceBlock - 1) / kForceBlock : 0);
    const BlockStorage blockStorage(sweep, blocks);
    const auto record = [&](int k, const Data& data, const Outcome& outcome) {
        recordStep(sweep, k, data, outcome, forces);
        if (options.onProgress) options.onProgress(static_cast<std::size_t>(k) + 1, steps);
    };
    SweepOptions sweepOptions;
    sweepOptions.storeBodies = false;
    sweepOptions.storeSteps = false;                                             // recorded by onStep
    [[maybe_unused]] const unsigned threads = analysisThreads(options.threads);  // serial without oneTBB
    std::vector<std::vector<JointId>> predicted;
#ifdef DYAD_HAS_TBB
    if (forces && threads > 1 && blocks.size() > 1) {
        const std::function<void()> predict = [&] { predicted = predictPairs(sweep, groupPlans); };
        sweepInParallel(mechanism, sweep, sweepOptions, record, threads, blocks, predict);
    }
    else
#endif
    {
        if (forces) predicted = predictPairs(sweep, groupPlans);
        std::optional<ForceWorkspace> workspace;
        if (forces) workspace.emplace(sweep);
        sweepOptions.onStep = [&](int k, const Data& data, const Outcome& outcome) {
            record(k, data, outcome);
            const auto recorded = static_cast<std::size_t>(k) + 1;
            if (forces && (recorded % kForceBlock == 0 || recorded == steps))
                solveBlock(sweep, *workspace, (recorded - 1) / kForceBlock * kForceBlock, recorded,
                           blocks[(recorded - 1) / kForceBlock]);
        };
        (void)dyad::sweep(mechanism, analysis.motionPlan, sweepOptions);
    }
    if (!forces) return analysis;

    // The blocks' measurements joined in block order: the pairwise comparison of reactions
    // against the prediction and the sets' summaries; then the dead points, set by set, from
    // the recorded rate measures in step order.
    comparePairs(sweep, predicted, blocks);
    summarizeSets(sweep, blocks);
    for (std::size_t s = 0; s < analysis.sets.size(); ++s) findDeadPoints(sweep, s);
    return analysis;
}

}  // namespace dyad
