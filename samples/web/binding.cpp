// The JavaScript binding of the engine (embind): load a model, decompose it, its
// conditioning joints and the pair rule, the motion's sweep, the whole analysis and the
// compiled program (one configuration at a time, continuing from the last one). Numbers
// come back as typed arrays (Float64Array, Int32Array; NaN where a value was not computed),
// structure as plain objects of names and indices. Bad input is a value
// ({ok: false, error: {message, file, line, column, element, problem}}), never an
// exception; misuse (an index out of range, a wrong argument type) throws a JavaScript
// RangeError or TypeError with an exact message. Documented in docs/web.md.
#include <emscripten/bind.h>
#include <fmt/format.h>
#include <emscripten/val.h>

#include <cstdint>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis_arrays.hpp"
#include "dyad/assur/conditioning.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "dyad/dynamics/program.hpp"

namespace dyad::web {

namespace {

using emscripten::val;

template <class T>
val typedArray(const std::vector<T>& values)
{
    // A view of the module's memory, copied (slice) so that it outlives the vector.
    return val(emscripten::typed_memory_view(values.size(), values.data())).call<val>("slice");
}

template <class Id>
val indexArray(const std::vector<Id>& ids)
{
    std::vector<std::int32_t> indices;
    for (Id id : ids) indices.push_back(static_cast<std::int32_t>(id.index()));
    return typedArray(indices);
}

[[noreturn]] void throwJs(const char* type, const std::string& message) { val::global(type).new_(message).throw_(); }

val errorValue(const ModelError& e)
{
    val error = val::object();
    error.set("message", std::string(e.what()));
    error.set("file", e.where().file);
    error.set("line", e.where().line);
    error.set("column", e.where().column);
    error.set("element", e.element());
    error.set("problem", e.problem());
    val result = val::object();
    result.set("ok", false);
    result.set("error", error);
    return result;
}

val success(const char* key, val value)
{
    val result = val::object();
    result.set("ok", true);
    result.set(key, std::move(value));
    return result;
}

/// Runs `body`, turning a ModelError into an error value and any other exception (misuse
/// detected inside the engine: std::invalid_argument, std::out_of_range) into a JS Error.
template <class Body>
val guarded(Body body)
{
    std::string misuse;
    try {
        return body();
    }
    catch (const ModelError& e) {
        return errorValue(e);
    }
    catch (const std::exception& e) {
        misuse = e.what();
    }
    throwJs("Error", misuse);
}

std::string angularOrLinear(const Actuator& a, const char* angular, const char* linear)
{
    const bool isAngular =
        a.type == ActuatorType::angle || a.type == ActuatorType::orientation || a.type == ActuatorType::torque;
    return isAngular ? angular : linear;
}

val planValue(const Mechanism& m, const Plan& plan)
{
    val groups = val::array();
    for (const Group& g : plan.groups) {
        val group = val::object();
        group.set("kind", std::string(toString(g.kind)));
        group.set("name", groupName(g));
        group.set("label", groupLabel(m, g));
        // As the tool's JSON: null for a group that holds a driver (no Assur class).
        group.set("assurClass", g.assurClass > 0 ? val(g.assurClass) : val::null());
        group.set("solver", std::string(toString(g.solver)));
        group.set("branch", g.branch);
        group.set("links", indexArray(g.links));
        group.set("internalJoints", indexArray(g.internalJoints));
        group.set("externalJoints", indexArray(g.externalJoints));
        group.set("drivers", indexArray(g.drivers));
        std::vector<std::int32_t> depends(g.dependsOn.begin(), g.dependsOn.end());
        group.set("dependsOn", typedArray(depends));
        groups.call<void>("push", group);
    }
    val result = val::object();
    result.set("method", std::string(toString(plan.method)));
    result.set("actuators", indexArray(plan.actuators));
    result.set("groups", groups);
    return result;
}

val conditioningValue(const ConditioningSet& set)
{
    val result = val::object();
    result.set("actuators", indexArray(set.actuators));
    result.set("actedLinks", indexArray(set.actedLinks));
    result.set("conditioning", indexArray(set.conditioning));
    result.set("nonConditioning", indexArray(set.nonConditioning));
    return result;
}

val vec2(const Vec2& v)
{
    val a = val::array();
    a.call<void>("push", v.x());
    a.call<void>("push", v.y());
    return a;
}

val pointIndices(const std::vector<PointId>& ids)
{
    val a = val::array();
    for (PointId p : ids) a.call<void>("push", p.index());
    return a;
}

std::vector<ActuatorId> actuatorList(const Mechanism& m, const val& indices)
{
    if (!indices.isArray()) throwJs("TypeError", "actuators: expected an array of actuator indices");
    const auto n = indices["length"].as<unsigned>();
    std::vector<ActuatorId> ids;
    for (unsigned k = 0; k < n; ++k) {
        const val item = indices[k];
        if (!item.isNumber()) throwJs("TypeError", "actuators: expected an array of actuator indices");
        const double index = item.as<double>();
        if (!(index >= 0 && index < static_cast<double>(m.actuators().size())) ||
            index != static_cast<double>(static_cast<std::uint32_t>(index)))
            throwJs("RangeError", fmt::format("actuator index {} out of range (the model has {} actuators)", index,
                                              m.actuators().size()));
        ids.push_back(ActuatorId{static_cast<std::uint32_t>(index)});
    }
    return ids;
}

/// The names of the step statuses, by their number in the status arrays.
val statusNames()
{
    val names = val::array();
    for (StepStatus s : {StepStatus::ok, StepStatus::cannotAssemble, StepStatus::singular, StepStatus::deadPoint,
                         StepStatus::noConvergence, StepStatus::branchJump})
        names.call<void>("push", std::string(toString(s)));
    return names;
}

/// Driver values from JavaScript: a number, an array or a typed array of numbers. Their
/// count and finiteness are checked by the library (its message becomes the exception's).
std::vector<double> driverValues(const val& given, const char* what)
{
    const auto wrong = [&] {
        throwJs("TypeError", fmt::format("evaluate: {}: expected a number or an array of numbers", what));
    };
    if (given.isNumber()) return {given.as<double>()};
    if (!given.isArray() && !val::global("ArrayBuffer").call<bool>("isView", given)) wrong();
    const auto n = given["length"].as<unsigned>();
    std::vector<double> values;
    for (unsigned k = 0; k < n; ++k) {
        const val item = given[k];
        if (!item.isNumber()) wrong();
        values.push_back(item.as<double>());
    }
    return values;
}

}  // namespace

/// The evaluation state of one program (its bodies start at the drawn configuration) and
/// the last evaluation's outcomes. After a configuration that cannot be assembled, a program
/// with a numeric group goes back to the last configuration solved, so that the next one
/// starts from there (as Program.evaluate of the Python module does).
class StateHandle {
public:
    StateHandle(const Program& program, bool numeric) : state(program)
    {
        if (numeric) lastGood = state;
    }
    [[nodiscard]] std::string programName() const { return state.programName(); }
    void reset()
    {
        state.reset();
        if (lastGood) *lastGood = state;
        motion = forces = Outcome::success();
        evaluated = false;
    }

