// Continuation along the prescribed motion (docs/numerics.md).
#include "dyad/assur/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "dyad/assur/assembly.hpp"
#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/assur/linear_algebra.hpp"
#include "dyad/core/log.hpp"

namespace dyad {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool isAngleCoordinate(const Actuator& actuator)
{
    return actuator.type == ActuatorType::angle || actuator.type == ActuatorType::orientation;
}

/// An elbow of a numeric group: the internal revolute joint B between links i and j,
/// with a point A of i and C of j; its orientation is sign((B−A)×(C−B)): its
/// orientation signature, which must not change along a sweep (docs/numerics.md).
struct Elbow {
    LinkId i, j;
    Vec2 a, b0, b1, c;  ///< local coordinates: A and B on i, B and C on j
};

/// A point of `link` other than `at` to span the elbow: preferably another joint point.
std::optional<PointId> elbowPoint(const Mechanism& mechanism, LinkId link, PointId at)
{
    const Vec2 pin = mechanism.point(at).position;
    const double apart = 1e-6 * mechanism.lengthScale();
    for (const Joint& joint : mechanism.joints()) {
        const bool carries = joint.type == JointType::revolute ? (joint.links[0] == link || joint.links[1] == link)
                                                               : joint.links[1] == link;
        if (carries && (mechanism.point(joint.at).position - pin).norm() > apart) return joint.at;
    }
    for (PointId p : mechanism.link(link).points)
        if ((mechanism.point(p).position - pin).norm() > apart) return p;
    return std::nullopt;
}

std::vector<std::vector<Elbow>> findElbows(const Mechanism& mechanism, const Plan& plan)
{
    std::vector<std::vector<Elbow>> elbows(plan.groups.size());
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        const Group& group = plan.groups[g];
        if (group.solver != SolverKind::numeric) continue;
        for (JointId id : group.internalJoints) {
            const Joint& joint = mechanism.joint(id);
            if (joint.type != JointType::revolute) continue;
            const auto pa = elbowPoint(mechanism, joint.links[0], joint.at);
            const auto pc = elbowPoint(mechanism, joint.links[1], joint.at);
            if (!pa || !pc) continue;
            elbows[g].push_back(Elbow{joint.links[0], joint.links[1], mechanism.local(joint.links[0], *pa),
                                      mechanism.local(joint.links[0], joint.at),
                                      mechanism.local(joint.links[1], joint.at), mechanism.local(joint.links[1], *pc)});
        }
    }
    return elbows;
}

/// sin of the elbow angle, (B−A)×(C−B) / (|B−A||C−B|).
double elbowSine(const Elbow& e, std::span<const BodyState> bodies)
{
    const BodyState& i = bodies[e.i.index()];
    const BodyState& j = bodies[e.j.index()];
    const Vec2 ab = i.turn(e.b0 - e.a);
    const Vec2 bc = j.turn(e.c - e.b1);
    const double norms = ab.norm() * bc.norm();
    return norms > 0.0 ? cross(ab, bc) / norms : 0.0;
}

int sign(double v) { return v > 0.0 ? 1 : (v < 0.0 ? -1 : 0); }

/// a and b have the same bits (std::memcmp: the WebAssembly toolchain's library has no std::bit_cast).
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

/// Every group of `plan` is solved by its cached closed form (its r, c, s follow from the
/// driver values alone).
bool everyGroupCachedClosedForm(const Plan& plan)
{
    for (const Group& group : plan.groups)
        if (group.solver != SolverKind::closedForm || !cachedClosedFormLayout(plan, group)) return false;
    return true;
}

/// Scaled distance between two states of the moving bodies (phi × L).
double stateDistance(std::span<const BodyState> a, std::span<const BodyState> b, double length)
{
    double sum = 0.0;
    for (std::size_t l = 1; l < a.size(); ++l) {
        sum += (a[l].r - b[l].r).squaredNorm();
        const double dphi = length * (a[l].phi - b[l].phi);
        sum += dphi * dphi;
    }
    return std::sqrt(sum);
}

/// The predictor's velocities dq = (dq/dx)·Δx from the velocities of `rates`, solved for
/// the driver rates `xd` in the same positions: velocities are linear in the driver rates,
/// so with one driver they are the solved ones times Δx/ẋ. Writes v and ω of every moving
/// body of `out`; false (nothing written) with several drivers, without solved rates
/// (`xd` empty) or where Δx/ẋ is not finite.
bool scaleRates(std::span<const BodyState> rates, std::span<const double> xd, std::span<const double> delta,
                std::span<BodyState> out)
{
    if (delta.size() != 1 || xd.size() != 1) return false;
    const double factor = delta[0] / xd[0];
    if (!std::isfinite(factor)) return false;
    for (std::size_t l = 1; l < out.size(); ++l) {
        out[l].v = factor * rates[l].v;
        out[l].omega = factor * rates[l].omega;
    }
    return true;
}

}  // namespace

DeterminantSigns::DeterminantSigns(const Mechanism& mechanism, const Plan& plan, std::span<const BodyState> drawn,
                                   std::span<const double> x)
    : mechanism_(mechanism), plan_(plan), groups_(plan.groups.size()), probes_(Data(mechanism, plan).groups)
{
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        const ClosedFormLayout* layout =
            plan.groups[g].solver == SolverKind::closedForm ? cachedClosedFormLayout(plan, plan.groups[g]) : nullptr;
        if (!layout) continue;
        GroupSign& group = groups_[g];
        const int drawnSign = factorizedSign(g, drawn, x, false);
        if (layout->kind == GroupKind::crank || layout->kind == GroupKind::slider) {
            // The driver row and the joint's rows: a unit triangular (crank) or an
            // orthonormal (slider: the guide's axis and normal) 3×3 block, up to the rows' order.
            if (drawnSign != 0) {
                group.source = SignSource::constant;
                group.constant = drawnSign;
            }
            continue;
        }
        if (layout->kind != GroupKind::RRR) continue;
        // The RRR's pin rows depend on the orientations only: det J_kk is (B−A)×(C−B) of the
        // bodies' vectors A→B (on i) and B→C (on j) times a constant (rows' order and signs,
        // the positive length scales), whose sign is read off the drawing.
        const LinkId i = layout->bodies[0], j = layout->bodies[1];
        const auto local = [&](LinkId link, std::size_t joint) {
            return mechanism.local(link, mechanism.joint(layout->joints[joint]).at);
        };
        GroupSign geometric;
        geometric.source = SignSource::geometry;
        geometric.i = i;
        geometric.j = j;
        geometric.a = local(i, 0);
        geometric.b0 = local(i, 1);
        geometric.b1 = local(j, 1);
        geometric.c = local(j, 2);
        const BodyState& bi = drawn[i.index()];
        const BodyState& bj = drawn[j.index()];
        const Vec2 ab = bi.turn(geometric.b0 - geometric.a);
        const Vec2 bc = bj.turn(geometric.c - geometric.b1);
        const double norms = ab.norm() * bc.norm();
        if (!(norms > 0.0) || drawnSign == 0 || !(std::abs(cross(ab, bc)) >= kGeometricSignSine * norms)) continue;
        geometric.constant = drawnSign * sign(cross(ab, bc));
        group = geometric;
    }
}

