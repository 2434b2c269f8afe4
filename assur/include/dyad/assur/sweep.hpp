// The sweep of a prescribed motion (docs/numerics.md), and
// the building blocks of the numeric group solve that the kinematics, the sweep and the
// kinetostatics share.
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <numbers>
#include <span>
#include <vector>

#include "dyad/assur/data.hpp"
#include "dyad/core/status.hpp"

namespace dyad {

// ---------------------------------------------------------------------------------------
// Numeric group blocks. A group's unknowns are (x, y, phi) of each of Group::links in
// order (columns 3k, 3k+1, 3k+2); its equations are Group::rows in order. The block is
// stored scaled, Js = D_r J D_c: angle-type rows multiplied by the length scale L,
// phi columns divided by L, so that rcond is dimensionless and comparable across
// mechanisms. Unscale a solution y of Js y = D_r b with unscaleColumns (q = D_c y).

/// Below this reciprocal condition number (of the scaled block, Eigen's estimate) a
/// group is singular. Round-off alone puts a configuration at an exact toggle only
/// ~sqrt(eps) away from it, so the threshold sits above sqrt(eps) ≈ 1.5e-8.
inline constexpr double kSingularRcond = 1e-7;

/// The row scale of the scaled block: L for angle-type rows, 1 otherwise.
inline double rowScale(const Row& row, double length) { return row.angleType() ? length : 1.0; }

/// Index of the row's actuator in Plan::actuators, or −1 for joint rows.
int driverIndex(const Plan& plan, const Row& row);

/// First column of `link` in the group's unknowns (3·position), or −1 if not in the group.
int columnInGroup(const Group& group, LinkId link);

/// Fills w.residual (scaled rows) and, if `jacobian`, w.jacobian (the scaled block J_kk)
/// in the state `bodies`, with the plan's driver coordinates `x`.
void assembleGroup(const Mechanism& mechanism, const Plan& plan, const Group& group, std::span<const BodyState> bodies,
                   std::span<const double> x, GroupWorkspace& w, bool jacobian);

/// Divides the phi entries (every third, from index 2) by `length`.
void unscaleColumns(Eigen::VectorXd& v, double length);

/// Where DeterminantSigns reads a group's sign of det(J_kk) from.
enum class SignSource {
    constant,  ///< crank, slider: |det J_kk| = 1 in every state, its sign is the drawn one
    geometry,  ///< RRR: det J_kk = κ·(B−A)×(C−B) of the bodies' vectors, κ of one sign (calibrated on the drawing)
    factorization,  ///< any other group: the LU of the scaled block
};

/// The signs of det(J_kk) of every group of a plan, as the sweep checks them (docs/numerics.md).
/// A `geometry` group whose sine |(B−A)×(C−B)|/(|B−A||C−B|) is below kGeometricSignSine,
/// and every `factorization` group, is read off the LU of its scaled block: 0 where the
/// block's rcond is below kSingularRcond (`gated`) or det is exactly 0.
class DeterminantSigns {
public:
    /// The sources are chosen in the state `drawn` (the drawn configuration, coordinates `x`).
    DeterminantSigns(const Mechanism& mechanism, const Plan& plan, std::span<const BodyState> drawn,
                     std::span<const double> x);
    /// The sign of every group in the state `bodies` (any state: it need not satisfy the constraints).
    void compute(std::span<const BodyState> bodies, std::span<const double> x, std::vector<int>& signs, bool gated);
    /// The same from the LU of every group (the reference of the other sources).
    void factorized(std::span<const BodyState> bodies, std::span<const double> x, std::vector<int>& signs, bool gated);
    [[nodiscard]] SignSource source(std::size_t group) const { return groups_[group].source; }

private:
    struct GroupSign {
        SignSource source = SignSource::factorization;
        int constant = 0;  ///< constant: the sign; geometry: κ's sign
        LinkId i, j;
        Vec2 a{0.0, 0.0}, b0{0.0, 0.0}, b1{0.0, 0.0}, c{0.0, 0.0};  ///< geometry: local A and B on i, B and C on j
    };
    int factorizedSign(std::size_t group, std::span<const BodyState> bodies, std::span<const double> x, bool gated);
    const Mechanism& mechanism_;
    const Plan& plan_;
    std::vector<GroupSign> groups_;
    std::vector<GroupWorkspace> probes_;
};

/// The sine below which a `geometry` group's sign is taken from its LU (close to a toggle,
/// where only the LU's rcond tells whether the sign is known).
inline constexpr double kGeometricSignSine = 1e-3;

// ---------------------------------------------------------------------------------------
// Sweep.

struct SweepOptions {
    double maxAngleStep = 5.0 * std::numbers::pi / 180.0;  ///< largest sub-step of an angle coordinate [rad]
    double maxLengthStep = 0.05;  ///< largest sub-step of a length coordinate, as a fraction of lengthScale()
    int maxHalvings = 8;          ///< sub-step halvings before a step is given up
    /// Largest turn of any body the predictor may take in one sub-step [rad]; a larger one
    /// splits the sub-step (angles are unwrapped against the prediction, so a wild one,
    /// near a dead centre, would put a body on a whole-turn equivalent).
    double maxPredictedTurn = 0.5;
    bool storeBodies = true;  ///< keep every step's BodyStates in SweepResult
    /// Keep every step in SweepResult::steps (else it stays empty: the steps are seen
    /// through onStep only, and a step's bookkeeping allocates nothing after the first).
    bool storeSteps = true;
    /// Called after every step with the state reached (see SweepStep::bodies) and its outcome.
    std::function<void(int step, const Data& data, const Outcome& outcome)> onStep;
    /// Runs task(i) once for every i in [0, count), in any order and possibly on several
    /// threads at once; returns when every task is done, its writes visible to the caller
    /// (analyze() passes oneTBB's parallel_for). Where it is set and every group of the plan
    /// has a closed form whose angles follow from the driver values alone (no crank measured
    /// from a moving link), the steps after the first are solved in chunks on it, each step
    /// from its own driver values: its configuration, the predictor's velocities from the
    /// step before and its rates. The calling thread then unwraps the angles (a prefix pass:
    /// each turned body's phi from the predicted state, as the closed form does), checks each
    /// step as the continuation does (one sub-step, the predicted turn, the signs of det(J_kk)
    /// in the prediction and the solved state, the correction against the predicted step)
    /// and, from the first step where a check fails, goes on with the continuation itself.
    /// Every result is bitwise that of the sweep without it. Each task (128 steps) builds its
    /// own Data; the chunks' buffers are allocated once per sweep.
    std::function<void(std::size_t count, const std::function<void(std::size_t)>& task)> parallelFor;
};

struct SweepStep {
    std::vector<double> x, xd, xdd;  ///< the motion's coordinates and their rates at this step
    std::vector<double> reached;     ///< coordinates of the state stored (== x when ok)
    Outcome outcome;
    /// The solved state (empty unless storeBodies). At a failed step: the last good
    /// configuration (at `reached`), with its velocities and accelerations for this step's
    /// rates if they could be solved there, else zero. Never NaN.
    std::vector<BodyState> bodies;
    int substeps = 0;  ///< continuation sub-steps tried for this step
};

struct SweepResult {
    std::vector<SweepStep> steps;
    int failures = 0;  ///< steps whose outcome is not ok
    [[nodiscard]] bool ok() const { return failures == 0; }
};

/// Runs the mechanism's motion() through `plan`, whose actuators must be exactly the
/// motion's drivers in their order (else std::invalid_argument). Starts at the drawn
/// configuration, continues the coordinates to their start values (angle coordinates to
/// the equivalent of `from` nearest the drawn value: whole turns are free) in sub-steps
/// of at most maxAngleStep / maxLengthStep, then through every step. Angles stay unwrapped.
///
/// The branch rule: a step is `ok` only as the drawn assembly continued along a path.
/// Each sub-step: predictor q + (dq/dx)Δx (the velocity solve at unit time; with one
/// driver and a cached closed form for every group, from a last good state whose
/// velocities were solved for the driver's rate ẋ, those velocities times Δx/ẋ: they are
/// linear in ẋ), corrector: the group solves (the sub-step that reaches the step's
/// coordinates solves its rates in the same pass); rejected (and halved) when the solve
/// fails, when the sign of a
/// group's det(J_kk) (the scaled block, every group; for a closed-form dyad the sign of
/// its transmission: the RRR's h, the 2×2 determinant of the others) differs from the
/// last known one in the solved state or in the prediction (a singularity or change
/// point crossed: `singular`), when an elbow of a numeric group flips against the
/// predictor (`branchJump`) or when the correction exceeds half the predicted step. A
/// closed form keeps its σ, so past a change point it would give the other assembly with
/// its own sign unchanged: the predictor, which follows the continuation, shows the
/// crossing to first order wherever the sub-steps land. A step that still fails records
/// its outcome and the sweep goes on from the last good state; at a change point both
/// branches continue the drawn assembly, so no branch is taken: the steps beyond it are
/// flagged `singular` for as long as their path crosses it.
///
/// Gaps: when a sub-step of a failed path could not be assembled (a region without
/// assemblies, or a toggle at its edge on which a sub-step landed) and none was rejected
/// for a sign change, the step is restarted. A direct solve at the target (from the last
/// good state, then from the drawing) is taken when every group of the plan is a unit or
/// dyad with a closed-form pattern (whichever method solves it: at most two assemblies,
/// of opposite det sign, so the sign identifies the assembly: the drawn branch's
/// signature) and its signs are the drawn ones. Otherwise (a triad: up to six assemblies,
/// several with one sign; any other numeric group; the global method's single group) it
/// only tells whether the target assembles at all, and the target is taken only as the
/// continuation of the drawn configuration to it, the nearest way round first, then the
/// other way round for angle coordinates. The first step (the way to the motion's start)
/// tries the other way round after any failure (never a direct solve). A step reached
/// neither way is flagged with the failure met on the way (`reached` is where it stopped).
/// Triad groups (assembly.hpp) at the first step: the continued state is checked against
/// the list of all the triad's assemblies at the start (a warning if it is none of them).
/// The per-step solves (solvePositions/Velocities/Accelerations, solveReactions) allocate
/// nothing once the Data exists (tests/test_sweep.cpp counts allocations); the sweep's own
/// bookkeeping allocates the SweepSteps it stores (none without storeSteps) and, at a
/// failed step, the states of the restarts.
SweepResult sweep(const Mechanism& mechanism, const Plan& plan, const SweepOptions& options = {});

}  // namespace dyad