    ProgramState state;
    std::optional<ProgramState> lastGood;
    Outcome motion, forces;
    bool evaluated = false;
};

/// A compiled program (Model.compile) with its own state: evaluate(x, xd, xdd) continues
/// from the configuration it solved last.
class ProgramHandle {
public:
    ProgramHandle(std::uint64_t model, Program program, std::string outputs)
        : model_(model),
          program_(std::move(program)),
          outputs_(std::move(outputs)),
          numeric_(hasNumericGroup(program_)),
          own_(program_, numeric_)
    {
    }

    [[nodiscard]] std::string name() const { return program_.name(); }
    [[nodiscard]] std::string outputs() const { return outputs_; }
    [[nodiscard]] std::size_t dof() const { return program_.plan().actuators.size(); }
    [[nodiscard]] val actuators() const { return indexArray(program_.plan().actuators); }
    [[nodiscard]] bool computesForces() const { return program_.computesForces(); }
    [[nodiscard]] val kernels() const
    {
        val kinds = val::array();
        for (std::size_t g = 0; g < program_.plan().groups.size(); ++g)
            kinds.call<void>("push", std::string(toString(program_.kernel(g))));
        return kinds;
    }
    [[nodiscard]] StateHandle newState() const { return StateHandle(program_, numeric_); }
    void reset() { own_.reset(); }

