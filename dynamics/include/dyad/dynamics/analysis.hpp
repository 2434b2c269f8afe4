// The paper's deliverable in one call: sweep the prescribed motion and, at every step,
// solve the forces under every actuator of the model (each with its own plan), convert
// efforts by virtual power as a cross-check, find dead points (at a step and between two
// steps), and compare the reactions of every pair of actuators against the decomposition's
// prediction.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <span>
#include <string>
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
    /// kinematics of a motion plan whose every group is closed-form (SweepOptions::parallelFor)
    /// and the dead-point search (docs/program.md, "Batches"). Every result is bitwise the
    /// same for any count; without oneTBB everything runs on the calling thread.
    unsigned threads = 0;
    /// Called after each step of the sweep (on the calling thread) with the steps done and
    /// the motion's step count.
    std::function<void(std::size_t done, std::size_t total)> onProgress = {};
    /// Keep every step's record in Analysis::steps. false: `steps` stays empty and nothing
    /// is allocated per step; the summaries (Analysis::stepCount, failures, summaries,
    /// pairs, deadPoints) are the same as with the steps kept (what `dyad report` prints).
    bool keepSteps = true;
};

/// The forces under one actuator set at one step.
struct ForceStep {
    Outcome outcome;                             ///< ok, singular, dead-point...
    std::vector<std::optional<double>> efforts;  ///< per set actuator; nullopt at a dead point
    std::vector<double> rateRatios;  ///< 1-DOF: ∂x_actuator/∂x_motion per set actuator; n-DOF: empty (see rates)
    /// ∂x_set/∂x_motion, row-major: row k = set actuator k, column i = motion driver i (in
    /// the motion plan's order). Empty when the unit-rate velocity solve failed.
    std::vector<double> rates;
    /// σ_min/max(1, σ_max) of the dimensionless rate matrix (EffortConversion); below 1e-6
    /// the set is at a dead point. 1-DOF: min(1, |ẋ/ẋ_motion|) in coordinate units.
    double rateConditioning = 1.0;
    /// The motion set's efforts converted to this set by virtual power (convertEfforts),
    /// per set actuator; nullopt when either is not available (dead point, failed solve).
    std::vector<std::optional<double>> convertedEfforts;
    std::vector<JointReaction> reactions;  ///< by JointId (valid when outcome is ok)
    /// Virtual power: max over unit rates of each motion driver i of
    /// |Σ_k τ_k·∂x_k/∂x_i − τ_motion,i|·s_i / scale (s_i the coordinate unit, scale the
    /// largest such power term); 1-DOF: |τ·ẋ − τ_motion·ẋ_motion| / scale. nullopt where it
    /// is not computed: the motion's own set, a failed solve, a dead point.
    std::optional<double> virtualPowerResidual;
};

struct AnalysisStep {
    std::vector<double> coordinates;  ///< the motion drivers' prescribed values (also at a failed step)
    Outcome kinematics;
    std::vector<BodyState> bodies;  ///< by LinkId (valid when kinematics is ok)
    std::vector<ForceStep> forces;  ///< by actuator set (empty in kinematic mode)
};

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
    std::vector<AnalysisStep> steps;            ///< by step (empty with AnalysisOptions::keepSteps false)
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