int DeterminantSigns::factorizedSign(std::size_t g, std::span<const BodyState> bodies, std::span<const double> x,
                                     bool gated)
{
    GroupWorkspace& w = probes_[g];
    if (w.jacobian.rows() != w.jacobian.cols() || w.jacobian.rows() == 0) return 0;
    assembleGroup(mechanism_, plan_, plan_.groups[g], bodies, x, w, true);
    if (!w.jacobian.allFinite()) return 0;
    w.lu.compute(w.jacobian);
    if (gated && !(reciprocalCondition(w.lu, w.jacobian, w.scratch) >= kSingularRcond)) return 0;
    return sign(w.lu.determinant());
}

void DeterminantSigns::compute(std::span<const BodyState> bodies, std::span<const double> x, std::vector<int>& signs,
                               bool gated)
{
    for (std::size_t g = 0; g < groups_.size(); ++g) {
        const GroupSign& group = groups_[g];
        if (group.source == SignSource::constant) {
            signs[g] = group.constant;
            continue;
        }
        if (group.source == SignSource::geometry) {
            const Vec2 ab = bodies[group.i.index()].turn(group.b0 - group.a);
            const Vec2 bc = bodies[group.j.index()].turn(group.c - group.b1);
            const double sine = cross(ab, bc);
            if (std::abs(sine) >= kGeometricSignSine * ab.norm() * bc.norm()) {
                signs[g] = group.constant * sign(sine);
                continue;
            }
        }
        signs[g] = factorizedSign(g, bodies, x, gated);
    }
}

void DeterminantSigns::factorized(std::span<const BodyState> bodies, std::span<const double> x, std::vector<int>& signs,
                                  bool gated)
{
    for (std::size_t g = 0; g < groups_.size(); ++g) signs[g] = factorizedSign(g, bodies, x, gated);
}

namespace {

/// Measure names of a sub-step rejected for a sign change of det(J_kk).
constexpr std::string_view kSignChange = "determinant sign change";
constexpr std::string_view kPredictedSignChange = "predicted determinant sign change";
/// Measure name of a direct solve after a gap whose assembly a sign cannot identify.
constexpr std::string_view kNotIdentified = "assembly not identified";

class Continuation {
public:
    Continuation(const Mechanism& mechanism, const Plan& plan, const SweepOptions& options)
        : mechanism_(mechanism),
          plan_(plan),
          options_(options),
          halvings_(std::ldexp(1.0, options.maxHalvings)),
          data_(mechanism, plan),
          elbows_(findElbows(mechanism, plan)),
          probes_(data_.groups),
          determinants_(mechanism, plan, data_.bodies, data_.x),
          detSigns_(plan.groups.size(), 0),
          signs_(plan.groups.size(), 0),
          predictedSigns_(plan.groups.size(), 0)
    {
        x_ = data_.x;  // drawn coordinates
        const Outcome start = solvePositions(mechanism_, plan_, data_, x_);
        if (!start.ok()) logger()->warn("sweep: the drawn configuration does not solve: {}", describe(start));
        determinantSigns(data_.bodies, x_, detSigns_, true);
        for (const Group& group : plan_.groups)
            if (!hasClosedForm(mechanism_, plan_, group)) signIdentified_ = false;
        scaledPredictor_ = everyGroupCachedClosedForm(plan_);
        good_ = data_.bodies;
        drawn_ = data_.bodies;
        drawnX_ = x_;
        drawnSigns_ = detSigns_;
        for (ActuatorId id : plan_.actuators) {
            const Actuator& a = mechanism_.actuator(id);
            maxStep_.push_back(isAngleCoordinate(a) ? options_.maxAngleStep
                                                    : options_.maxLengthStep * mechanism_.lengthScale());
        }
    }

    Data& data() { return data_; }
    const std::vector<double>& coordinates() const { return x_; }
    /// The last advance() reached its target by the continuation from the step before: its
    /// final sub-step solved the positions at exactly the target coordinates.
    [[nodiscard]] bool plain() const { return plain_; }
    [[nodiscard]] const std::vector<BodyState>& good() const { return good_; }
    [[nodiscard]] const std::vector<int>& knownSigns() const { return detSigns_; }
    [[nodiscard]] const DeterminantSigns& determinants() const { return determinants_; }
    [[nodiscard]] double maxStep(std::size_t d) const { return maxStep_[d]; }
    [[nodiscard]] const SweepOptions& options() const { return options_; }
    /// The outcome of the rates solved with the positions of the last advance() (its final
    /// sub-step solved positions and rates in one pass), or nullptr where it was not plain.
    [[nodiscard]] const Outcome* solvedRates() const { return plain_ && ratesSolved_ ? &rates_ : nullptr; }

    /// Takes over a step reached as the continuation would have reached it (ParallelSteps):
    /// the coordinates `x`, the solved state `good`, the known signs, the driver rates
    /// `ratesFor` that good's velocities were solved for (empty: it holds none); data().bodies
    /// already holds the step's state with its rates.
    void resume(const std::vector<double>& x, std::span<const BodyState> good, const std::vector<int>& signs,
                std::span<const double> ratesFor)
    {
        x_ = x;
        good_.assign(good.begin(), good.end());
        ratesFor_.assign(ratesFor.begin(), ratesFor.end());
        detSigns_ = signs;
        gap_ = false;
        blocked_ = false;
        plain_ = true;
    }

