// The paper's deliverable in one call: sweep the prescribed motion and, at every step,
// solve the forces under every actuator of the model (each with its own plan), convert
// efforts by virtual power as a cross-check, find dead points (at a step and between two
// steps), and compare the reactions of every pair of actuators against the decomposition's
// prediction.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <iterator>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dyad/assur/conditioning.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad {

/// A set of actuators that can produce the motion (one per DOF). For a 1-DOF mechanism
/// every actuator of the model is its own set.
struct ActuatorSet {
    std::string name;  ///< the actuator's name (n-DOF: names joined by '+')
    std::vector<ActuatorId> actuators;
};

struct AnalysisOptions {
    Method method = Method::plan;
    std::vector<ActuatorId> only;  ///< restrict the force analysis to these actuators (empty: all)
    /// Threads (0: every hardware thread; 1: the calling thread only). The sweep's
    /// continuation runs on the calling thread; the force solves under every set and the pair
    /// measurements, in blocks of steps, on the others while it goes on, as do the steps'
    /// kinematics of a motion plan whose every group is closed-form (SweepOptions::parallelFor;
    /// docs/program.md, "Batches"); the dead-point search runs on the calling thread at the
    /// end. Every result is bitwise the same for any count; without oneTBB everything runs on
    /// the calling thread.
    unsigned threads = 0;
    /// Called after each step of the sweep (on the calling thread) with the steps done and
    /// the motion's step count.
    std::function<void(std::size_t done, std::size_t total)> onProgress = {};
    /// Keep every step's record in Analysis::steps. false: `steps` stays empty and nothing
    /// is allocated per step; the summaries (Analysis::stepCount, failures, summaries,
    /// pairs, deadPoints) are the same as with the steps kept (what `dyad report` prints).
    bool keepSteps = true;
};

/// The forces under one actuator set at one step: a view into the Analysis' record
/// (StepRecord), valid while the Analysis lives. `Mutable`: the values may be rewritten
/// (StepRecord::edit), not the shape.
template <bool Mutable>
struct BasicForceStep {
    template <class T>
    using Value = std::conditional_t<Mutable, T, const T>;

    const Outcome& outcome;                           ///< ok, singular, dead-point...
    std::span<Value<std::optional<double>>> efforts;  ///< per set actuator; nullopt at a dead point
    std::span<Value<double>> rateRatios;  ///< 1-DOF: ∂x_actuator/∂x_motion per set actuator; n-DOF: empty (see rates)
    /// ∂x_set/∂x_motion, row-major: row k = set actuator k, column i = motion driver i (in
    /// the motion plan's order). Empty when the unit-rate velocity solve failed.
    std::span<Value<double>> rates;
    /// σ_min/max(1, σ_max) of the dimensionless rate matrix (EffortConversion); below 1e-6
    /// the set is at a dead point. 1-DOF: min(1, |ẋ/ẋ_motion|) in coordinate units.
    Value<double>& rateConditioning;
    /// The motion set's efforts converted to this set by virtual power (convertEfforts),
    /// per set actuator; nullopt when either is not available (dead point, failed solve).
    std::span<Value<std::optional<double>>> convertedEfforts;
    std::span<Value<JointReaction>> reactions;  ///< by JointId (valid when outcome is ok)
    /// Virtual power: max over unit rates of each motion driver i of
    /// |Σ_k τ_k·∂x_k/∂x_i − τ_motion,i|·s_i / scale (s_i the coordinate unit, scale the
    /// largest such power term); 1-DOF: |τ·ẋ − τ_motion·ẋ_motion| / scale. nullopt where it
    /// is not computed: the motion's own set, a failed solve, a dead point.
    Value<std::optional<double>>& virtualPowerResidual;
};
using ForceStep = BasicForceStep<false>;

class StepRecord;

/// An input iterator over views made on access: `owner->at(i)` for i in [begin, end).
template <class Owner, class View>
class ViewIterator {
public:
    using iterator_category = std::input_iterator_tag;
    using value_type = View;
    using difference_type = std::ptrdiff_t;
    using reference = View;
    using pointer = void;

    ViewIterator() = default;
    ViewIterator(const Owner* owner, std::size_t index) : owner_(owner), index_(index) {}
    View operator*() const { return owner_->at(index_); }
    ViewIterator& operator++()
    {
        ++index_;
        return *this;
    }
    ViewIterator operator++(int)
    {
        ViewIterator before = *this;
        ++index_;
        return before;
    }
    bool operator==(const ViewIterator& other) const { return index_ == other.index_; }

private:
    const Owner* owner_ = nullptr;
    std::size_t index_ = 0;
};