    val evaluate(const val& x, const val& xd, const val& xdd, StateHandle& state)
    {
        const std::vector<double> xs = driverValues(x, "x");
        const std::vector<double> rates =
            xd.isUndefined() ? std::vector<double>(xs.size(), 0.0) : driverValues(xd, "xd");
        const std::vector<double> accelerations =
            xdd.isUndefined() ? std::vector<double>(xs.size(), 0.0) : driverValues(xdd, "xdd");
        return guarded([&] {
            state.motion = solveMotion(program_, state.state, xs, rates, accelerations);
            state.forces = state.motion.ok() ? solveForces(program_, state.state) : state.motion;
            state.evaluated = true;
            val result = resultValue(state);
            if (state.lastGood) {
                if (state.motion.ok())
                    *state.lastGood = state.state;
                else
                    state.state = *state.lastGood;
            }
            return result;
        });
    }
    val evaluateOwn(const val& x, const val& xd, const val& xdd) { return evaluate(x, xd, xdd, own_); }

    /// The forces of this program's plan in the configuration `motion` solved last (its
    /// own state): e.g. the reactions under another actuator for the same motion.
    val forces(const ProgramHandle& motion)
    {
        if (motion.model_ != model_)
            throwJs("Error", fmt::format("forces: {} was compiled from another model than {}", motion.program_.name(),
                                         program_.name()));
        if (!motion.own_.evaluated)
            throwJs("Error", fmt::format("forces: {} has not been evaluated yet", motion.program_.name()));
        return guarded([&] {
            own_.motion = motion.own_.motion;
            own_.forces =
                own_.motion.ok() ? solveForces(program_, own_.state, motion.own_.state.bodies()) : own_.motion;
            own_.evaluated = true;
            // The bodies reported are the motion's.
            ProgramArrays arrays;
            toArrays(program_, own_.state, own_.motion, own_.forces, arrays);
            ProgramArrays motionArrays;
            toArrays(motion.program_, motion.own_.state, motion.own_.motion, motion.own_.forces, motionArrays);
            return resultValue(own_, motionArrays.linkValues, motionArrays.pointValues, arrays.reactions,
                               arrays.efforts);
        });
    }

private:
    static bool hasNumericGroup(const Program& program)
    {
        for (std::size_t g = 0; g < program.plan().groups.size(); ++g)
            if (program.runsForward(g) && program.kernel(g) == KernelKind::numeric) return true;
        return false;
    }

    val resultValue(const StateHandle& state)
    {
        toArrays(program_, state.state, state.motion, state.forces, arrays_);
        return resultValue(state, arrays_.linkValues, arrays_.pointValues, arrays_.reactions, arrays_.efforts);
    }

    static val resultValue(const StateHandle& state, const std::vector<double>& links,
                           const std::vector<double>& points, const std::vector<double>& reactions,
                           const std::vector<double>& efforts)
    {
        const Outcome& failed = !state.motion.ok() ? state.motion : state.forces;
        val result = val::object();
        result.set("ok", failed.ok());
        result.set("status", static_cast<int>(failed.status));
        result.set("problem", failed.ok() ? std::string() : describe(failed));
        result.set("assembled", state.motion.ok());
        result.set("linkValues", typedArray(links));
        result.set("pointValues", typedArray(points));
        result.set("reactions", typedArray(reactions));
        result.set("efforts", typedArray(efforts));
        return result;
    }