    /// Moves from the last good state to `target`; returns the outcome and the number of
    /// sub-steps tried. On failure the state is the last good one (at coordinates()). The
    /// sub-step reaching `target` solves the rates `xd`, `xdd` with its positions (solvedRates()).
    ///
    /// A path that fails at a region without assemblies (some sub-step from the last good
    /// state cannot assemble: a gap, or a toggle at its edge) is followed by a restart
    /// (restart(): a direct solve where signs identify the assemblies, else the
    /// continuation of the drawn configuration, the nearest way round and then the other
    /// way round for angle coordinates). A path that fails otherwise (a crossed
    /// singularity or change point, a branch jump) is not restarted: the drawn assembly
    /// cannot be continued past it, the step is flagged. The first step (the continuation
    /// from the drawing to the motion's start) also tries the other way round after any
    /// failure.
    Outcome advance(const std::vector<double>& target, std::span<const double> xd, std::span<const double> xdd,
                    int& substeps)
    {
        const bool first = !started_;
        started_ = true;
        xd_ = xd;
        xdd_ = xdd;
        ratesSolved_ = false;
        // Right after a step that stopped at a region without assemblies the path from the
        // last good state crosses it again: do not retry it.
        const bool skipPath = gap_ && blocked_;
        Outcome outcome;
        bool blocked = true;
        if (!skipPath) {
            outcome = continueTo(target, substeps, blocked);
            if (outcome.ok() || (!blocked && !first)) {
                gap_ = !outcome.ok();
                blocked_ = false;
                plain_ = outcome.ok();
                return outcome;
            }
        }
        plain_ = false;
        // Past a gap a direct solve may be taken (by its signs); the first step's path that
        // failed otherwise (e.g. at a change point) is only retried the other way round.
        const Outcome restarted = restart(target, substeps, first, blocked);
        if (restarted.ok()) {
            if (first)
                logger()->info(
                    "sweep: the continuation to the start failed ({}); the start is reached the other way round",
                    describe(outcome));
            else if (!gap_)
                logger()->warn(
                    "sweep: the path to this step crosses configurations without an assembly ({}); "
                    "the step is solved by continuation from the drawn configuration",
                    describe(outcome));
            gap_ = false;
            blocked_ = false;
            return restarted;
        }
        if (skipPath) outcome = restarted;
        gap_ = true;
        blocked_ = blocked;
        return outcome;
    }

    /// The first step of a sweep on a plan with triad groups (docs/numerics.md):
    /// the state reached by the continuation from the drawing (`reached` ok) is checked
    /// against the list of all the triad's assemblies at the start: it must be one of them
    /// (within 1e-6·L), else a warning is logged. A start the continuation did not reach
    /// either way round stays flagged: no assembly is guessed.
    Outcome startOnDrawnAssembly(const Outcome& reached)
    {
        if (!reached.ok()) return reached;
        const double tolerance = 1e-6 * mechanism_.lengthScale();
        for (const Group& group : plan_.groups) {
            if (group.kind != GroupKind::triad) continue;
            const Assemblies all = triadAssemblies(mechanism_, plan_, group, data_.bodies);
            const int nearest = nearestAssembly(mechanism_, group, all, data_.bodies);
            std::vector<BodyState> listed = data_.bodies;
            if (nearest >= 0) applyAssembly(group, all.solutions[static_cast<std::size_t>(nearest)], listed);
            const double d = nearest >= 0 ? groupDistance(mechanism_, group, listed, data_.bodies) : -1.0;
            if (nearest < 0 || d > tolerance)
                logger()->warn("sweep: the start of {} is not one of its {} assemblies (distance {:.3g})",
                               group.label(mechanism_), all.solutions.size(), d);
            else
                logger()->debug("sweep: {} starts on assembly {} of {}", group.label(mechanism_), nearest + 1,
                                all.solutions.size());
        }
        return reached;
    }

private:
    /// Continues from the last good state to `target` in sub-steps (halved on failure).
    /// On failure `blocked` says whether the path runs into a region without assemblies: a
    /// sub-step from the last good state could not be assembled (possibly with another one
    /// landing exactly on the toggle at its edge), and none was rejected for a sign change
    /// of det(J_kk) (then solutions exist beyond: a singularity or change point, not a gap,
    /// even where a Newton solve stalled near it).
    Outcome continueTo(const std::vector<double>& target, int& substeps, bool& blocked)
    {
        std::vector<double>& start = pathStart_;
        start = x_;
        double largest = 0.0;
        for (std::size_t d = 0; d < target.size(); ++d)
            largest = std::max(largest, std::abs(target[d] - start[d]) / maxStep_[d]);
        const double full = 1.0 / std::max(1.0, std::ceil(largest));
        const double smallest = full / halvings_;
        double t = 0.0;
        double dt = full;
        std::vector<double>& trial = trial_;
        trial.resize(target.size());
        Outcome last = Outcome::success();
        bool unassembled = false;  // a sub-step from the current good state could not assemble
        bool crossed = false;      // ... or was past a sign change of det(J_kk): solutions exist beyond
        blocked = false;
        while (t < 1.0) {
            const double next = std::min(1.0, t + dt);
            for (std::size_t d = 0; d < target.size(); ++d)
                trial[d] = next >= 1.0 ? target[d] : start[d] + next * (target[d] - start[d]);
            ++substeps;
            const bool finest = dt <= smallest * 1.000001;
            last = attempt(trial, finest, next >= 1.0);
            if (last.ok()) {
                t = next;
                dt = std::min(full, 2.0 * dt);
                unassembled = false;
                crossed = false;
                continue;
            }
            if (last.status == StepStatus::cannotAssemble) unassembled = true;
            if (last.measureName == kSignChange || last.measureName == kPredictedSignChange) crossed = true;
            restore();
            dt *= 0.5;
            if (dt < smallest * 0.999999) {
                blocked = unassembled && !crossed;
                return last;
            }
        }
        return Outcome::success();
    }

