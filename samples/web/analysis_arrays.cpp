#include "analysis_arrays.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <span>

namespace dyad::web {

namespace {

constexpr double kNotComputed = std::numeric_limits<double>::quiet_NaN();

double valueOr(std::optional<double> value) { return value && std::isfinite(*value) ? *value : kNotComputed; }

/// The moving link a point is reported on, or nullopt for a point of ground only.
std::optional<LinkId> carrier(const Mechanism& m, PointId p)
{
    for (std::uint32_t l = 1; l < m.links().size(); ++l)
        if (m.links()[l].hasPoint(p)) return LinkId{l};
    return std::nullopt;
}

void appendLinks(const Mechanism& m, bool ok, std::span<const BodyState> bodies, std::vector<double>& out)
{
    for (std::uint32_t l = 0; l < m.links().size(); ++l) {
        if (!ok || l == 0) {
            out.insert(out.end(), kLinkValues, l == 0 ? 0.0 : kNotComputed);
            continue;
        }
        const BodyState& b = bodies[l];
        for (double v :
             {b.r.x(), b.r.y(), m.links()[l].theta0 + b.phi, b.v.x(), b.v.y(), b.omega, b.a.x(), b.a.y(), b.alpha})
            out.push_back(v);
    }
}

void appendPoints(const Mechanism& m, const std::vector<std::optional<LinkId>>& carriers, bool ok,
                  std::span<const BodyState> bodies, std::vector<double>& out)
{
    for (std::uint32_t p = 0; p < m.points().size(); ++p) {
        if (!ok) {
            out.insert(out.end(), kPointValues, kNotComputed);
            continue;
        }
        if (!carriers[p]) {
            const Vec2 fixed = m.points()[p].position;
            for (double v : {fixed.x(), fixed.y(), 0.0, 0.0, 0.0, 0.0}) out.push_back(v);
            continue;
        }
        const BodyState& b = bodies[carriers[p]->index()];
        const Vec2 local = m.local(*carriers[p], PointId{p});
        const Vec2 position = b.position(local), velocity = b.velocity(local), acceleration = b.acceleration(local);
        for (double v : {position.x(), position.y(), velocity.x(), velocity.y(), acceleration.x(), acceleration.y()})
            out.push_back(v);
    }
}

void appendForces(const Mechanism& m, const AnalysisStep& step, std::size_t set, SetArrays& out)
{
    const std::size_t n = out.actuators.size();
    if (step.forces.size() <= set) {
        out.status.push_back(-1);
        out.problems.emplace_back();
        out.efforts.insert(out.efforts.end(), n, kNotComputed);
        out.rateRatios.insert(out.rateRatios.end(), n, kNotComputed);
        out.reactions.insert(out.reactions.end(), m.joints().size() * kReactionValues, kNotComputed);
        out.virtualPowerResidual.push_back(kNotComputed);
        return;
    }
    const ForceStep& f = step.forces[set];
    out.status.push_back(static_cast<std::int32_t>(f.outcome.status));
    out.problems.push_back(f.outcome.ok() ? std::string() : describe(f.outcome));
    for (std::size_t k = 0; k < n; ++k) {
        out.efforts.push_back(k < f.efforts.size() ? valueOr(f.efforts[k]) : kNotComputed);
        out.rateRatios.push_back(n == 1 && k < f.rateRatios.size() ? valueOr(f.rateRatios[k]) : kNotComputed);
    }
    const bool solved = f.outcome.ok();
    for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
        if (!solved || j >= f.reactions.size()) {
            out.reactions.insert(out.reactions.end(), kReactionValues, kNotComputed);
            continue;
        }
        const JointReaction& r = f.reactions[j];
        for (double v : {r.force.x(), r.force.y(), r.normal, r.moment}) out.reactions.push_back(valueOr(v));
    }
    bool converted = set > 0;
    for (const auto& c : f.convertedEfforts) converted = converted && c.has_value();
    out.virtualPowerResidual.push_back(converted ? valueOr(f.virtualPowerResidual) : kNotComputed);
}

std::vector<std::optional<LinkId>> pointCarriers(const Mechanism& m)
{
    std::vector<std::optional<LinkId>> carriers;
    for (std::uint32_t p = 0; p < m.points().size(); ++p) carriers.push_back(carrier(m, PointId{p}));
    return carriers;
}

}  // namespace