/// The forces of one step under every actuator set (empty in kinematic mode and where the
/// step's kinematics did not solve). operator[] throws std::out_of_range past the end.
template <bool Mutable>
class BasicStepForces {
public:
    using iterator = ViewIterator<BasicStepForces, BasicForceStep<Mutable>>;

    BasicStepForces(const StepRecord* record, std::size_t step, std::size_t sets)
        : record_(record), step_(step), sets_(sets)
    {
    }
    [[nodiscard]] std::size_t size() const { return sets_; }
    [[nodiscard]] bool empty() const { return sets_ == 0; }
    BasicForceStep<Mutable> operator[](std::size_t set) const { return at(set); }
    BasicForceStep<Mutable> at(std::size_t set) const;
    [[nodiscard]] iterator begin() const { return iterator(this, 0); }
    [[nodiscard]] iterator end() const { return iterator(this, sets_); }

private:
    const StepRecord* record_;
    std::size_t step_, sets_;
};

/// One step of the sweep: a view into the Analysis' record (StepRecord).
template <bool Mutable>
struct BasicAnalysisStep {
    template <class T>
    using Value = std::conditional_t<Mutable, T, const T>;

    std::size_t index;                     ///< the step's index in the sweep
    std::span<Value<double>> coordinates;  ///< the motion drivers' prescribed values (also at a failed step)
    const Outcome& kinematics;
    std::span<Value<BodyState>> bodies;  ///< by LinkId (valid when kinematics is ok)
    BasicStepForces<Mutable> forces;     ///< by actuator set (empty in kinematic mode)
};
using AnalysisStep = BasicAnalysisStep<false>;

/// Every step of the sweep in flat arrays, in blocks of kBlockSteps steps (steps ×
/// quantities, per actuator set): the motion of a block filled by the sweep's thread, its
/// forces by the thread that solves them. Nothing is allocated per step, except the text
/// of a failed step's outcome. Read through views made on access:
/// `steps[k].forces[s].efforts[a]`; operator[] throws std::out_of_range past the end.
class StepRecord {
public:
    using iterator = ViewIterator<StepRecord, AnalysisStep>;
    static constexpr std::size_t kBlockSteps = 256;

    [[nodiscard]] std::size_t size() const { return appended_; }
    [[nodiscard]] bool empty() const { return appended_ == 0; }
    AnalysisStep operator[](std::size_t step) const { return at(step); }
    [[nodiscard]] AnalysisStep at(std::size_t step) const;
    [[nodiscard]] iterator begin() const { return iterator(this, 0); }
    [[nodiscard]] iterator end() const { return iterator(this, appended_); }
    /// Step k with its values writable (the outcomes and the shape stay as solved): for
    /// tools and tests that rewrite recorded values.
    BasicAnalysisStep<true> edit(std::size_t step);

    /// What is stored per step and per set.
    struct Shape {
        std::size_t dof = 0, links = 0, joints = 0;
        std::vector<std::size_t> actuators;  ///< by set: its actuators
        std::vector<std::size_t> effortAt;   ///< by set: its offset in a step's efforts
        std::vector<std::size_t> rateAt;     ///< by set: its offset in a step's rates (actuators × dof)
        std::size_t effortWidth = 0, rateWidth = 0;

        Shape() = default;
        Shape(std::size_t dof, std::size_t links, std::size_t joints, std::vector<std::size_t> actuators);
        [[nodiscard]] std::size_t sets() const { return actuators.size(); }
    };

    /// The forces of a run of steps under every set (local step i of the run, set s).
    struct ForceBlock {
        static constexpr std::uint32_t kSolved = 0xffffffffu;
        std::vector<std::uint32_t> outcome;  ///< by step, then set: kSolved or an index into `failures`
        std::vector<Outcome> failures;
        std::vector<std::optional<double>> efforts, convertedEfforts;  ///< by step, then Shape::effortAt
        std::vector<double> rates;                                     ///< by step, then Shape::rateAt
        std::vector<unsigned char> ratesSolved;                        ///< by step, then set
        std::vector<double> rateConditioning;                          ///< by step, then set
        std::vector<std::optional<double>> virtualPowerResidual;       ///< by step, then set
        std::vector<JointReaction> reactions;                          ///< by step, then set, then JointId

        /// Room for `steps` steps of `shape` (allocated, not filled).
        void reserve(const Shape& shape, std::size_t steps);
        /// Sized for `steps` steps of `shape`, the failures cleared.
        void resize(const Shape& shape, std::size_t steps);
        [[nodiscard]] const Outcome& outcomeOf(const Shape& shape, std::size_t step, std::size_t set) const;
        void setOutcome(const Shape& shape, std::size_t step, std::size_t set, const Outcome& outcome);
        /// The view of local step `step`, set `set` (Mutable: of a block that is not const).
        template <bool Mutable>
        [[nodiscard]] BasicForceStep<Mutable> view(const Shape& shape, std::size_t step, std::size_t set) const;
    };