    /// After a path that ran into a region without assemblies (`pastGap`), and at the first
    /// step after any failure. A direct solve at the target, from the last good state and
    /// from the drawing, is taken when `pastGap`, every group's assembly is identified by
    /// the sign of its det(J_kk) (signIdentified_) and the signs are those of its start; otherwise it only
    /// tells whether the target assembles at all, and the target is taken only as the
    /// continuation of the drawn configuration, the nearest way round and then the other
    /// way round for angle coordinates (`skipNearest`: the nearest way was the failed path
    /// itself). On failure the state is the last good one and the outcome is the direct
    /// solve's when it found no assembly, else the failure of the continuation.
    Outcome restart(const std::vector<double>& target, int& substeps, bool skipNearest, bool pastGap)
    {
        const std::vector<double> savedX = x_;
        const std::vector<BodyState> savedGood = good_;
        const std::vector<int> savedSigns = detSigns_;
        ratesFor_.clear();  // good_ is replaced below; the saved one is taken back without its rates
        const auto backToSaved = [&] {
            x_ = savedX;
            good_ = savedGood;
            ratesFor_.clear();
            detSigns_ = savedSigns;
            restore();
        };
        ++substeps;
        data_.bodies = good_;
        const Outcome fromGood = restartAt(target, pastGap);
        if (fromGood.ok()) return fromGood;
        ++substeps;
        good_ = drawn_;
        detSigns_ = drawnSigns_;
        data_.bodies = drawn_;
        const Outcome fromDrawn = restartAt(target, pastGap);
        if (fromDrawn.ok()) return fromDrawn;
        backToSaved();
        // Both proved that the target has no solution (a closed form's negative discriminant;
        // a Newton solve that stalls, measure kNewtonResidual, proves nothing far from its
        // start): the target cannot be assembled.
        const auto proven = [](const Outcome& o) {
            return o.status == StepStatus::cannotAssemble && o.measureName != kNewtonResidual;
        };
        if (proven(fromGood) && proven(fromDrawn)) return fromGood;
        std::optional<Outcome> continued;
        std::vector<double> firstWay;
        for (int way = 0; way < 2; ++way) {
            std::vector<double> equivalent = target;
            for (std::size_t d = 0; d < target.size(); ++d) {
                if (!isAngleCoordinate(mechanism_.actuator(plan_.actuators[d]))) continue;
                double nearest = target[d] + kTwoPi * std::round((drawnX_[d] - target[d]) / kTwoPi);
                if (way == 1) nearest += nearest > drawnX_[d] ? -kTwoPi : kTwoPi;
                equivalent[d] = nearest;
            }
            if (way == 1 && equivalent == firstWay) break;
            firstWay = equivalent;
            if (way == 0 && skipNearest) continue;
            x_ = drawnX_;
            good_ = drawn_;
            detSigns_ = drawnSigns_;
            restore();
            bool blocked = false;
            const Outcome reached = continueTo(equivalent, substeps, blocked);
            if (reached.ok()) {
                x_ = target;  // the same configuration: angle residuals are wrapped
                return reached;
            }
            if (!continued) continued = reached;
            backToSaved();
        }
        if (fromGood.measureName != kNotIdentified) return fromGood;
        return continued ? *continued : fromGood;
    }

    /// A direct solve at `x` from the current state, taken if `take` (past a gap), every
    /// group's assembly is identified by its det sign and the signs are the current ones; else the solve's
    /// failure, or branchJump (measure kNotIdentified: the solve found an assembly, but
    /// which one it is, a sign cannot tell).
    Outcome restartAt(const std::vector<double>& x, bool take)
    {
        const Outcome solved = solvePositions(mechanism_, plan_, data_, x);
        if (!solved.ok()) return solved;
        if (!take || !signIdentified_) return Outcome{StepStatus::branchJump, "sweep", "position", kNotIdentified, 0.0};
        determinantSigns(data_.bodies, x, signs_, true);
        for (std::size_t g = 0; g < signs_.size(); ++g)
            if (signs_[g] != 0 && detSigns_[g] != 0 && signs_[g] != detSigns_[g])
                return Outcome{StepStatus::branchJump, plan_.groups[g].label(mechanism_), "position",
                               "determinant sign", static_cast<double>(signs_[g])};
        x_ = x;
        good_ = data_.bodies;
        ratesFor_.clear();
        for (std::size_t g = 0; g < signs_.size(); ++g)
            if (signs_[g] != 0) detSigns_[g] = signs_[g];
        return Outcome::success();
    }

    /// The signs of det(J_kk) of every group in the state `bodies` (DeterminantSigns), 0
    /// where it is not known: with `gated`, where the block's rcond is below kSingularRcond;
    /// without, only where det is exactly 0. For a closed-form dyad this is the sign of its
    /// transmission (the RRR's h, the 2×2 determinant of the other dyads).
    void determinantSigns(std::span<const BodyState> bodies, const std::vector<double>& x, std::vector<int>& signs,
                          bool gated)
    {
        determinants_.compute(bodies, x, signs, gated);
    }

    /// Scaled distance between two states of the moving bodies (phi × L).
    double distance(std::span<const BodyState> a, std::span<const BodyState> b) const
    {
        return stateDistance(a, b, mechanism_.lengthScale());
    }

