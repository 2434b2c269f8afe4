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
    /// Called after every step with the state reached (see SweepStep::bodies) and its outcome.
    std::function<void(int step, const Data& data, const Outcome& outcome)> onStep;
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
/// Each sub-step: predictor q + (dq/dx)Δx (the velocity solve at unit time), corrector:
/// the group solves; rejected (and halved) when the solve fails, when the sign of a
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
/// bookkeeping (SweepStep, sub-step vectors, the determinant signs) does allocate.
SweepResult sweep(const Mechanism& mechanism, const Plan& plan, const SweepOptions& options = {});

}  // namespace dyad
