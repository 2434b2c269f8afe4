// Batched and parallel evaluation of a compiled program (docs/program.md, "Batches"): a
// program evaluated over N configurations into structure-of-arrays results (per quantity
// one array over the steps), the force solves of a recorded motion spread over threads,
// and independent batches (several programs, actuator sets, models) run side by side.
//
//   const dyad::Program program = dyad::compile(mechanism, plan);
//   dyad::ProgramState state(program);             // the batch continues from this state
//   dyad::BatchResult result(program, steps);      // arrays sized once for the steps
//   dyad::evaluateBatch(program, state, {x, xd, xdd}, result, 2);   // 2 threads
//   result.motion(coupler).omega[k]; result.reaction(joint).fx[k]; result.effort(0)[k];
//
// Every value is bitwise the one evaluate() gives step by step with the same state, for
// any number of threads. Parallel runs use oneTBB when the build has it (DYAD_PARALLEL,
// dyad::parallelBuild()); without it (the WebAssembly build) every call runs serially.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "dyad/dynamics/program.hpp"

namespace dyad {

/// The driver values of a batch, step-major: for step k and plan actuator a,
/// x[k · actuators + a] (likewise xd, xdd). Each span holds steps · actuators values.
struct BatchDrivers {
    std::span<const double> x, xd, xdd;
};

/// One body's motion over the steps (by step): as BodyState, component by component.
struct MotionSeries {
    std::vector<double> x, y, phi, c, s;  ///< origin position, unwrapped angle, its cosine and sine
    std::vector<double> vx, vy, omega;    ///< origin velocity, angular velocity
    std::vector<double> ax, ay, alpha;    ///< origin acceleration, angular acceleration
};

/// One joint's reaction over the steps (by step): as JointReaction.
struct ReactionSeries {
    std::vector<double> fx, fy, normal, moment;
};

/// The structure-of-arrays results of a program over a number of steps, sized once and
/// built for one program (using it with another throws std::invalid_argument). It holds
/// what the program's outputs ask for: the motion of its bodies (every moving link, or
/// Outputs::motionOf), the reactions (every joint, or Outputs::reactionsAt) and efforts when
/// the program computes forces, and every step's status. Each value is the one the state
/// holds after evaluate() of that step (a failed step: the bodies as the failed solve left
/// them, reactions and efforts zero).
class BatchResult {
public:
    BatchResult(const Program& program, std::size_t steps);

    [[nodiscard]] std::uint64_t programId() const { return programId_; }
    [[nodiscard]] const std::string& programName() const { return programName_; }
    [[nodiscard]] std::size_t steps() const { return steps_; }

    /// The links / joints recorded (ascending).
    [[nodiscard]] std::span<const LinkId> bodies() const { return bodies_; }
    [[nodiscard]] std::span<const JointId> joints() const { return joints_; }
    /// Throws std::invalid_argument for a link / joint not recorded.
    [[nodiscard]] const MotionSeries& motion(LinkId link) const;
    [[nodiscard]] const ReactionSeries& reaction(JointId joint) const;
    /// The effort of plan actuator `actuator` by step (throws when efforts are not recorded).
    [[nodiscard]] std::span<const double> effort(std::size_t actuator) const;
    [[nodiscard]] bool recordsEfforts() const { return !efforts_.empty(); }

    /// By step.
    [[nodiscard]] std::span<const StepStatus> status() const { return status_; }
    /// The full outcome of a step (success for an ok step).
    [[nodiscard]] Outcome outcome(std::size_t step) const;
    /// The failed steps and their outcomes, in step order.
    [[nodiscard]] const std::vector<std::pair<std::size_t, Outcome>>& failures() const { return failures_; }
    /// The number of steps whose status is ok.
    [[nodiscard]] std::size_t solved() const;

    /// One recorded body's state / joint's reaction at a step, assembled from the arrays.
    [[nodiscard]] BodyState body(LinkId link, std::size_t step) const;
    [[nodiscard]] JointReaction jointReaction(JointId joint, std::size_t step) const;

private:
    friend struct BatchAccess;
    std::uint64_t programId_ = 0;
    std::string programName_;
    std::size_t steps_ = 0;
    std::vector<LinkId> bodies_;
    std::vector<JointId> joints_;
    std::vector<int> bodySlot_;   ///< by LinkId: index into motion_ (−1: not recorded)
    std::vector<int> jointSlot_;  ///< by JointId: index into reactions_ (−1: not recorded)
    std::vector<MotionSeries> motion_;
    std::vector<ReactionSeries> reactions_;
    std::vector<std::vector<double>> efforts_;  ///< by plan actuator
    std::vector<StepStatus> status_;
    std::vector<std::pair<std::size_t, Outcome>> failures_;
};

/// Whether this build runs batches on several threads (oneTBB found and DYAD_PARALLEL on);
/// if not, every `threads` argument is accepted and the work runs on the calling thread.
[[nodiscard]] bool parallelBuild();

/// Whether evaluateBatch runs this program group-major: every group of its passes a crank
/// driven from ground or an RRR dyad (whose outer pins are not on one moving body) and the
/// mechanism without loads. Such a batch runs each kernel over blocks of steps in plain
/// arrays (docs/program.md, "Batches"); any other program runs step by step.
[[nodiscard]] bool batchesGroupMajor(const Program& program);

/// Evaluates the program over the batch's steps in order, continuing from `state` (the
/// angle unwrap and the numeric groups' warm starts run from step to step), into `result`
/// (steps from its first). The motion runs serially; the force solves of solved steps run
/// on up to `threads` threads (0: every hardware thread), overlapped with the motion. After
/// the call `state` is as after evaluate() of the last step. Throws std::invalid_argument
/// for a state or result of another program, driver spans of the wrong size (not
/// result.steps() · actuators) or a non-finite driver value (before evaluating anything).
void evaluateBatch(const Program& program, ProgramState& state, const BatchDrivers& drivers, BatchResult& result,
                   unsigned threads = 1);

/// The force solves of a recorded motion (e.g. the motion program's, for the forces under
/// another actuator set): `motion` holds, step-major, one BodyState per link of the
/// program's mechanism for each of result.steps() steps; `solved` (empty: every step) says
/// by step whether the motion of that step was solved (else the step's status is
/// `motionStatus`, its forces zero). Writes the reactions, efforts and statuses of `result`
/// (not its motion), each step independently on up to `threads` threads (0: all). Throws
/// std::invalid_argument for a result of another program or spans of the wrong size.
void solveForcesOver(const Program& program, std::span<const BodyState> motion, BatchResult& result,
                     unsigned threads = 1, std::span<const char> solved = {},
                     StepStatus motionStatus = StepStatus::cannotAssemble);

/// One independent batch: evaluateBatch(*program, *state, drivers, *result).
struct BatchJob {
    const Program* program = nullptr;
    ProgramState* state = nullptr;
    BatchDrivers drivers;
    BatchResult* result = nullptr;
};

/// Independent batches (several programs, actuator sets or models; each job its own state
/// and result, programs may be shared) on up to `threads` threads (0: all), each job
/// serially. Every job is checked first, as evaluateBatch does (a null pointer or two jobs
/// sharing a state or result throws std::invalid_argument); results as if run one by one.
void evaluateBatches(std::span<const BatchJob> jobs, unsigned threads = 0);

}  // namespace dyad