    /// One sub-step from the good state to coordinates `x`; the `final` one (x is the
    /// target) solves the rates xd_, xdd_ with the positions.
    Outcome attempt(const std::vector<double>& x, bool finest, bool final)
    {
        // Predictor: dq = (dq/dx)Δx, the good state's velocities scaled where they were
        // solved (scaleRates, closed forms only), else the velocity solve at unit time for
        // the rates Δx.
        std::vector<double>& delta = delta_;
        delta.resize(x.size());
        for (std::size_t d = 0; d < x.size(); ++d) delta[d] = x[d] - x_[d];
        if ((scaledPredictor_ && scaleRates(good_, ratesFor_, delta, data_.bodies)) ||
            solveVelocities(mechanism_, plan_, data_, delta).ok()) {
            // Every body's predicted turn must stay small: the solved angles are unwrapped
            // against the predictor, so a prediction that turns a body by several radians
            // (near a dead centre dφ/dx is unbounded) would land on a whole-turn
            // equivalent. Such a sub-step is split; on the finest one the prediction is
            // scaled down instead (the corrector is exact, only the unwrap needs it).
            double turn = 0.0;
            for (std::size_t l = 1; l < data_.bodies.size(); ++l)
                turn = std::max(turn, std::abs(data_.bodies[l].omega));
            if (turn > options_.maxPredictedTurn && !finest) {
                data_.bodies = good_;
                return Outcome{StepStatus::noConvergence, "sweep", "position", "predicted turn [rad]", turn};
            }
            const double scale = turn > options_.maxPredictedTurn ? options_.maxPredictedTurn / turn : 1.0;
            for (std::size_t l = 1; l < data_.bodies.size(); ++l) {
                BodyState& b = data_.bodies[l];
                b.r += scale * b.v;
                b.setAngle(b.phi + scale * b.omega);
            }
        }
        else {
            data_.bodies = good_;
        }
        predicted_ = data_.bodies;
        determinantSigns(predicted_, x, predictedSigns_, false);

        // The rates need the positions only (each group's its own and the earlier groups'
        // states): solved in the same pass, they are what solveRates gives after the checks.
        Outcome outcome = final ? solveKinematics(mechanism_, plan_, data_, x, xd_, xdd_)
                                : solvePositions(mechanism_, plan_, data_, x);
        Outcome rates;
        if (final && !outcome.ok() && outcome.stage != "position") std::swap(rates, outcome);
        if (!outcome.ok()) return outcome;

        // A group's det(J_kk) changing sign, in the solved state or in the prediction (the
        // tangent of the continuation): a singularity was crossed. A closed form keeps its
        // σ, so its own sign never changes: past a change point it would be the other
        // assembly, and only the prediction shows that the continuation crossed.
        determinantSigns(data_.bodies, x, signs_, true);
        for (std::size_t g = 0; g < plan_.groups.size(); ++g) {
            const int known = detSigns_[g];
            if (known == 0) continue;
            const bool solvedFlips = signs_[g] != 0 && signs_[g] != known;
            const bool predictedFlips = predictedSigns_[g] != 0 && predictedSigns_[g] != known;
            if (solvedFlips || predictedFlips) {
                GroupWorkspace& w = probes_[g];
                assembleGroup(mechanism_, plan_, plan_.groups[g], solvedFlips ? data_.bodies : predicted_, x, w, true);
                w.lu.compute(w.jacobian);
                return Outcome{StepStatus::singular, plan_.groups[g].label(mechanism_), "position",
                               solvedFlips ? kSignChange : kPredictedSignChange,
                               reciprocalCondition(w.lu, w.jacobian, w.scratch)};
            }
        }
        // An elbow flipping although the predictor kept it clearly on its side: branch jump.
        for (std::size_t g = 0; g < elbows_.size(); ++g) {
            for (const Elbow& e : elbows_[g]) {
                const double before = elbowSine(e, good_);
                const double predicted = elbowSine(e, predicted_);
                const double after = elbowSine(e, data_.bodies);
                if (sign(after) != sign(before) && sign(predicted) == sign(before) &&
                    std::abs(predicted) > std::abs(predicted - before)) {
                    return Outcome{StepStatus::branchJump, plan_.groups[g].label(mechanism_), "position", "elbow sine",
                                   after};
                }
            }
        }
        // The corrector moving farther than half the predicted step: maybe another branch.
        const double predictedStep = distance(predicted_, good_);
        const double correction = distance(data_.bodies, predicted_);
        if (correction > 0.5 * predictedStep + 1e-9 * mechanism_.lengthScale()) {
            if (!finest) {
                return Outcome{StepStatus::branchJump, "sweep", "position", "correction / predicted step",
                               correction / std::max(predictedStep, 1e-300)};
            }
            logger()->debug("sweep: accepting a correction of {:.3g} for a predicted step of {:.3g}", correction,
                            predictedStep);
        }
        x_ = x;
        good_ = data_.bodies;
        if (final && rates.ok())
            ratesFor_.assign(xd_.begin(), xd_.end());
        else
            ratesFor_.clear();
        if (final) {
            rates_ = std::move(rates);
            ratesSolved_ = true;
        }
        // A sign that is not known here (rcond below the threshold) keeps the last known one.
        for (std::size_t g = 0; g < signs_.size(); ++g)
            if (signs_[g] != 0) detSigns_[g] = signs_[g];
        return Outcome::success();
    }

    /// Back to the last good state, with the group LUs refactored there.
    void restore()
    {
        data_.bodies = good_;
        const Outcome outcome = solvePositions(mechanism_, plan_, data_, x_);
        if (!outcome.ok()) logger()->debug("sweep: the last good state re-solves as {}", describe(outcome));
        data_.bodies = good_;
    }