    std::uint64_t model_;
    Program program_;
    std::string outputs_;
    bool numeric_;
    StateHandle own_;
    ProgramArrays arrays_;
};

/// The result of Model.analyze(): the analysis and its flat arrays.
class AnalysisResult {
public:
    AnalysisResult(Mechanism mechanism, Analysis analysis)
        : mechanism_(std::move(mechanism)), analysis_(std::move(analysis)), arrays_(toArrays(mechanism_, analysis_))
    {
    }

    [[nodiscard]] std::size_t steps() const { return arrays_.steps; }
    [[nodiscard]] std::size_t dof() const { return arrays_.dof; }
    [[nodiscard]] std::size_t setCount() const { return arrays_.sets.size(); }
    [[nodiscard]] std::size_t pairCount() const { return arrays_.pairs.size(); }
    [[nodiscard]] val coordinates() const { return typedArray(arrays_.coordinates); }
    [[nodiscard]] val kinematicStatus() const { return typedArray(arrays_.kinematicStatus); }
    [[nodiscard]] std::string kinematicProblem(double step) const
    {
        return arrays_.kinematicProblems[checked(step, arrays_.steps, "step", "steps")];
    }
    [[nodiscard]] val linkValues() const { return typedArray(arrays_.linkValues); }
    [[nodiscard]] val pointValues() const { return typedArray(arrays_.pointValues); }
    [[nodiscard]] val motionPlan() const { return planValue(mechanism_, analysis_.motionPlan); }

    [[nodiscard]] std::string setName(double s) const { return set(s).name; }
    [[nodiscard]] val setActuators(double s) const { return typedArray(set(s).actuators); }
    [[nodiscard]] val status(double s) const { return typedArray(set(s).status); }
    [[nodiscard]] std::string problem(double s, double step) const
    {
        return set(s).problems[checked(step, arrays_.steps, "step", "steps")];
    }
    [[nodiscard]] val efforts(double s) const { return typedArray(set(s).efforts); }
    [[nodiscard]] val rateRatios(double s) const { return typedArray(set(s).rateRatios); }
    [[nodiscard]] val reactions(double s) const { return typedArray(set(s).reactions); }
    [[nodiscard]] val virtualPowerResidual(double s) const { return typedArray(set(s).virtualPowerResidual); }
    [[nodiscard]] val plan(double s) const
    {
        return planValue(mechanism_, analysis_.forcePlans[checked(s, arrays_.sets.size(), "set", "actuator sets")]);
    }
    [[nodiscard]] val conditioning(double s) const
    {
        return conditioningValue(analysis_.conditioning[checked(s, arrays_.sets.size(), "set", "actuator sets")]);
    }
    [[nodiscard]] val pair(double p) const
    {
        const PairArrays& pair = arrays_.pairs[checked(p, arrays_.pairs.size(), "pair", "pairs")];
        val result = val::object();
        result.set("first", pair.first);
        result.set("second", pair.second);
        result.set("predictedConditioning", typedArray(pair.predictedConditioning));
        result.set("maxDifference", typedArray(pair.maxDifference));
        result.set("scale", pair.scale);
        return result;
    }

private:
    static std::size_t checked(double index, std::size_t size, const char* what, const char* plural)
    {
        if (!(index >= 0 && index < static_cast<double>(size)) ||
            index != static_cast<double>(static_cast<std::size_t>(index)))
            throwJs("RangeError",
                    fmt::format("{} index {} out of range (the analysis has {} {})", what, index, size, plural));
        return static_cast<std::size_t>(index);
    }
    [[nodiscard]] const SetArrays& set(double s) const
    {
        return arrays_.sets[checked(s, arrays_.sets.size(), "set", "actuator sets")];
    }