    StepRecord() = default;
    /// An empty record for `steps` steps of `shape`, with the forces (`forces`) or without.
    StepRecord(Shape shape, std::size_t steps, bool forces);

    // The recorder's side (analyze()): the sweep's thread appends the steps in order; once
    // a block's steps are appended, another thread may read their bodies and fill the
    // block's forces (no other member is touched by two threads).
    /// Appends the next step: its coordinates, kinematic outcome and bodies.
    void append(std::span<const double> coordinates, const Outcome& kinematics, std::span<const BodyState> bodies);
    /// The bodies of an appended step (of a block whose steps are all appended).
    [[nodiscard]] std::span<const BodyState> bodiesOf(std::size_t step) const;
    /// The forces of block b: steps [b·kBlockSteps, min((b + 1)·kBlockSteps, steps)).
    [[nodiscard]] ForceBlock& forces(std::size_t block);

private:
    template <bool Mutable>
    friend class BasicStepForces;
    template <bool Mutable>
    BasicAnalysisStep<Mutable> view(std::size_t step) const;

    struct Block {
        std::vector<double> coordinates;        ///< by step, dof each
        std::vector<std::uint32_t> kinematics;  ///< by step: ForceBlock::kSolved or an index into kinematicFailures_
        std::vector<BodyState> bodies;          ///< by step, links each
        ForceBlock forces;                      ///< with the forces
    };

    Shape shape_;
    std::size_t steps_ = 0;     ///< the motion's steps (size() once every step is appended)
    std::size_t appended_ = 0;  ///< the steps appended
    bool forces_ = false;
    std::vector<Outcome> kinematicFailures_;
    std::vector<Block> blocks_;
};


template <bool Mutable>
BasicForceStep<Mutable> BasicStepForces<Mutable>::at(std::size_t set) const
{
    if (set >= sets_)
        throw std::out_of_range("StepRecord: set " + std::to_string(set) + " of a step with " + std::to_string(sets_) +
                                " sets");
    const std::size_t b = step_ / StepRecord::kBlockSteps;
    return record_->blocks_[b].forces.template view<Mutable>(record_->shape_, step_ - b * StepRecord::kBlockSteps, set);
}

/// Per joint and pair of actuator sets: predicted class and measured difference.
struct PairComparison {
    std::size_t first = 0, second = 0;           ///< indices into Analysis::sets
    std::vector<JointId> predictedConditioning;  ///< pair rule (docs/theory.md)
    /// The steps whose forces solved under both sets: the steps the measurement is over.
    /// 0: the pair was not compared, and maxDifference holds no measurement (zeros).
    std::size_t stepsCompared = 0;
    std::vector<double> maxDifference;  ///< by JointId: max over the compared steps of |ΔF| (+|ΔM|/L)
    double scale = 1.0;                 ///< max reaction magnitude over the sweep (for tolerances)
};

/// A dead point of an actuator set met by the sweep: its effort is unbounded there.
/// - at a step: the rate measure of `step` is below the threshold (the step's status is
///   deadPoint);
/// - between steps: the rate ratio ∂x_actuator/∂x_motion (1 DOF), or the determinant of
///   the dimensionless rate matrix (n DOF), changes sign between `step` and `step + 1`
///   (neither of them a dead point): the actuator's coordinate turns back, its rate passes
///   through zero. Located by linear interpolation of the measure: fraction
///   t = m₀/(m₀ − m₁) of the way from `step` to `step + 1`, and the motion coordinates
///   interpolated linearly with the same t.
struct DeadPoint {
    std::size_t set = 0;              ///< index into Analysis::sets
    std::size_t step = 0;             ///< the step, or the step before the crossing
    bool betweenSteps = false;        ///< false: at `step`; true: between `step` and `step + 1`
    double fraction = 0.0;            ///< between steps: t in (0, 1); at a step: 0
    std::vector<double> coordinates;  ///< the motion drivers' coordinates at the dead point
    /// 1 DOF: the rate ratio at `step` (and at `step + 1`); n DOF: the rate conditioning at
    /// `step` (at a step), or the determinant of the dimensionless rate matrix at `step` and
    /// `step + 1` (between steps).
    double measure = 0.0;
    double measureAfter = 0.0;  ///< between steps: the measure at `step + 1`; at a step: = measure
};