    const Mechanism& mechanism_;
    const Plan& plan_;
    const SweepOptions& options_;
    double halvings_;  ///< 2^maxHalvings: a step's smallest sub-step is its first one over this
    Data data_;
    std::vector<std::vector<Elbow>> elbows_;
    std::vector<GroupWorkspace> probes_;  ///< workspaces of a rejection's rcond (the solves keep data_'s)
    DeterminantSigns determinants_;
    std::vector<int> detSigns_;  ///< the last known sign of each group's det(J_kk), 0 if never known
    std::vector<int> signs_, predictedSigns_;
    /// Every group has at most two assemblies for given inputs, of opposite det(J_kk) sign
    /// (the units and dyads that have a closed form, whichever method solves them): a sign
    /// identifies the assembly. Not so for triads (up to six) and other numeric groups.
    bool signIdentified_ = true;
    /// Every group has a cached closed form: its r, c, s follow from the driver values
    /// alone, the predictor sets only where the angles are unwrapped (and the checks), so
    /// it may come from scaled velocities (scaleRates) whose last bits differ from a
    /// velocity solve's. A Newton solve would start from it: its result would move with them.
    bool scaledPredictor_ = false;
    std::vector<double> x_;
    std::vector<double> pathStart_, trial_, delta_;  ///< buffers of continueTo and attempt
    std::vector<double> maxStep_;
    std::vector<BodyState> good_, predicted_, drawn_;
    /// The driver rates that good_'s velocities were solved for (empty: good_ holds none).
    std::vector<double> ratesFor_;
    std::span<const double> xd_, xdd_;  ///< the rates of advance()'s step
    Outcome rates_;                     ///< the rates' outcome of the last final sub-step ...
    bool ratesSolved_ = false;          ///< ... of the current advance()
    std::vector<double> drawnX_;
    std::vector<int> drawnSigns_;
    bool gap_ = false;      ///< the previous step failed
    bool blocked_ = false;  ///< ... at a region without assemblies (its path is not retried)
    bool started_ = false;  ///< a step was tried
    bool plain_ = false;    ///< see plain()
};

void zeroRates(std::span<BodyState> bodies)
{
    for (BodyState& b : bodies) {
        b.v = Vec2::Zero();
        b.omega = 0.0;
        b.a = Vec2::Zero();
        b.alpha = 0.0;
    }
}

/// The steps of a sweep solved in chunks on SweepOptions::parallelFor (see there): each
/// step's configuration, predictor and rates by tasks (solveRange), then on the calling
/// thread the angles unwrapped and the continuation's checks, step after step (take).
class ParallelSteps {
public:
    /// The angle rules of every group (closedFormAngles), or nothing when the plan does not
    /// qualify: a group without a cached closed form, or a crank measured from a moving link
    /// (its c, s would follow the unwrapped angle of that link).
    static std::optional<std::vector<std::vector<ClosedFormAngle>>> angleRules(const Plan& plan)
    {
        if (!everyGroupCachedClosedForm(plan)) return std::nullopt;
        std::vector<std::vector<ClosedFormAngle>> rules;
        for (std::size_t g = 0; g < plan.groups.size(); ++g) {
            rules.push_back(closedFormAngles(plan, *plan.closedForms[g]));
            if (rules.back().empty()) return std::nullopt;
            for (const ClosedFormAngle& angle : rules.back())
                if (angle.rule == ClosedFormAngle::Rule::driven && angle.from != kGround) return std::nullopt;
        }
        return rules;
    }

    ParallelSteps(const Mechanism& mechanism, const Plan& plan, Continuation& continuation,
                  std::span<const double> turns, std::vector<std::vector<ClosedFormAngle>> rules)
        : mechanism_(mechanism),
          plan_(plan),
          options_(continuation.options()),
          continuation_(continuation),
          turns_(turns),
          rules_(std::move(rules)),
          links_(mechanism.links().size()),
          groups_(plan.groups.size()),
          drivers_(plan.actuators.size()),
          xd_(drivers_),
          determinants_(continuation.determinants()),
          states_(kMaxChunk * links_),
          predictions_(kMaxChunk * links_),
          start_(links_),
          signs_(kMaxChunk * groups_),
          positioned_(kMaxChunk),
          predictorSolved_(kMaxChunk),
          rates_(kMaxChunk),
          target_(drivers_),
          previousTarget_(drivers_),
          prediction_(links_),
          predictedSigns_(groups_),
          smallest_(1.0 / std::ldexp(1.0, options_.maxHalvings))
    {
        for (std::size_t d = 0; d < drivers_; ++d) xd_[d] = mechanism.motion().drivers[d].speed;
    }

    /// Whether step k may be solved here: the continuation reached step k − 1 plainly and
    /// no failure asked for a pause.
    [[nodiscard]] bool due(int k) const { return k >= resumeAt_ && continuation_.plain(); }

    /// Solves steps first … first + n − 1 (n = the chunk size, at most `steps − first`) and
    /// takes them in order through `take(k, state, outcome)` (the state with its rates) until
    /// a check fails. Returns the steps taken; the continuation then stands at the last of them.
    template <class Take>
    int run(int first, int steps, const Take& take)
    {
        const int count = std::min(chunk_, steps - first);
        const auto tasks = static_cast<std::size_t>((count + kTaskSteps - 1) / kTaskSteps);
        options_.parallelFor(tasks, [&](std::size_t task) {
            const int begin = first + static_cast<int>(task) * kTaskSteps;
            solveRange(first, begin, std::min(begin + kTaskSteps, first + count));
        });
        good_ = continuation_.good();
        known_ = continuation_.knownSigns();
        int taken = 0;
        while (taken < count && check(first, taken)) {
            take(first + taken, std::span<const BodyState>(&states_[static_cast<std::size_t>(taken) * links_], links_),
                 rates_[static_cast<std::size_t>(taken)]);
            ++taken;
        }
        if (taken > 0) {
            targetAt(first + taken - 1, target_);
            const bool ratesSolved = rates_[static_cast<std::size_t>(taken - 1)].ok();
            continuation_.resume(target_, good_, known_,
                                 ratesSolved ? std::span<const double>(xd_) : std::span<const double>{});
        }
        if (taken == count) {
            chunk_ = std::min(2 * chunk_, kMaxChunk);
            pause_ = 0;
        }
        else {
            // Stay with the continuation for a while where the checks fail at once.
            chunk_ = std::clamp(2 * taken, kMinChunk, kMaxChunk);
            pause_ = taken == 0 ? std::min(std::max(1, 2 * pause_), kMaxChunk) : 0;
            resumeAt_ = first + taken + 1 + pause_;
        }
        return taken;
    }

private:
    static constexpr int kTaskSteps = 128;  ///< steps per task
    static constexpr int kMinChunk = 32;
    static constexpr int kMaxChunk = 1024;  ///< steps per chunk (the buffers' size)

    /// The continuation's target of step k: the motion's coordinates plus the free turns.
    void targetAt(int k, std::vector<double>& x) const
    {
        const Motion& motion = mechanism_.motion();
        for (std::size_t d = 0; d < drivers_; ++d) x[d] = motion.coordinate(d, k) + turns_[d];
    }