    Mechanism mechanism_;
    Analysis analysis_;
    AnalysisArrays arrays_;
};

/// A loaded model (immutable).
class Model {
public:
    explicit Model(Mechanism mechanism) : mechanism_(std::move(mechanism)), serial_(++models_) {}

    /// Names, drawn geometry and topology: everything a drawing needs besides the motion.
    [[nodiscard]] val structure() const
    {
        const Mechanism& m = mechanism_;
        val s = val::object();
        s.set("name", m.name());
        s.set("file", m.sourceFile());
        s.set("dof", m.mobility());
        s.set("analysis", std::string(toString(m.analysis())));
        s.set("lengthScale", m.lengthScale());
        s.set("gravity", vec2(m.gravity()));
        val points = val::array();
        for (const Point& p : m.points()) {
            val point = val::object();
            point.set("name", p.name);
            point.set("position", vec2(p.position));
            point.set("line", p.where.line);
            points.call<void>("push", point);
        }
        s.set("points", points);
        val links = val::array();
        for (const Link& l : m.links()) {
            val link = val::object();
            link.set("name", l.name);
            link.set("points", pointIndices(l.points));
            link.set("massive", l.mass.has_value());
            if (l.mass) {
                link.set("mass", l.mass->mass);
                link.set("com", vec2(l.mass->com));
            }
            link.set("origin", vec2(l.origin));
            link.set("theta0", l.theta0);
            link.set("line", l.where.line);
            links.call<void>("push", link);
        }
        s.set("links", links);
        val joints = val::array();
        for (const Joint& j : m.joints()) {
            val joint = val::object();
            joint.set("name", j.name);
            joint.set("type", std::string(toString(j.type)));
            val pair = val::array();
            pair.call<void>("push", j.links[0].index());
            pair.call<void>("push", j.links[1].index());
            joint.set("links", pair);
            joint.set("at", j.at.index());
            joint.set("axis", vec2(j.axis));
            joint.set("line", j.where.line);
            joints.call<void>("push", joint);
        }
        s.set("joints", joints);
        val actuators = val::array();
        for (const Actuator& a : m.actuators()) {
            val actuator = val::object();
            actuator.set("name", a.name);
            actuator.set("type", std::string(toString(a.type)));
            actuator.set("hasCoordinate", a.hasCoordinate());
            if (a.type == ActuatorType::angle || a.type == ActuatorType::slide) actuator.set("joint", a.joint.index());
            if (a.type == ActuatorType::orientation || a.type == ActuatorType::force || a.type == ActuatorType::torque)
                actuator.set("link", a.link.index());
            if (a.type == ActuatorType::distance) {
                actuator.set("points", pointIndices({a.points[0], a.points[1]}));
                val ends = val::array();
                ends.call<void>("push", a.links[0].index());
                ends.call<void>("push", a.links[1].index());
                actuator.set("links", ends);
            }
            if (a.type == ActuatorType::force) {
                actuator.set("at", a.at.index());
                actuator.set("directionMode", std::string(a.directionMode == DirectionMode::fixed   ? "fixed"
                                                          : a.directionMode == DirectionMode::along ? "along"
                                                                                                    : "normal_to"));
                actuator.set("direction", vec2(a.direction));
                if (a.directionMode != DirectionMode::fixed)
                    actuator.set("points", pointIndices({a.points[0], a.points[1]}));
            }
            actuator.set("coordinateUnit", angularOrLinear(a, "rad", "m"));
            actuator.set("effortUnit", angularOrLinear(a, "N·m", "N"));
            actuator.set("line", a.where.line);
            actuators.call<void>("push", actuator);
        }
        s.set("actuators", actuators);
        val drivers = val::array();
        for (const Driver& d : m.motion().drivers) {
            val driver = val::object();
            driver.set("actuator", d.actuator.index());
            driver.set("from", d.from);
            driver.set("to", d.to);
            driver.set("speed", d.speed);
            driver.set("acceleration", d.acceleration);
            drivers.call<void>("push", driver);
        }
        val motion = val::object();
        motion.set("drivers", drivers);
        motion.set("steps", m.motion().steps);
        s.set("motion", motion);
        return s;
    }