/// One actuator set's forces over the sweep: the extremes of its efforts and of its
/// virtual-power residual, and its step counts. A value never computed is nullopt.
struct SetSummary {
    /// By set actuator: the smallest and largest effort over the steps whose forces solved
    /// (nullopt: none solved; NaN when a solved effort was NaN).
    std::vector<std::optional<double>> minEffort, maxEffort;
    /// The largest ForceStep::virtualPowerResidual over the steps (nullopt: computed at none).
    std::optional<double> maxVirtualPowerResidual;
    std::size_t solvedSteps = 0;     ///< steps whose forces solved (outcome ok)
    std::size_t deadPointSteps = 0;  ///< steps whose status is deadPoint
};

struct Analysis {
    Plan motionPlan;
    std::vector<ActuatorSet> sets;
    std::vector<Plan> forcePlans;               ///< by set
    std::vector<ConditioningSet> conditioning;  ///< by set
    StepRecord steps;                           ///< by step (empty with AnalysisOptions::keepSteps false)
    std::size_t stepCount = 0;                  ///< the motion's steps (also when `steps` is not kept)
    /// The steps whose kinematics did not solve, with their outcomes, in step order.
    std::vector<std::pair<std::size_t, Outcome>> failures;
    std::vector<SetSummary> summaries;  ///< by set (empty in kinematic mode)
    std::vector<PairComparison> pairs;
    std::vector<DeadPoint> deadPoints;  ///< by set, then by step (empty in kinematic mode)
};

/// Runs the whole analysis. Structural problems throw ModelError; numeric failures are
/// statuses in the steps.
Analysis analyze(const Mechanism& mechanism, const AnalysisOptions& options = {});

/// Virtual power (paper eqs. 4 and 8): the effort of actuator `to` that does the same
/// virtual work as `effort` of actuator `from`, given their rates in the same motion
/// (τ_to = τ_from·ẋ_from/ẋ_to). nullopt when |ẋ_to| is zero relative to |ẋ_from| (dead point).
std::optional<double> convertEffort(double effort, double rateFrom, double rateTo, double tolerance = 1e-9);

/// The n-DOF virtual-power conversion (docs/numerics.md): the efforts of another actuator set.
struct EffortConversion {
    Outcome outcome;                             ///< ok, or deadPoint with measure "rate conditioning"
    std::vector<std::optional<double>> efforts;  ///< by `to` actuator; every one nullopt at a dead point
    double rateConditioning = 0.0;               ///< σ_min/max(1, σ_max) of the dimensionless rate matrix
};

/// Virtual power, n DOF (docs/numerics.md): τ_to = (∂x_to/∂x_from)^{−T} τ_from, since
/// τ_to·ẋ_to = τ_from·ẋ_from for every ẋ_from with ẋ_to = (∂x_to/∂x_from)·ẋ_from.
/// `rates` is ∂x_to/∂x_from (square: rows = `to` actuators, columns = `from` actuators, the
/// order of `efforts`). `scalesFrom`/`scalesTo` are the units of the coordinates (1 for
/// angles, the mechanism's length scale for lengths; empty: all 1), giving the dimensionless
/// R̂ = diag(1/s_to)·R·diag(s_from). Dead point when σ_min(R̂)/max(1, σ_max(R̂)) < tolerance:
/// the smallest singular value relative to the matrix's own scale, and to the unit rate of
/// the `from` set (so that in 1 DOF it is |ẋ_to/ẋ_from| < tolerance, as convertEffort).
/// Returns a value, never an exception, for a singular or non-finite matrix; throws
/// std::invalid_argument when the sizes do not match.
EffortConversion convertEfforts(std::span<const double> efforts, const Eigen::MatrixXd& rates,
                                std::span<const double> scalesFrom = {}, std::span<const double> scalesTo = {},
                                double tolerance = 1e-9);

/// ∂x_to/∂x_motion in the state `state` (positions solved for `motionPlan`): column i holds
/// the rates of the `to` actuators' coordinates (actuatorRate) after a velocity solve at unit
/// rate of the driver i of `motionPlan` (the others zero) of its groups up to the last one
/// holding a body of a `to` actuator's row (a later group does not move them). `buffer` is a
/// Data built for `motionPlan`; only what a velocity solve reads is copied from `state`
/// (bodies, x and the factorizations of the numeric groups), not the whole Data. Returns the
/// velocity solve's outcome (the matrix is valid when ok).
Outcome actuatorRateMatrix(const Mechanism& mechanism, const Plan& motionPlan, const Data& state,
                           std::span<const ActuatorId> to, Data& buffer, Eigen::MatrixXd& rates);

}  // namespace dyad