    /// Steps [begin, end) of the chunk starting at `first`, from the state at step
    /// begin − 1 (solved here again, from its target: a closed form's r, c, s depend on the
    /// driver values only, its rates on these and the driver rates). Writes only the
    /// entries of these steps (and start_ for the chunk's first task).
    void solveRange(int first, int begin, int end) const
    {
        const Motion& motion = mechanism_.motion();
        Data work(mechanism_, plan_);
        DeterminantSigns determinants = determinants_;
        std::vector<double> x(drivers_), previous(drivers_), delta(drivers_), xdd(drivers_);
        std::vector<int> signs(groups_);
        for (std::size_t d = 0; d < drivers_; ++d) xdd[d] = motion.drivers[d].acceleration;
        targetAt(begin - 1, previous);
        const Outcome before = solveKinematics(mechanism_, plan_, work, previous, xd_, xdd);
        bool previousSolved = before.ok() || before.stage != "position";
        bool previousRates = before.ok();  // work holds the velocities for xd_ at these positions
        if (begin == first) {
            std::copy(work.bodies.begin(), work.bodies.end(), start_.begin());
            startSolved_ = previousSolved;
        }
        for (int k = begin; k < end; ++k) {
            const auto i = static_cast<std::size_t>(k - first);
            targetAt(k, x);
            // The predictor of the continuation's single sub-step (Continuation::attempt, whose
            // scaledPredictor_ holds for these plans): the velocities of the step before
            // scaled, else the velocity solve for the rates Δx in the state of the step before.
            for (std::size_t d = 0; d < drivers_; ++d) delta[d] = x[d] - previous[d];
            const std::span<BodyState> prediction(&predictions_[i * links_], links_);
            if (previousRates && scaleRates(work.bodies, xd_, delta, prediction)) {
                predictorSolved_[i] = 1;
            }
            else {
                predictorSolved_[i] = solveVelocities(mechanism_, plan_, work, delta).ok() ? 1 : 0;
                std::copy(work.bodies.begin(), work.bodies.end(), prediction.begin());
            }
            // The positions and the rates in one pass (the same values as solvePositions, then
            // solveRates: each group's stages need its own positions and the earlier groups'
            // states only); a failure of the positions is reported before any of the rates.
            const Outcome kinematics = solveKinematics(mechanism_, plan_, work, x, xd_, xdd);
            const bool solved = kinematics.ok() || kinematics.stage != "position";
            positioned_[i] = solved && previousSolved ? 1 : 0;
            if (solved) {
                determinants.compute(work.bodies, x, signs, true);
                std::copy(signs.begin(), signs.end(), signs_.begin() + static_cast<std::ptrdiff_t>(i * groups_));
            }
            const auto state = states_.begin() + static_cast<std::ptrdiff_t>(i * links_);
            std::copy(work.bodies.begin(), work.bodies.end(), state);
            rates_[i] = kinematics;
            if (!kinematics.ok()) zeroRates(std::span<BodyState>(&*state, links_));
            std::swap(previous, x);
            previousSolved = solved;
            previousRates = kinematics.ok();
        }
    }

    /// Step `first + i` checked as Continuation::attempt checks its single sub-step from the
    /// last good state (good_, known_); on success its angles are unwrapped in states_ and
    /// good_, known_ advanced to it.
    bool check(int first, int i)
    {
        const auto at = static_cast<std::size_t>(i);
        const std::span<BodyState> state(&states_[at * links_], links_);
        const std::span<const BodyState> prediction(&predictions_[at * links_], links_);
        if (i == 0) {
            // The chunk starts where the continuation stands: the same positions, bitwise.
            if (!startSolved_) return false;
            for (std::size_t l = 1; l < links_; ++l) {
                const BodyState& a = start_[l];
                const BodyState& b = good_[l];
                if (!sameBits(a.r.x(), b.r.x()) || !sameBits(a.r.y(), b.r.y()) || !sameBits(a.c, b.c) ||
                    !sameBits(a.s, b.s))
                    return false;
            }
        }
        if (!positioned_[at]) return false;
        const int k = first + i;
        targetAt(k, target_);
        targetAt(k - 1, previousTarget_);
        // One sub-step (continueTo's `full` is 1) that is not the finest one.
        double largest = 0.0;
        for (std::size_t d = 0; d < drivers_; ++d)
            largest = std::max(largest, std::abs(target_[d] - previousTarget_[d]) / continuation_.maxStep(d));
        const double full = 1.0 / std::max(1.0, std::ceil(largest));
        if (full < 1.0) return false;
        const bool finest = full <= smallest_ * 1.000001;
        // The predicted state (attempt's predictor).
        prediction_ = good_;
        if (predictorSolved_[at]) {
            double turn = 0.0;
            for (std::size_t l = 1; l < links_; ++l) turn = std::max(turn, std::abs(prediction[l].omega));
            if (turn > options_.maxPredictedTurn && !finest) return false;
            const double scale = turn > options_.maxPredictedTurn ? options_.maxPredictedTurn / turn : 1.0;
            for (std::size_t l = 1; l < links_; ++l) {
                BodyState& b = prediction_[l];
                b.r += scale * prediction[l].v;
                b.setAngle(b.phi + scale * prediction[l].omega);
            }
        }
        determinants_.compute(prediction_, target_, predictedSigns_, false);
        // The angles the closed forms give from the predicted state.
        for (const std::vector<ClosedFormAngle>& group : rules_) {
            for (const ClosedFormAngle& angle : group) {
                BodyState& body = state[angle.body.index()];
                if (angle.rule == ClosedFormAngle::Rule::turned) {
                    const BodyState& before = prediction_[angle.body.index()];
                    body.phi = turnedAngle(before.phi, before.c, before.s, body.c, body.s);
                }
                else if (angle.rule == ClosedFormAngle::Rule::copied) {
                    body.phi = state[angle.from.index()].phi;
                }
            }
        }
        const std::span<const int> signs(&signs_[at * groups_], groups_);
        for (std::size_t g = 0; g < groups_; ++g) {
            const int known = known_[g];
            if (known == 0) continue;
            if ((signs[g] != 0 && signs[g] != known) || (predictedSigns_[g] != 0 && predictedSigns_[g] != known))
                return false;
        }
        const double length = mechanism_.lengthScale();
        const double predictedStep = stateDistance(prediction_, good_, length);
        const double correction = stateDistance(state, prediction_, length);
        if (correction > 0.5 * predictedStep + 1e-9 * length) {
            if (!finest) return false;
            logger()->debug("sweep: accepting a correction of {:.3g} for a predicted step of {:.3g}", correction,
                            predictedStep);
        }
        for (std::size_t g = 0; g < groups_; ++g)
            if (signs[g] != 0) known_[g] = signs[g];
        std::copy(state.begin(), state.end(), good_.begin());
        return true;
    }