    /// {ok, plan} for the given actuator indices (their coordinates locked).
    [[nodiscard]] val decompose(const val& actuators) const
    {
        const std::vector<ActuatorId> ids = actuatorList(mechanism_, actuators);
        return guarded([&] { return success("plan", planValue(mechanism_, dyad::decompose(mechanism_, ids))); });
    }

    /// {ok, conditioning} of the plan of the given actuators.
    [[nodiscard]] val conditioning(const val& actuators) const
    {
        const std::vector<ActuatorId> ids = actuatorList(mechanism_, actuators);
        return guarded([&] {
            const Plan plan = dyad::decompose(mechanism_, ids);
            return success("conditioning", conditioningValue(dyad::conditioning(mechanism_, plan, ids)));
        });
    }

    /// {ok, joints}: the joints predicted to differ between actuators a and b (pair rule).
    [[nodiscard]] val pairConditioning(double a, double b) const
    {
        val pair = val::array();
        pair.call<void>("push", a);
        pair.call<void>("push", b);
        const std::vector<ActuatorId> ids = actuatorList(mechanism_, pair);
        return guarded([&] {
            const ActuatorId first[] = {ids[0]}, second[] = {ids[1]};
            const Plan planA = dyad::decompose(mechanism_, first), planB = dyad::decompose(mechanism_, second);
            return success("joints", indexArray(dyad::pairConditioning(mechanism_, planA, planB, ids[0], ids[1])));
        });
    }

    /// {ok, sweep: {coordinates, status, linkValues}}: the motion through its own plan
    /// (kinematics only), arrays laid out as in the analysis.
    [[nodiscard]] val sweep() const
    {
        return guarded([&] {
            std::vector<ActuatorId> drivers;
            for (const Driver& d : mechanism_.motion().drivers) drivers.push_back(d.actuator);
            const Plan plan = dyad::decompose(mechanism_, drivers);
            const SweepResult result = dyad::sweep(mechanism_, plan);
            const SweepArrays arrays = toArrays(mechanism_, result);
            val s = val::object();
            s.set("steps", arrays.steps);
            s.set("coordinates", typedArray(arrays.coordinates));
            s.set("status", typedArray(arrays.status));
            s.set("linkValues", typedArray(arrays.linkValues));
            return success("sweep", s);
        });
    }

    /// {ok, analysis}: every actuator under the same motion (dyad::analyze).
    [[nodiscard]] val analyze() const
    {
        return guarded([&] { return success("analysis", val(AnalysisResult(mechanism_, dyad::analyze(mechanism_)))); });
    }

    /// {ok, program}: the plan of the given actuators (default: the motion's drivers)
    /// compiled for "everything" (default), "kinematics" or "efforts".
    [[nodiscard]] val compile(const val& actuators, const val& outputs) const
    {
        std::vector<ActuatorId> ids;
        if (actuators.isUndefined() || actuators.isNull())
            for (const Driver& d : mechanism_.motion().drivers) ids.push_back(d.actuator);
        else
            ids = actuatorList(mechanism_, actuators);
        std::string chosen = "everything";
        if (!outputs.isUndefined()) {
            if (!outputs.isString())
                throwJs("TypeError", "compile: outputs: expected \"everything\", \"kinematics\" or \"efforts\"");
            chosen = outputs.as<std::string>();
        }
        Outputs wanted;
        if (chosen == "kinematics")
            wanted = Outputs::kinematics();
        else if (chosen == "efforts")
            wanted = Outputs::effortsOnly();
        else if (chosen != "everything")
            throwJs("RangeError",
                    fmt::format("compile: unknown outputs '{}' (expected everything, kinematics or efforts)", chosen));
        return guarded([&] {
            const Plan plan = dyad::decompose(mechanism_, ids);
            return success("program", val(ProgramHandle(serial_, dyad::compile(mechanism_, plan, wanted), chosen)));
        });
    }

private:
    static inline std::uint64_t models_ = 0;
    Mechanism mechanism_;
    std::uint64_t serial_;
};

/// {ok, model} or {ok: false, error}.
val load(const std::string& text, const std::string& sourceName)
{
    return guarded([&] { return success("model", val(Model(loadMechanismFromString(text, sourceName)))); });
}

}  // namespace dyad::web

