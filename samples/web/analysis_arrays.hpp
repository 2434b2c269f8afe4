// The one place that reads dyad::Analysis for the browser: every per-step number as flat
// arrays (the binding hands them to JavaScript as typed arrays). A value that was not
// computed (a step that did not assemble, an effort at a dead point) is NaN here; the
// JSON of `dyad analyze` writes null for exactly these values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "dyad/assur/sweep.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "dyad/dynamics/program.hpp"

namespace dyad::web {

inline constexpr std::size_t kLinkValues = 9;      ///< x, y, theta, vx, vy, omega, ax, ay, alpha
inline constexpr std::size_t kPointValues = 6;     ///< px, py, vx, vy, ax, ay
inline constexpr std::size_t kReactionValues = 4;  ///< fx, fy, fn, m

/// The forces under one actuator set, step by step.
struct SetArrays {
    std::string name;                          ///< e.g. "motor", "m1+cyl"
    std::vector<std::uint32_t> actuators;      ///< ActuatorId indices of the set
    std::vector<std::int32_t> status;          ///< by step: StepStatus; −1 where the kinematics failed
    std::vector<std::string> problems;         ///< by step: describe(outcome), empty when ok
    std::vector<double> efforts;               ///< steps × set size
    std::vector<double> rateRatios;            ///< steps × set size (1 DOF: ∂x_actuator/∂x_motion; n DOF: NaN)
    std::vector<double> reactions;             ///< steps × joints × kReactionValues (NaN unless the step solved)
    std::vector<double> virtualPowerResidual;  ///< by step (NaN for the motion's set and where not available)
};

/// A pair of actuator sets: the pair rule's prediction and the measured differences.
struct PairArrays {
    std::uint32_t first = 0, second = 0;              ///< indices into AnalysisArrays::sets
    std::vector<std::int32_t> predictedConditioning;  ///< JointId indices predicted to differ
    std::vector<double> maxDifference;                ///< by joint: max over the sweep of |ΔF| + |ΔM|/L [N]
    double scale = 1.0;                               ///< the largest reaction (the tolerances' scale) [N]
};

struct AnalysisArrays {
    std::size_t steps = 0, dof = 0, links = 0, points = 0, joints = 0;
    std::vector<double> coordinates;             ///< steps × dof (the prescribed values, also at failed steps)
    std::vector<std::int32_t> kinematicStatus;   ///< by step: StepStatus
    std::vector<std::string> kinematicProblems;  ///< by step: describe(outcome), empty when ok
    std::vector<double> linkValues;              ///< steps × links (ground = 0 included) × kLinkValues
    std::vector<double> pointValues;             ///< steps × points × kPointValues
    std::vector<SetArrays> sets;                 ///< empty in kinematic mode
    std::vector<PairArrays> pairs;
};

/// The motion's sweep through its own plan (kinematics only), laid out as above.
struct SweepArrays {
    std::size_t steps = 0;
    std::vector<double> coordinates;   ///< steps × dof
    std::vector<std::int32_t> status;  ///< by step: StepStatus
    std::vector<double> linkValues;    ///< steps × links × kLinkValues (NaN where the step failed)
};

/// One evaluation of a compiled program, laid out as one step of the analysis arrays.
/// NaN where the value was not computed: every body when the motion failed or the program
/// computes only some bodies' motion, the angles when it unwraps none, the reactions and
/// efforts when it computes no forces, the forces failed or a joint's reaction was not asked.
struct ProgramArrays {
    std::vector<double> linkValues;   ///< links (ground = 0 included) × kLinkValues
    std::vector<double> pointValues;  ///< points × kPointValues
    std::vector<double> reactions;    ///< joints × kReactionValues
    std::vector<double> efforts;      ///< by plan actuator
};

/// Flattens an analysis of `mechanism`. Points are reported on the first moving link that
/// lists them (a point of ground only stays where it is drawn), as `dyad analyze` does.
AnalysisArrays toArrays(const Mechanism& mechanism, const Analysis& analysis);
SweepArrays toArrays(const Mechanism& mechanism, const SweepResult& sweep);
/// Flattens the state of `program` after its motion (`motion`) and forces (`forces`) were
/// solved, reusing the vectors of `out`.
void toArrays(const Program& program, const ProgramState& state, const Outcome& motion, const Outcome& forces,
              ProgramArrays& out);

}  // namespace dyad::web