    const Mechanism& mechanism_;
    const Plan& plan_;
    const SweepOptions& options_;
    Continuation& continuation_;
    std::span<const double> turns_;
    std::vector<std::vector<ClosedFormAngle>> rules_;
    std::size_t links_, groups_, drivers_;
    std::vector<double> xd_;         ///< the drivers' rates (the motion's speeds)
    DeterminantSigns determinants_;  ///< the calling thread's (each task copies it)
    // Written by the tasks, by step of the chunk: the state with its rates (phi unwrapped by
    // check()), the predictor's velocities in the state before, the solved signs, whether
    // the positions solved and the velocity solve of the predictor succeeded, the rates' outcome.
    mutable std::vector<BodyState> states_, predictions_, start_;
    mutable std::vector<int> signs_;
    mutable std::vector<char> positioned_, predictorSolved_;
    mutable std::vector<Outcome> rates_;
    mutable bool startSolved_ = false;
    // The calling thread's.
    std::vector<double> target_, previousTarget_;
    std::vector<BodyState> good_, prediction_;
    std::vector<int> known_, predictedSigns_;
    double smallest_;  ///< continueTo's smallest sub-step of a one-sub-step step
    int chunk_ = kMaxChunk;
    int pause_ = 0;
    int resumeAt_ = 0;
};

}  // namespace

SweepResult sweep(const Mechanism& mechanism, const Plan& plan, const SweepOptions& options)
{
    const Motion& motion = mechanism.motion();
    bool matches = plan.actuators.size() == motion.drivers.size();
    for (std::size_t d = 0; matches && d < motion.drivers.size(); ++d)
        matches = plan.actuators[d] == motion.drivers[d].actuator;
    if (!matches)
        throw std::invalid_argument("sweep: the plan's actuators must be the motion's drivers, in the motion's order");
    if (!(options.maxAngleStep > 0.0) || !(options.maxLengthStep > 0.0) || options.maxHalvings < 0 ||
        !(options.maxPredictedTurn > 0.0))
        throw std::invalid_argument(
            "sweep: maxAngleStep and maxLengthStep must be positive, maxHalvings >= 0, "
            "maxPredictedTurn > 0");

    Continuation continuation(mechanism, plan, options);
    Data& data = continuation.data();
    const std::size_t drivers = motion.drivers.size();

    // Angle coordinates: whole turns between `from` and the drawn value are free.
    std::vector<double> turns(drivers, 0.0);
    for (std::size_t d = 0; d < drivers; ++d) {
        if (!isAngleCoordinate(mechanism.actuator(motion.drivers[d].actuator))) continue;
        const double drawn = continuation.coordinates()[d];
        turns[d] = kTwoPi * std::round((drawn - motion.drivers[d].from) / kTwoPi);
    }

    SweepResult result;
    if (options.storeSteps) result.steps.reserve(static_cast<std::size_t>(motion.steps));
    std::vector<double> target(drivers);
    SweepStep step;  // reused when the steps are not stored
    // Step k's coordinates, rates and target.
    const auto begin = [&](int k) {
        step.substeps = 0;
        step.bodies.clear();
        step.x.resize(drivers);
        step.xd.resize(drivers);
        step.xdd.resize(drivers);
        for (std::size_t d = 0; d < drivers; ++d) {
            step.x[d] = motion.coordinate(d, k);
            step.xd[d] = motion.drivers[d].speed;
            step.xdd[d] = motion.drivers[d].acceleration;
            target[d] = step.x[d] + turns[d];
        }
    };
    // The bookkeeping of step k: its state (with the rates) in `data`, its outcome in `step`.
    const auto finish = [&](int k) {
        data.x = step.reached;
        data.xd = step.xd;
        data.xdd = step.xdd;
        if (!step.outcome.ok()) ++result.failures;
        if (options.storeBodies) step.bodies = data.bodies;
        if (options.onStep) options.onStep(k, data, step.outcome);
        if (options.storeSteps) result.steps.push_back(std::move(step));
    };
    const auto continued = [&](int k) {
        begin(k);
        step.outcome = continuation.advance(target, step.xd, step.xdd, step.substeps);
        if (k == 0) step.outcome = continuation.startOnDrawnAssembly(step.outcome);
        const bool positioned = step.outcome.ok();
        step.reached = continuation.coordinates();
        for (std::size_t d = 0; d < drivers; ++d) step.reached[d] -= turns[d];
        const Outcome* solved = continuation.solvedRates();
        Outcome rates = solved ? *solved : solveRates(mechanism, plan, data, step.xd, step.xdd);
        if (!rates.ok()) zeroRates(data.bodies);
        if (positioned && !rates.ok()) step.outcome = rates;
        finish(k);
    };
    const auto takeStep = [&](int k, std::span<const BodyState> state, const Outcome& rates) {
        begin(k);
        step.substeps = 1;
        step.outcome = rates;
        step.reached.resize(drivers);
        for (std::size_t d = 0; d < drivers; ++d) step.reached[d] = target[d] - turns[d];
        std::copy(state.begin(), state.end(), data.bodies.begin());
        finish(k);
    };

    std::optional<ParallelSteps> parallel;
    if (options.parallelFor)
        if (auto rules = ParallelSteps::angleRules(plan))
            parallel.emplace(mechanism, plan, continuation, turns, *rules);
    for (int k = 0; k < motion.steps;) {
        if (parallel && k > 0 && parallel->due(k)) {
            const int taken = parallel->run(k, motion.steps, takeStep);
            k += taken;
            if (taken > 0) continue;  // the next chunk, or the continuation where a check failed
        }
        continued(k);
        ++k;
    }
    return result;
}

}  // namespace dyad