EMSCRIPTEN_BINDINGS(dyad)
{
    using namespace emscripten;
    using namespace dyad::web;
    function("load", &load);
    function("statusNames", &statusNames);
    constant("linkValues", static_cast<int>(kLinkValues));
    constant("pointValues", static_cast<int>(kPointValues));
    constant("reactionValues", static_cast<int>(kReactionValues));
    class_<Model>("Model")
        .function("structure", &Model::structure)
        .function("decompose", &Model::decompose)
        .function("conditioning", &Model::conditioning)
        .function("pairConditioning", &Model::pairConditioning)
        .function("sweep", &Model::sweep)
        .function("analyze", &Model::analyze)
        .function("compile",
                  optional_override([](const Model& m) { return m.compile(val::undefined(), val::undefined()); }))
        .function("compile",
                  optional_override([](const Model& m, const val& a) { return m.compile(a, val::undefined()); }))
        .function("compile", &Model::compile);
    class_<StateHandle>("ProgramState")
        .function("programName", &StateHandle::programName)
        .function("reset", &StateHandle::reset);
    class_<ProgramHandle>("Program")
        .function("name", &ProgramHandle::name)
        .function("outputs", &ProgramHandle::outputs)
        .function("dof", &ProgramHandle::dof)
        .function("actuators", &ProgramHandle::actuators)
        .function("computesForces", &ProgramHandle::computesForces)
        .function("kernels", &ProgramHandle::kernels)
        .function("newState", &ProgramHandle::newState)
        .function("reset", &ProgramHandle::reset)
        .function("evaluate", optional_override([](ProgramHandle& p, const val& x) {
                      return p.evaluateOwn(x, val::undefined(), val::undefined());
                  }))
        .function("evaluate", optional_override([](ProgramHandle& p, const val& x, const val& xd) {
                      return p.evaluateOwn(x, xd, val::undefined());
                  }))
        .function("evaluate", &ProgramHandle::evaluateOwn)
        .function("evaluate", &ProgramHandle::evaluate)
        .function("forces", &ProgramHandle::forces);
    class_<AnalysisResult>("Analysis")
        .function("steps", &AnalysisResult::steps)
        .function("dof", &AnalysisResult::dof)
        .function("setCount", &AnalysisResult::setCount)
        .function("pairCount", &AnalysisResult::pairCount)
        .function("coordinates", &AnalysisResult::coordinates)
        .function("kinematicStatus", &AnalysisResult::kinematicStatus)
        .function("kinematicProblem", &AnalysisResult::kinematicProblem)
        .function("linkValues", &AnalysisResult::linkValues)
        .function("pointValues", &AnalysisResult::pointValues)
        .function("motionPlan", &AnalysisResult::motionPlan)
        .function("setName", &AnalysisResult::setName)
        .function("setActuators", &AnalysisResult::setActuators)
        .function("status", &AnalysisResult::status)
        .function("problem", &AnalysisResult::problem)
        .function("efforts", &AnalysisResult::efforts)
        .function("rateRatios", &AnalysisResult::rateRatios)
        .function("reactions", &AnalysisResult::reactions)
        .function("virtualPowerResidual", &AnalysisResult::virtualPowerResidual)
        .function("plan", &AnalysisResult::plan)
        .function("conditioning", &AnalysisResult::conditioning)
        .function("pair", &AnalysisResult::pair);
}
