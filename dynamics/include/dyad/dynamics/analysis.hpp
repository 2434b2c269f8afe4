// The paper's deliverable in one call: sweep the prescribed motion and, at every step,
// solve the forces under every actuator of the model (each with its own plan), convert
// efforts by virtual power as a cross-check, flag dead points, and compare the reactions
// of every pair of actuators against the decomposition's prediction.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dyad/assur/conditioning.hpp"
#include "dyad/assur/plan.hpp"
#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad {

/// A set of actuators that can produce the motion (one per DOF). For a 1-DOF mechanism
/// every actuator of the model is its own set.
struct ActuatorSet {
    std::string name;                 ///< the actuator's name (n-DOF: names joined by '+')
    std::vector<ActuatorId> actuators;
};

struct AnalysisOptions {
    Method method = Method::plan;
    std::vector<ActuatorId> only;  ///< restrict the force analysis to these actuators (empty: all)
};

/// The forces under one actuator set at one step.
struct ForceStep {
    Outcome outcome;                       ///< ok, singular, dead-point...
    std::vector<std::optional<double>> efforts;  ///< per set actuator; nullopt at a dead point
    std::vector<double> rateRatios;        ///< ∂x_actuator/∂x_motion (1-DOF), per set actuator
    std::vector<JointReaction> reactions;  ///< by JointId (valid when outcome is ok)
    double virtualPowerResidual = 0.0;     ///< |τ·ẋ − τ_motion·ẋ_motion| / scale (1-DOF)
};

struct AnalysisStep {
    std::vector<double> coordinates;  ///< the motion drivers' values
    Outcome kinematics;
    std::vector<BodyState> bodies;    ///< by LinkId (valid when kinematics is ok)
    std::vector<ForceStep> forces;    ///< by actuator set (empty in kinematic mode)
};

/// Per joint and pair of actuator sets: predicted class and measured difference.
struct PairComparison {
    std::size_t first = 0, second = 0;         ///< indices into Analysis::sets
    std::vector<JointId> predictedConditioning;  ///< pair rule (algorithms.md §4)
    std::vector<double> maxDifference;          ///< by JointId: max over ok steps of |ΔF| (+|ΔM|/L)
    double scale = 1.0;                         ///< max reaction magnitude over the sweep (for tolerances)
};

struct Analysis {
    Plan motionPlan;
    std::vector<ActuatorSet> sets;
    std::vector<Plan> forcePlans;              ///< by set
    std::vector<ConditioningSet> conditioning; ///< by set
    std::vector<AnalysisStep> steps;
    std::vector<PairComparison> pairs;
};

/// Runs the whole analysis. Structural problems throw ModelError; numeric failures are
/// statuses in the steps.
Analysis analyze(const Mechanism& mechanism, const AnalysisOptions& options = {});

/// Virtual power (paper eqs. 4 and 8): the effort of actuator `to` that does the same
/// virtual work as `effort` of actuator `from`, given their rates in the same motion
/// (τ_to = τ_from·ẋ_from/ẋ_to). nullopt when |ẋ_to| is zero relative to |ẋ_from| (dead point).
std::optional<double> convertEffort(double effort, double rateFrom, double rateTo, double tolerance = 1e-9);

}  // namespace dyad
