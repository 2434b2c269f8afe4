// Continuation along the prescribed motion (docs/numerics.md).
#include "dyad/assur/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "dyad/assur/assembly.hpp"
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

class Continuation {
public:
    Continuation(const Mechanism& mechanism, const Plan& plan, const SweepOptions& options)
        : mechanism_(mechanism),
          plan_(plan),
          options_(options),
          data_(mechanism, plan),
          elbows_(findElbows(mechanism, plan)),
          detSigns_(plan.groups.size(), 0)
    {
        x_ = data_.x;  // drawn coordinates
        const Outcome start = solvePositions(mechanism_, plan_, data_, x_);
        if (!start.ok()) logger()->warn("sweep: the drawn configuration does not solve: {}", describe(start));
        recordDeterminants(detSigns_);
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

    /// Moves from the last good state to `target`; returns the outcome and the number of
    /// sub-steps tried. On failure the state is the last good one (at coordinates()).
    Outcome advance(const std::vector<double>& target, int& substeps)
    {
        // Right after failed steps the path from the last good state probably crosses a
        // region without solutions: do not retry it when the failure was cannot-assemble.
        const bool skipPath = gap_ && lastFailure_ == StepStatus::cannotAssemble;
        Outcome outcome;
        if (!skipPath) {
            outcome = continueTo(target, substeps);
            // From a good step only a path without assemblies is worth a restart: it may
            // cross a gap narrower than the step, and the target is solved directly.
            if (outcome.ok() || (!gap_ && outcome.status != StepStatus::cannotAssemble)) {
                gap_ = !outcome.ok();
                lastFailure_ = outcome.status;
                return outcome;
            }
        }
        const Outcome restarted = restart(target, substeps);
        if (restarted.ok()) {
            if (!gap_)
                logger()->warn(
                    "sweep: the path to this step crosses configurations without an assembly ({}); "
                    "the step itself is solved on the same branch",
                    describe(outcome));
            gap_ = false;
            return restarted;
        }
        if (skipPath) outcome = restarted;
        gap_ = true;
        lastFailure_ = outcome.status;
        return outcome;
    }

    /// The first step of a sweep on a plan with triad groups (docs/numerics.md):
    /// the state must be the triad's drawn assembly at `target`. The drawn assembly at x is
    /// the end of the continuation of the drawn configuration to x (`reached` ok), checked
    /// against the list of all assemblies at x: the state must be one of them (within
    /// 1e-6·L). When the continuation failed, the assembly is chosen from the list by the
    /// drawing's signature instead: same sign of det(J_kk) as drawn, and nearest the drawn
    /// configuration (groupDistance); the later groups are then solved from there.
    Outcome startOnDrawnAssembly(const std::vector<double>& target, const Outcome& reached)
    {
        std::vector<std::size_t> triads;
        for (std::size_t g = 0; g < plan_.groups.size(); ++g)
            if (plan_.groups[g].kind == GroupKind::triad) triads.push_back(g);
        if (triads.empty()) return reached;
        const double tolerance = 1e-6 * mechanism_.lengthScale();
        if (reached.ok()) {
            for (std::size_t g : triads) {
                const Group& group = plan_.groups[g];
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
        // The continuation did not reach the start: pick each triad's assembly by the drawing.
        data_.bodies = drawn_;
        std::vector<bool> placed(plan_.groups.size(), false);
        Outcome solved = solvePositions(mechanism_, plan_, data_, target);
        while (!solved.ok()) {
            std::size_t failed = plan_.groups.size();
            for (std::size_t g : triads)
                if (!placed[g] && solved.group == plan_.groups[g].label(mechanism_)) failed = g;
            if (failed == plan_.groups.size()) break;
            const Group& group = plan_.groups[failed];
            placed[failed] = true;
            for (LinkId link : group.links) data_.bodies[link.index()] = drawn_[link.index()];
            const Assemblies all = triadAssemblies(mechanism_, plan_, group, data_.bodies);
            int chosen = -1;
            double best = 0.0;
            for (std::size_t k = 0; k < all.solutions.size(); ++k) {
                const Assembly& a = all.solutions[k];
                if (a.singular || (drawnSigns_[failed] != 0 && a.determinantSign != drawnSigns_[failed])) continue;
                std::vector<BodyState> trial = data_.bodies;
                applyAssembly(group, a, trial);
                const double d = groupDistance(mechanism_, group, trial, drawn_);
                if (chosen < 0 || d < best) {
                    chosen = static_cast<int>(k);
                    best = d;
                }
            }
            if (chosen < 0) break;
            applyAssembly(group, all.solutions[static_cast<std::size_t>(chosen)], data_.bodies);
            logger()->info("sweep: the continuation to the start failed ({}); {} starts on assembly {} of {}",
                           describe(reached), group.label(mechanism_), chosen + 1, all.solutions.size());
            solved = solvePositions(mechanism_, plan_, data_, target);
        }
        if (!solved.ok()) {
            restore();
            return reached;
        }
        x_ = target;
        good_ = data_.bodies;
        recordDeterminants(detSigns_);
        gap_ = false;
        lastFailure_ = StepStatus::ok;
        return solved;
    }

private:
    Outcome continueTo(const std::vector<double>& target, int& substeps)
    {
        const std::vector<double> start = x_;
        double largest = 0.0;
        for (std::size_t d = 0; d < target.size(); ++d)
            largest = std::max(largest, std::abs(target[d] - start[d]) / maxStep_[d]);
        const double full = 1.0 / std::max(1.0, std::ceil(largest));
        const double smallest = full / std::ldexp(1.0, options_.maxHalvings);
        double t = 0.0;
        double dt = full;
        std::vector<double> trial(target.size());
        Outcome last = Outcome::success();
        while (t < 1.0) {
            const double next = std::min(1.0, t + dt);
            for (std::size_t d = 0; d < target.size(); ++d)
                trial[d] = next >= 1.0 ? target[d] : start[d] + next * (target[d] - start[d]);
            ++substeps;
            const bool finest = dt <= smallest * 1.000001;
            last = attempt(trial, finest);
            if (last.ok()) {
                t = next;
                dt = std::min(full, 2.0 * dt);
                continue;
            }
            restore();
            dt *= 0.5;
            if (dt < smallest * 0.999999) return last;
        }
        return Outcome::success();
    }

    /// After a gap: a direct solve at `target` from the last good state, else a
    /// continuation from the drawn configuration (both ways round for angle coordinates),
    /// keeping the branch (determinant signs).
    Outcome restart(const std::vector<double>& target, int& substeps)
    {
        const std::vector<double> savedX = x_;
        const std::vector<BodyState> savedGood = good_;
        const std::vector<int> savedSigns = detSigns_;
        const auto backToSaved = [&] {
            x_ = savedX;
            good_ = savedGood;
            detSigns_ = savedSigns;
            restore();
        };
        // Direct solves, from the last good state and from the drawing (each with its branch).
        ++substeps;
        data_.bodies = good_;
        const Outcome fromGood = restartAt(target);
        if (fromGood.ok()) return fromGood;
        ++substeps;
        good_ = drawn_;
        detSigns_ = drawnSigns_;
        data_.bodies = drawn_;
        const Outcome fromDrawn = restartAt(target);
        if (fromDrawn.ok()) return fromDrawn;
        backToSaved();
        // Both proved that the target has no solution (a closed form's negative discriminant;
        // a Newton solve that stalls, measure kNewtonResidual, proves nothing far from its
        // start): the target cannot be assembled.
        const auto proven = [](const Outcome& o) {
            return o.status == StepStatus::cannotAssemble && o.measureName != kNewtonResidual;
        };
        if (proven(fromGood) && proven(fromDrawn)) return fromGood;
        const Outcome outcome = fromGood;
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
            x_ = drawnX_;
            good_ = drawn_;
            detSigns_ = drawnSigns_;
            restore();
            const Outcome reached = continueTo(equivalent, substeps);
            if (reached.ok()) {
                x_ = target;  // the same configuration: angle residuals are wrapped
                return reached;
            }
            backToSaved();
        }
        return outcome;
    }

    /// A direct solve at `x` from the current state, accepted if it keeps the branch: the
    /// determinant signs of the numeric groups (invariant along any regular path; elbow
    /// orientations are not, in groups larger than a dyad).
    Outcome restartAt(const std::vector<double>& x)
    {
        const Outcome solved = solvePositions(mechanism_, plan_, data_, x);
        if (!solved.ok()) return solved;
        std::vector<int> signs(plan_.groups.size(), 0);
        recordDeterminants(signs);
        for (std::size_t g = 0; g < signs.size(); ++g)
            if (signs[g] != 0 && detSigns_[g] != 0 && signs[g] != detSigns_[g])
                return Outcome{StepStatus::branchJump, plan_.groups[g].label(mechanism_), "position",
                               "determinant sign", static_cast<double>(signs[g])};
        x_ = x;
        good_ = data_.bodies;
        detSigns_ = signs;
        return Outcome::success();
    }

    void recordDeterminants(std::vector<int>& signs) const
    {
        // Only numeric groups, and only where the sign is meaningful (not singular).
        for (std::size_t g = 0; g < plan_.groups.size(); ++g) {
            const auto& lu = data_.groups[g].lu;
            const bool known = plan_.groups[g].solver == SolverKind::numeric &&
                               reciprocalCondition(lu, data_.groups[g].jacobian) >= kSingularRcond;
            signs[g] = known ? sign(lu.determinant()) : 0;
        }
    }

    /// Scaled distance between two states of the moving bodies (phi × L).
    double distance(std::span<const BodyState> a, std::span<const BodyState> b) const
    {
        double sum = 0.0;
        const double length = mechanism_.lengthScale();
        for (std::size_t l = 1; l < a.size(); ++l) {
            sum += (a[l].r - b[l].r).squaredNorm();
            const double dphi = length * (a[l].phi - b[l].phi);
            sum += dphi * dphi;
        }
        return std::sqrt(sum);
    }

    /// One sub-step from the good state to coordinates `x`.
    Outcome attempt(const std::vector<double>& x, bool finest)
    {
        // Predictor: the velocity solve at unit time for the rates Δx gives dq = (dq/dx)Δx.
        std::vector<double> delta(x.size());
        for (std::size_t d = 0; d < x.size(); ++d) delta[d] = x[d] - x_[d];
        if (solveVelocities(mechanism_, plan_, data_, delta).ok()) {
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

        Outcome outcome = solvePositions(mechanism_, plan_, data_, x);
        if (!outcome.ok()) return outcome;

        // A numeric group's determinant changing sign: a singularity was crossed.
        std::vector<int> signs(plan_.groups.size(), 0);
        recordDeterminants(signs);
        for (std::size_t g = 0; g < plan_.groups.size(); ++g) {
            if (signs[g] != 0 && detSigns_[g] != 0 && signs[g] != detSigns_[g]) {
                return Outcome{StepStatus::singular, plan_.groups[g].label(mechanism_), "position",
                               "determinant sign change",
                               reciprocalCondition(data_.groups[g].lu, data_.groups[g].jacobian)};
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
        detSigns_ = signs;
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
    Data data_;
    std::vector<std::vector<Elbow>> elbows_;
    std::vector<int> detSigns_;
    std::vector<double> x_;
    std::vector<double> maxStep_;
    std::vector<BodyState> good_, predicted_, drawn_;
    std::vector<double> drawnX_;
    std::vector<int> drawnSigns_;
    bool gap_ = false;  ///< the previous step failed
    StepStatus lastFailure_ = StepStatus::ok;
};

void zeroRates(std::vector<BodyState>& bodies)
{
    for (BodyState& b : bodies) {
        b.v = Vec2::Zero();
        b.omega = 0.0;
        b.a = Vec2::Zero();
        b.alpha = 0.0;
    }
}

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
    result.steps.reserve(static_cast<std::size_t>(motion.steps));
    std::vector<double> target(drivers);
    for (int k = 0; k < motion.steps; ++k) {
        SweepStep step;
        step.x.resize(drivers);
        step.xd.resize(drivers);
        step.xdd.resize(drivers);
        for (std::size_t d = 0; d < drivers; ++d) {
            step.x[d] = motion.coordinate(d, k);
            step.xd[d] = motion.drivers[d].speed;
            step.xdd[d] = motion.drivers[d].acceleration;
            target[d] = step.x[d] + turns[d];
        }
        step.outcome = continuation.advance(target, step.substeps);
        if (k == 0) step.outcome = continuation.startOnDrawnAssembly(target, step.outcome);
        const bool positioned = step.outcome.ok();
        step.reached = continuation.coordinates();
        for (std::size_t d = 0; d < drivers; ++d) step.reached[d] -= turns[d];

        Outcome rates = solveRates(mechanism, plan, data, step.xd, step.xdd);
        if (!rates.ok()) zeroRates(data.bodies);
        if (positioned && !rates.ok()) step.outcome = rates;
        data.x = step.reached;
        data.xd = step.xd;
        data.xdd = step.xdd;

        if (!step.outcome.ok()) ++result.failures;
        if (options.storeBodies) step.bodies = data.bodies;
        if (options.onStep) options.onStep(k, data, step.outcome);
        result.steps.push_back(std::move(step));
    }
    return result;
}

}  // namespace dyad
