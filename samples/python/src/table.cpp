#include "table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <span>
#include <stdexcept>
#include <string_view>

#include "dyad/assur/kinematics.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"

namespace dyad::python {

const Column* Table::find(const std::string& name) const
{
    for (const Column& c : columns)
        if (c.name == name) return &c;
    return nullptr;
}

namespace {

/// The moving link a point is reported on: the first moving link listing it (as the tool).
std::optional<LinkId> carrier(const Mechanism& m, PointId p)
{
    for (std::uint32_t l = 1; l < m.links().size(); ++l)
        if (m.links()[l].hasPoint(p)) return LinkId{l};
    return std::nullopt;
}

/// Adds columns (filled with NaN or empty text) and hands out their storage once all are added.
class Builder {
public:
    explicit Builder(std::size_t rows) { table_.rows = rows; }
    std::size_t number(std::string name)
    {
        table_.columns.push_back(Column{std::move(name), std::vector<double>(table_.rows, kMissing), {}, false});
        return table_.columns.size() - 1;
    }
    std::size_t text(std::string name)
    {
        table_.columns.push_back(Column{std::move(name), {}, std::vector<std::string>(table_.rows), true});
        return table_.columns.size() - 1;
    }
    double* numbers(std::size_t column) { return table_.columns[column].numbers.data(); }
    std::string* texts(std::size_t column) { return table_.columns[column].texts.data(); }
    Table take() { return std::move(table_); }

private:
    Table table_;
};

/// The columns every table starts with: the row's number (`first`: "step" or "index"), its
/// status and problem, and one column per driver coordinate (named by its actuator).
struct LeadColumns {
    std::size_t number = 0, status = 0, problem = 0;
    std::vector<std::size_t> coordinates;
};

LeadColumns leadColumns(Builder& builder, const Mechanism& m, std::span<const ActuatorId> drivers, const char* first)
{
    LeadColumns lead;
    lead.number = builder.number(first);
    lead.status = builder.text("status");
    lead.problem = builder.text("problem");
    for (ActuatorId a : drivers) lead.coordinates.push_back(builder.number(m.actuator(a).name));
    return lead;
}

/// The link and point columns, written row by row from a step's bodies.
class Kinematics {
public:
    /// Every link (L.theta only with `angles`) and point; with `links` false and `points`
    /// given, only the points marked there (by PointId).
    explicit Kinematics(const Mechanism& m, Builder& builder, bool links = true, bool angles = true,
                        const std::vector<bool>* points = nullptr)
        : m_(m), links_(links), angles_(angles)
    {
        for (std::uint32_t l = 1; links && l < m.links().size(); ++l)
            for (const char* q : {"x", "y", "theta", "vx", "vy", "omega", "ax", "ay", "alpha"})
                if (angles || std::string_view(q) != "theta")
                    indices_.push_back(builder.number(m.links()[l].name + "." + q));
        for (std::uint32_t p = 0; p < m.points().size(); ++p) {
            if (points != nullptr && !(*points)[p]) continue;
            const std::string& name = m.points()[p].name;
            for (const char* q : {"p_", "v_", "a_"}) {
                indices_.push_back(builder.number(q + name + ".x"));
                indices_.push_back(builder.number(q + name + ".y"));
            }
            const auto on = carrier(m, PointId{p});
            points_.push_back({on, on ? m.local(*on, PointId{p}) : m.points()[p].position});
        }
    }
    void bind(Builder& builder)
    {
        columns_.clear();
        for (std::size_t i : indices_) columns_.push_back(builder.numbers(i));
    }
    /// Row `k` from `bodies` (by LinkId); nothing (NaN stays) when it is null.
    void write(std::size_t k, const std::vector<BodyState>* bodies)
    {
        if (bodies != nullptr) write(k, std::span<const BodyState>(*bodies));
    }
    void write(std::size_t k, std::span<const BodyState> bodies)
    {
        std::size_t c = 0;
        const auto put = [&](double v) { columns_[c++][k] = cell(v); };
        for (std::uint32_t l = 1; links_ && l < m_.links().size(); ++l) {
            const BodyState& b = bodies[l];
            put(b.r.x());
            put(b.r.y());
            if (angles_) put(m_.links()[l].theta0 + b.phi);
            put(b.v.x());
            put(b.v.y());
            put(b.omega);
            put(b.a.x());
            put(b.a.y());
            put(b.alpha);
        }
        for (const PointColumns& p : points_) {
            if (!p.on) {
                put(p.local.x());
                put(p.local.y());
                for (int i = 0; i < 4; ++i) put(0.0);
                continue;
            }
            const BodyState& b = bodies[p.on->index()];
            const Vec2 r = b.position(p.local), v = b.velocity(p.local), a = b.acceleration(p.local);
            put(r.x());
            put(r.y());
            put(v.x());
            put(v.y());
            put(a.x());
            put(a.y());
        }
    }

private:
    struct PointColumns {
        std::optional<LinkId> on;  ///< the moving link it is reported on (none: a ground point)
        Vec2 local;                ///< local coordinates on it (a ground point: its position)
    };
    const Mechanism& m_;
    bool links_ = true, angles_ = true;
    std::vector<std::size_t> indices_;
    std::vector<double*> columns_;
    std::vector<PointColumns> points_;
};

/// The first outcome of a step that is not ok (the kinematics', else the first force set's).
const Outcome* firstProblem(const AnalysisStep& step)
{
    if (!step.kinematics.ok()) return &step.kinematics;
    for (const ForceStep& f : step.forces)
        if (!f.outcome.ok()) return &f.outcome;
    return nullptr;
}

/// J.fx, J.fy (J.fn, J.m) per joint, or only the joints marked in `joints` (by JointId).
void addReactionColumns(const Mechanism& m, const std::string& prefix, Builder& builder,
                        std::vector<std::size_t>& indices, const std::vector<bool>* joints = nullptr)
{
    for (std::size_t j = 0; j < m.joints().size(); ++j) {
        if (joints != nullptr && !(*joints)[j]) continue;
        const Joint& joint = m.joints()[j];
        indices.push_back(builder.number(prefix + joint.name + ".fx"));
        indices.push_back(builder.number(prefix + joint.name + ".fy"));
        if (joint.type != JointType::revolute) indices.push_back(builder.number(prefix + joint.name + ".fn"));
        if (joint.type == JointType::prismatic) indices.push_back(builder.number(prefix + joint.name + ".m"));
    }
}

void writeReactions(const Mechanism& m, std::span<const JointReaction> reactions, std::span<double* const> columns,
                    std::size_t k, const std::vector<bool>* joints = nullptr)
{
    std::size_t c = 0;
    for (std::size_t j = 0; j < m.joints().size(); ++j) {
        if (joints != nullptr && !(*joints)[j]) continue;
        const JointReaction& r = reactions[j];
        columns[c++][k] = cell(r.force.x());
        columns[c++][k] = cell(r.force.y());
        if (m.joints()[j].type != JointType::revolute) columns[c++][k] = cell(r.normal);
        if (m.joints()[j].type == JointType::prismatic) columns[c++][k] = cell(r.moment);
    }
}

std::vector<double*> storage(Builder& builder, std::span<const std::size_t> indices)
{
    std::vector<double*> columns;
    for (std::size_t i : indices) columns.push_back(builder.numbers(i));
    return columns;
}

/// The configurations of a batched evaluation: rows × dof values each, finite.
void checkInputs(std::span<const double> x, std::span<const double> xd, std::span<const double> xdd, std::size_t rows,
                 std::size_t dof)
{
    for (const auto& [values, name] : {std::pair{x, "x"}, std::pair{xd, "xd"}, std::pair{xdd, "xdd"}}) {
        if (values.size() != rows * dof)
            throw std::invalid_argument(
                fmt::format("evaluate: {} holds {} values, expected {} configurations × {} "
                            "coordinates = {}",
                            name, values.size(), rows, dof, rows * dof));
        for (std::size_t i = 0; i < values.size(); ++i)
            if (!std::isfinite(values[i]))
                throw std::invalid_argument(
                    fmt::format("evaluate: {}[{}, {}] is {}: coordinates and their rates must "
                                "be finite",
                                name, i / dof, i % dof, values[i]));
    }
}

}  // namespace

Table analysisTable(const Mechanism& m, const Analysis& analysis)
{
    const std::size_t rows = analysis.steps.size();
    const std::size_t dof = m.motion().drivers.size();
    Builder builder(rows);
    std::vector<ActuatorId> drivers;
    for (const Driver& d : m.motion().drivers) drivers.push_back(d.actuator);
    const auto [step, status, problem, coordinates] = leadColumns(builder, m, drivers, "step");
    Kinematics kinematics(m, builder);

    // Per actuator set: its columns, in the order documented in table.hpp.
    struct SetColumns {
        std::size_t status = 0;
        std::vector<std::size_t> effort, rateRatio, converted;
        std::vector<std::vector<std::size_t>> rates;  ///< [set actuator][motion driver]
        std::optional<std::size_t> rateConditioning, residual;
        std::vector<std::size_t> reactions;
    };
    std::vector<SetColumns> sets;
    const bool forces = m.analysis() != AnalysisMode::kinematic;
    for (std::size_t s = 0; forces && s < analysis.sets.size(); ++s) {
        const ActuatorSet& set = analysis.sets[s];
        const std::size_t n = set.actuators.size();
        SetColumns c;
        c.status = builder.text(set.name + ".status");
        for (std::size_t k = 0; k < n; ++k) {
            const std::string prefix = n == 1 ? set.name : set.name + "." + m.actuator(set.actuators[k]).name;
            c.effort.push_back(builder.number(prefix + ".effort"));
            if (n == 1)
                c.rateRatio.push_back(builder.number(prefix + ".rate_ratio"));
            else {
                c.rates.emplace_back();
                for (std::size_t i = 0; i < dof; ++i)
                    c.rates.back().push_back(builder.number(
                        fmt::format("{}.rate[{}]", prefix, m.actuator(analysis.motionPlan.actuators.at(i)).name)));
            }
            if (s > 0) c.converted.push_back(builder.number(prefix + ".converted_effort"));
        }
        if (n > 1) c.rateConditioning = builder.number(set.name + ".rate_conditioning");
        if (s > 0) c.residual = builder.number(set.name + ".virtual_power_residual");
        addReactionColumns(m, set.name + ".", builder, c.reactions);
        sets.push_back(std::move(c));
    }

    kinematics.bind(builder);
    for (std::size_t k = 0; k < rows; ++k) {
        const AnalysisStep& a = analysis.steps[k];
        builder.numbers(step)[k] = static_cast<double>(k);
        const Outcome* first = firstProblem(a);
        builder.texts(status)[k] = first ? std::string(toString(first->status)) : "ok";
        if (first) builder.texts(problem)[k] = describe(*first);
        for (std::size_t d = 0; d < dof && d < a.coordinates.size(); ++d)
            builder.numbers(coordinates[d])[k] = cell(a.coordinates[d]);
        if (a.kinematics.ok()) kinematics.write(k, a.bodies);
        for (std::size_t s = 0; s < sets.size() && s < a.forces.size(); ++s) {
            const ForceStep& f = a.forces[s];
            const SetColumns& c = sets[s];
            builder.texts(c.status)[k] = std::string(toString(f.outcome.status));
            for (std::size_t i = 0; i < c.effort.size(); ++i) {
                if (i < f.efforts.size()) builder.numbers(c.effort[i])[k] = cell(f.efforts[i]);
                if (!c.rateRatio.empty() && i < f.rateRatios.size())
                    builder.numbers(c.rateRatio[i])[k] = cell(f.rateRatios[i]);
                for (std::size_t d = 0; !c.rates.empty() && d < c.rates[i].size(); ++d)
                    if (i * dof + d < f.rates.size()) builder.numbers(c.rates[i][d])[k] = cell(f.rates[i * dof + d]);
                if (!c.converted.empty() && i < f.convertedEfforts.size())
                    builder.numbers(c.converted[i])[k] = cell(f.convertedEfforts[i]);
            }
            if (c.rateConditioning && !f.rates.empty())
                builder.numbers(*c.rateConditioning)[k] = cell(f.rateConditioning);
            if (c.residual &&
                std::all_of(f.convertedEfforts.begin(), f.convertedEfforts.end(), [](const auto& e) { return e; }))
                builder.numbers(*c.residual)[k] = cell(f.virtualPowerResidual);
            if (f.outcome.ok() && f.reactions.size() == m.joints().size())
                writeReactions(m, f.reactions, storage(builder, c.reactions), k);
        }
    }
    return builder.take();
}

Table sweepTable(const Mechanism& m, const Plan& plan, const SweepResult& sweep)
{
    const std::size_t rows = sweep.steps.size();
    Builder builder(rows);
    const auto [step, status, problem, coordinates] = leadColumns(builder, m, plan.actuators, "step");
    Kinematics kinematics(m, builder);
    kinematics.bind(builder);
    for (std::size_t k = 0; k < rows; ++k) {
        const SweepStep& s = sweep.steps[k];
        builder.numbers(step)[k] = static_cast<double>(k);
        builder.texts(status)[k] = std::string(toString(s.outcome.status));
        if (!s.outcome.ok()) builder.texts(problem)[k] = describe(s.outcome);
        for (std::size_t d = 0; d < coordinates.size() && d < s.x.size(); ++d)
            builder.numbers(coordinates[d])[k] = cell(s.x[d]);
        const bool solved = s.outcome.ok() && s.bodies.size() == m.links().size();
        kinematics.write(k, solved ? &s.bodies : nullptr);
    }
    return builder.take();
}

Table evaluateTable(const Mechanism& m, const Plan& plan, std::span<const double> x, std::span<const double> xd,
                    std::span<const double> xdd, std::size_t rows)
{
    const std::size_t dof = plan.actuators.size();
    checkInputs(x, xd, xdd, rows, dof);
    Builder builder(rows);
    const auto [index, status, problem, coordinates] = leadColumns(builder, m, plan.actuators, "index");
    Kinematics kinematics(m, builder);
    const bool forces = m.analysis() != AnalysisMode::kinematic;
    std::vector<std::size_t> efforts, reactions;
    if (forces) {
        for (ActuatorId a : plan.actuators) efforts.push_back(builder.number(m.actuator(a).name + ".effort"));
        addReactionColumns(m, "", builder, reactions);
    }
    kinematics.bind(builder);
    const std::vector<double*> effortColumns = storage(builder, efforts);
    const std::vector<double*> reactionColumns = storage(builder, reactions);
    double* indexColumn = builder.numbers(index);
    std::string* statusColumn = builder.texts(status);
    std::string* problemColumn = builder.texts(problem);

    Data data(m, plan);
    const Program forceProgram = compile(m, plan);
    ProgramState forceState(forceProgram);
    // A numeric group converges from the current state: after a failure, start the next
    // configuration from the last one solved (closed forms need no start).
    const bool numeric = std::any_of(plan.groups.begin(), plan.groups.end(),
                                     [](const Group& g) { return g.solver == SolverKind::numeric; });
    std::vector<BodyState> lastGood = numeric ? data.bodies : std::vector<BodyState>{};
    for (std::size_t k = 0; k < rows; ++k) {
        indexColumn[k] = static_cast<double>(k);
        for (std::size_t d = 0; d < dof; ++d) builder.numbers(coordinates[d])[k] = x[k * dof + d];
        Outcome outcome = solveKinematics(m, plan, data, x.subspan(k * dof, dof), xd.subspan(k * dof, dof),
                                          xdd.subspan(k * dof, dof));
        if (!outcome.ok()) {
            statusColumn[k] = std::string(toString(outcome.status));
            problemColumn[k] = describe(outcome);
            if (numeric) data.bodies = lastGood;
            continue;
        }
        if (numeric) lastGood = data.bodies;
        kinematics.write(k, &data.bodies);
        if (forces) {
            outcome = solveForces(forceProgram, forceState, data.bodies);
            statusColumn[k] = std::string(toString(outcome.status));
            if (!outcome.ok()) {
                problemColumn[k] = describe(outcome);
                continue;
            }
            for (std::size_t a = 0; a < efforts.size(); ++a) effortColumns[a][k] = cell(forceState.efforts()[a]);
            writeReactions(m, forceState.reactions(), reactionColumns, k);
        }
        else
            statusColumn[k] = "ok";
    }
    return builder.take();
}

Table programTable(const Program& program, std::span<const PointId> points, std::span<const double> x,
                   std::span<const double> xd, std::span<const double> xdd, std::size_t rows)
{
    const Mechanism& m = program.mechanism();
    const Plan& plan = program.plan();
    const Outputs& outputs = program.outputs();
    const std::size_t dof = plan.actuators.size();
    checkInputs(x, xd, xdd, rows, dof);
    Builder builder(rows);
    const auto [index, status, problem, coordinates] = leadColumns(builder, m, plan.actuators, "index");
    std::vector<bool> pointsWanted(m.points().size(), false);
    for (PointId p : points) pointsWanted.at(p.index()) = true;
    Kinematics kinematics(m, builder, outputs.allMotion, outputs.angles, outputs.allMotion ? nullptr : &pointsWanted);
    const bool forces = program.computesForces();
    std::vector<bool> jointsWanted(m.joints().size(), outputs.allReactions);
    for (JointId j : outputs.reactionsAt) jointsWanted.at(j.index()) = true;
    std::vector<std::size_t> efforts, reactions;
    if (forces) {
        if (outputs.efforts)
            for (ActuatorId a : plan.actuators) efforts.push_back(builder.number(m.actuator(a).name + ".effort"));
        addReactionColumns(m, "", builder, reactions, &jointsWanted);
    }
    kinematics.bind(builder);
    const std::vector<double*> effortColumns = storage(builder, efforts);
    const std::vector<double*> reactionColumns = storage(builder, reactions);
    double* indexColumn = builder.numbers(index);
    std::string* statusColumn = builder.texts(status);
    std::string* problemColumn = builder.texts(problem);

    ProgramState state(program);
    // As evaluateTable: after a failure, a numeric group (or a kernel that may hand its
    // configuration to the numeric solve) starts the next configuration from the last one
    // solved.
    bool numeric = false;
    for (std::size_t g = 0; g < plan.groups.size(); ++g)
        numeric =
            numeric || (program.runsForward(g) &&
                        (program.kernel(g) == KernelKind::numeric || program.kernel(g) == KernelKind::triad ||
                         program.kernel(g) == KernelKind::drivenDyad || program.kernel(g) == KernelKind::cylinderRRR ||
                         program.kernel(g) == KernelKind::cylinderDyad));
    std::optional<ProgramState> lastGood;
    if (numeric) lastGood = state;
    for (std::size_t k = 0; k < rows; ++k) {
        indexColumn[k] = static_cast<double>(k);
        for (std::size_t d = 0; d < dof; ++d) builder.numbers(coordinates[d])[k] = x[k * dof + d];
        Outcome outcome =
            solveMotion(program, state, x.subspan(k * dof, dof), xd.subspan(k * dof, dof), xdd.subspan(k * dof, dof));
        if (!outcome.ok()) {
            statusColumn[k] = std::string(toString(outcome.status));
            problemColumn[k] = describe(outcome);
            if (numeric) state = *lastGood;
            continue;
        }
        if (numeric) *lastGood = state;
        kinematics.write(k, state.bodies());
        if (forces) {
            outcome = solveForces(program, state);
            statusColumn[k] = std::string(toString(outcome.status));
            if (!outcome.ok()) {
                problemColumn[k] = describe(outcome);
                continue;
            }
            for (std::size_t a = 0; a < efforts.size(); ++a) effortColumns[a][k] = cell(state.efforts()[a]);
            writeReactions(m, state.reactions(), reactionColumns, k, &jointsWanted);
        }
        else
            statusColumn[k] = "ok";
    }
    return builder.take();
}

std::vector<PairRow> pairRows(const Mechanism& m, const Analysis& analysis)
{
    std::vector<PairRow> rows;
    for (const PairComparison& pair : analysis.pairs) {
        PairRow row;
        row.first = analysis.sets.at(pair.first).name;
        row.second = analysis.sets.at(pair.second).name;
        for (JointId j : pair.predictedConditioning) row.predicted.push_back(m.joint(j).name);
        for (std::size_t j = 0; j < m.joints().size() && j < pair.maxDifference.size(); ++j) {
            row.joints.push_back(m.joints()[j].name);
            row.maxDifference.push_back(cell(pair.maxDifference[j]));
        }
        row.scale = pair.scale;
        rows.push_back(std::move(row));
    }
    return rows;
}

Summary summarize(const Mechanism& m, const Analysis& analysis)
{
    Summary summary;
    summary.steps = analysis.steps.size();
    summary.status = "ok";
    for (const AnalysisStep& step : analysis.steps) {
        if (!step.kinematics.ok()) ++summary.failedSteps;
        if (const Outcome* first = firstProblem(step); first && summary.problem.empty()) {
            summary.status = std::string(toString(first->status));
            summary.problem = describe(*first);
        }
    }
    const auto peak = [](double& to, double value) {
        if (!std::isfinite(value)) return;
        to = std::isnan(to) ? std::abs(value) : std::max(to, std::abs(value));
    };
    if (m.analysis() == AnalysisMode::kinematic) return summary;
    for (std::size_t s = 0; s < analysis.sets.size(); ++s) {
        const ActuatorSet& set = analysis.sets[s];
        for (std::size_t k = 0; k < set.actuators.size(); ++k) {
            const std::string name =
                set.actuators.size() == 1 ? set.name : set.name + "." + m.actuator(set.actuators[k]).name;
            double effort = kMissing, dead = 0.0;
            for (const AnalysisStep& step : analysis.steps) {
                if (step.forces.size() <= s) continue;
                const ForceStep& f = step.forces[s];
                if (f.outcome.status == StepStatus::deadPoint) dead += 1.0;
                if (f.outcome.ok() && k < f.efforts.size()) peak(effort, cell(f.efforts[k]));
            }
            summary.names.push_back("peak_effort." + name);
            summary.values.push_back(effort);
            summary.names.push_back("dead_points." + name);
            summary.values.push_back(dead);
        }
    }
    for (std::size_t j = 0; j < m.joints().size(); ++j) {
        double force = kMissing;
        for (const AnalysisStep& step : analysis.steps)
            for (const ForceStep& f : step.forces)
                if (f.outcome.ok() && j < f.reactions.size()) peak(force, f.reactions[j].force.norm());
        summary.names.push_back("peak_reaction." + m.joints()[j].name);
        summary.values.push_back(force);
    }
    return summary;
}

}  // namespace dyad::python