AnalysisArrays toArrays(const Mechanism& m, const Analysis& analysis)
{
    AnalysisArrays a;
    a.steps = analysis.steps.size();
    a.dof = m.motion().drivers.size();
    a.links = m.links().size();
    a.points = m.points().size();
    a.joints = m.joints().size();
    const std::vector<std::optional<LinkId>> carriers = pointCarriers(m);
    for (std::size_t s = 0; s < analysis.sets.size(); ++s) {
        SetArrays set;
        set.name = analysis.sets[s].name;
        for (ActuatorId id : analysis.sets[s].actuators) set.actuators.push_back(id.index());
        a.sets.push_back(std::move(set));
    }
    if (m.analysis() == AnalysisMode::kinematic) a.sets.clear();
    for (const AnalysisStep& step : analysis.steps) {
        for (std::size_t d = 0; d < a.dof; ++d)
            a.coordinates.push_back(d < step.coordinates.size() ? step.coordinates[d] : kNotComputed);
        a.kinematicStatus.push_back(static_cast<std::int32_t>(step.kinematics.status));
        a.kinematicProblems.push_back(step.kinematics.ok() ? std::string() : describe(step.kinematics));
        appendLinks(m, step.kinematics.ok(), step.bodies, a.linkValues);
        appendPoints(m, carriers, step.kinematics.ok(), step.bodies, a.pointValues);
        for (std::size_t s = 0; s < a.sets.size(); ++s) appendForces(m, step, s, a.sets[s]);
    }
    for (const PairComparison& p : analysis.pairs) {
        PairArrays pair;
        pair.first = static_cast<std::uint32_t>(p.first);
        pair.second = static_cast<std::uint32_t>(p.second);
        for (JointId j : p.predictedConditioning)
            pair.predictedConditioning.push_back(static_cast<std::int32_t>(j.index()));
        pair.maxDifference = p.maxDifference;
        pair.scale = p.scale;
        a.pairs.push_back(std::move(pair));
    }
    return a;
}

SweepArrays toArrays(const Mechanism& m, const SweepResult& sweep)
{
    SweepArrays a;
    a.steps = sweep.steps.size();
    for (const SweepStep& step : sweep.steps) {
        for (double x : step.x) a.coordinates.push_back(x);
        a.status.push_back(static_cast<std::int32_t>(step.outcome.status));
        appendLinks(m, step.outcome.ok(), step.bodies, a.linkValues);
    }
    return a;
}

void toArrays(const Program& program, const ProgramState& state, const Outcome& motion, const Outcome& forces,
              ProgramArrays& out)
{
    const Mechanism& m = program.mechanism();
    const Outputs& outputs = program.outputs();
    const bool moved = motion.ok();
    out.linkValues.clear();
    out.pointValues.clear();
    out.reactions.clear();
    out.efforts.clear();
    // Every body's motion is reported only when the program computes it (a reduced
    // program leaves the others at their last values).
    appendLinks(m, moved && outputs.allMotion, state.bodies(), out.linkValues);
    if (!outputs.angles)
        for (std::size_t l = 1; l < m.links().size(); ++l) out.linkValues[l * kLinkValues + 2] = kNotComputed;
    appendPoints(m, pointCarriers(m), moved && outputs.allMotion, state.bodies(), out.pointValues);
    const bool solved = moved && forces.ok() && program.computesForces();
    for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
        bool wanted = outputs.allReactions;
        for (JointId asked : outputs.reactionsAt) wanted = wanted || asked.index() == j;
        if (!solved || !wanted) {
            out.reactions.insert(out.reactions.end(), kReactionValues, kNotComputed);
            continue;
        }
        const JointReaction& r = state.reaction(JointId{j});
        for (double v : {r.force.x(), r.force.y(), r.normal, r.moment}) out.reactions.push_back(valueOr(v));
    }
    for (double e : state.efforts()) out.efforts.push_back(solved && outputs.efforts ? valueOr(e) : kNotComputed);
}

}  // namespace dyad::web
