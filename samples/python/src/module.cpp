// The Python module `dyad._dyad` (re-exported by the package `dyad`): the library's API
// for Python — load a model, make variants of it, decompose, conditioning, sweeps, the
// batched evaluation of a plan or of its compiled program and the whole analysis, with
// results as NumPy columns (zero-copy views of the C++ tables). Misuse raises a Python
// exception; evaluation runs without the GIL.
#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "dyad/assur/conditioning.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/load.hpp"
#include "dyad/core/variant.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "dyad/dynamics/program.hpp"
#include "table.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace dyad::python {
namespace {

/// How a Mechanism was made, so that it can be pickled (a Dask worker rebuilds it): its
/// model text and source name, and the point moves of with_points, in order.
struct Recipe {
    std::string text;
    std::string source;
    std::vector<std::vector<std::pair<std::string, std::array<double, 2>>>> moves;
};

struct PyMechanism {
    std::shared_ptr<const Mechanism> m;
    std::shared_ptr<const Recipe> recipe;
};

struct PyPlan {
    PyMechanism mechanism;
    std::shared_ptr<const Plan> plan;
};

/// A compiled plan: immutable, evaluated by any number of threads (each call has its own state).
struct PyProgram {
    PyPlan plan;
    std::shared_ptr<const Program> program;
    std::string outputs;          ///< everything, kinematics, efforts or selected
    std::vector<PointId> points;  ///< the points whose motion was asked for (outputs selected)
    std::vector<std::string> pointNames, jointNames;
};

struct PyGroup {
    std::string kind, solver, label;
    int assurClass = 0, branch = 1;
    std::vector<std::string> links, joints, internalJoints, externalJoints, drivers;
    std::vector<std::uint32_t> dependsOn;
};

struct PyConditioning {
    std::vector<std::string> actuators, actedLinks, conditioning, nonConditioning;
};

struct PyTable {
    std::shared_ptr<const Table> table;
};

struct PyAnalysis : PyTable {
    PyMechanism mechanism;
    std::shared_ptr<const Analysis> analysis;
};

py::object& modelErrorType()
{
    static py::object* type = nullptr;  // created once at import, never freed (as the module)
    if (type == nullptr) type = new py::object();
    return *type;
}

// ---- names ----------------------------------------------------------------------------

template <class Id, class Lookup>
Id byName(const Mechanism& m, const char* kind, const std::string& name, const std::vector<std::string>& candidates,
          Lookup lookup)
{
    try {
        return lookup(m, name);
    }
    catch (const std::out_of_range&) {
        const std::string hint = didYouMean(name, candidates);
        throw py::key_error(fmt::format("no {} named '{}' in '{}'{}", kind, name, m.name(),
                                        hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
    }
}

template <class Range>
std::vector<std::string> namesOf(const Range& elements)
{
    std::vector<std::string> names;
    for (const auto& e : elements) names.push_back(e.name);
    return names;
}

JointId jointNamed(const Mechanism& m, const std::string& name)
{
    return byName<JointId>(m, "joint", name, namesOf(m.joints()),
                           [](const Mechanism& x, const std::string& n) { return x.jointId(n); });
}

PointId pointNamed(const Mechanism& m, const std::string& name)
{
    return byName<PointId>(m, "point", name, namesOf(m.points()),
                           [](const Mechanism& x, const std::string& n) { return x.pointId(n); });
}

ActuatorId actuatorNamed(const Mechanism& m, const std::string& name)
{
    return byName<ActuatorId>(m, "actuator", name, namesOf(m.actuators()),
                              [](const Mechanism& x, const std::string& n) { return x.actuatorId(n); });
}

/// None: the motion's drivers; a name; or a sequence of names.
std::vector<ActuatorId> actuatorsOf(const Mechanism& m, const py::object& given, const char* what)
{
    std::vector<ActuatorId> ids;
    if (given.is_none()) {
        for (const Driver& d : m.motion().drivers) ids.push_back(d.actuator);
        return ids;
    }
    if (py::isinstance<py::str>(given)) return {actuatorNamed(m, given.cast<std::string>())};
    if (!py::isinstance<py::sequence>(given))
        throw py::type_error(fmt::format("{}: expected an actuator name or a list of names, got {}", what,
                                         py::str(given.get_type().attr("__name__")).cast<std::string>()));
    for (const py::handle item : given) {
        if (!py::isinstance<py::str>(item))
            throw py::type_error(fmt::format("{}: expected actuator names, got {}", what,
                                             py::str(item.get_type().attr("__name__")).cast<std::string>()));
        ids.push_back(actuatorNamed(m, item.cast<std::string>()));
    }
    if (ids.empty()) throw py::value_error(fmt::format("{}: no actuators given", what));
    return ids;
}

Method methodNamed(const std::string& name)
{
    for (Method method : {Method::plan, Method::numeric, Method::global})
        if (toString(method) == name) return method;
    throw py::value_error(fmt::format("unknown method '{}' (expected plan, numeric or global)", name));
}

void requireSame(const PyMechanism& a, const PyMechanism& b, const char* what)
{
    if (a.m != b.m)
        throw py::value_error(
            fmt::format("{}: the objects belong to different mechanisms ('{}' and '{}'); decompose "
                        "each mechanism's plans from it",
                        what, a.m->name(), b.m->name()));
}

// ---- conversions ------------------------------------------------------------------------

PyGroup toPython(const Mechanism& m, const Group& g)
{
    PyGroup p;
    p.kind = std::string(toString(g.kind));
    p.solver = std::string(toString(g.solver));
    p.label = g.label(m);
    p.assurClass = g.assurClass;
    p.branch = g.branch;
    for (LinkId l : g.links) p.links.push_back(m.link(l).name);
    for (JointId j : g.internalJoints) p.internalJoints.push_back(m.joint(j).name);
    for (JointId j : g.externalJoints) p.externalJoints.push_back(m.joint(j).name);
    p.joints = p.internalJoints;
    p.joints.insert(p.joints.end(), p.externalJoints.begin(), p.externalJoints.end());
    for (ActuatorId a : g.drivers) p.drivers.push_back(m.actuator(a).name);
    p.dependsOn = g.dependsOn;
    return p;
}

PyConditioning toPython(const Mechanism& m, const ConditioningSet& set)
{
    PyConditioning p;
    for (ActuatorId a : set.actuators) p.actuators.push_back(m.actuator(a).name);
    for (LinkId l : set.actedLinks) p.actedLinks.push_back(m.link(l).name);
    for (JointId j : set.conditioning) p.conditioning.push_back(m.joint(j).name);
    for (JointId j : set.nonConditioning) p.nonConditioning.push_back(m.joint(j).name);
    return p;
}

std::vector<std::string> jointNames(const Mechanism& m, const std::vector<JointId>& joints)
{
    std::vector<std::string> names;
    for (JointId j : joints) names.push_back(m.joint(j).name);
    return names;
}

/// A column as a NumPy array: a read-only view of the table's storage (kept alive by
/// `owner`), or for a text column an array of str.
py::array columnArray(const Column& c, std::size_t rows, const py::object& owner)
{
    if (c.text) return py::module_::import("numpy").attr("array")(py::cast(c.texts), "dtype"_a = "str");
    py::array_t<double> view({static_cast<py::ssize_t>(rows)}, {static_cast<py::ssize_t>(sizeof(double))},
                             c.numbers.data(), owner);
    view.attr("setflags")("write"_a = false);
    return view;
}

const Column& columnNamed(const Table& table, const std::string& name)
{
    if (const Column* c = table.find(name)) return *c;
    std::vector<std::string> names;
    for (const Column& c : table.columns) names.push_back(c.name);
    const std::string hint = didYouMean(name, names);
    throw py::key_error(
        fmt::format("no column named '{}'{}", name, hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
}

// ---- mechanisms -------------------------------------------------------------------------

PyMechanism rebuild(const Recipe& recipe);

PyMechanism loadText(std::string text, std::string source)
{
    auto m = std::make_shared<const Mechanism>(loadMechanismFromString(text, source));
    return {std::move(m), std::make_shared<const Recipe>(Recipe{std::move(text), std::move(source), {}})};
}

PyMechanism loadPath(const std::string& path)
{
    auto m = std::make_shared<const Mechanism>(loadMechanism(path));
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return {std::move(m), std::make_shared<const Recipe>(Recipe{text.str(), path, {}})};
}

PyMechanism moved(const PyMechanism& base, const std::vector<std::pair<std::string, std::array<double, 2>>>& moves)
{
    std::vector<PointMove> list;
    for (const auto& [name, xy] : moves) list.push_back({pointNamed(*base.m, name), Vec2(xy[0], xy[1])});
    auto m = std::make_shared<const Mechanism>(withPoints(*base.m, list));
    Recipe recipe = *base.recipe;
    recipe.moves.push_back(moves);
    return {std::move(m), std::make_shared<const Recipe>(std::move(recipe))};
}

PyMechanism rebuild(const Recipe& recipe)
{
    PyMechanism m = loadText(recipe.text, recipe.source);
    for (const auto& moves : recipe.moves) m = moved(m, moves);
    return m;
}

PyMechanism withPointsPython(const PyMechanism& self, const py::dict& moves)
{
    std::vector<std::pair<std::string, std::array<double, 2>>> list;
    for (const auto& [key, value] : moves) {
        if (!py::isinstance<py::str>(key))
            throw py::type_error(fmt::format("with_points: point names are str, got {}",
                                             py::str(key.get_type().attr("__name__")).cast<std::string>()));
        const std::string name = key.cast<std::string>();
        const auto bad = [&] {
            return py::value_error(fmt::format("with_points: point '{}' needs a position (x, y) of two numbers, got {}",
                                               name, py::repr(value).cast<std::string>()));
        };
        if (!py::isinstance<py::sequence>(value) || py::isinstance<py::str>(value)) throw bad();
        const py::sequence xy = py::reinterpret_borrow<py::sequence>(value);
        if (xy.size() != 2) throw bad();
        std::array<double, 2> position{};
        for (std::size_t i = 0; i < 2; ++i) {
            try {
                position[i] = py::float_(xy[i]).cast<double>();
            }
            catch (const py::error_already_set&) {
                throw bad();
            }
        }
        list.emplace_back(name, position);
    }
    return moved(self, list);
}

py::dict pointsOf(const Mechanism& m)
{
    py::dict points;
    for (const Point& p : m.points()) points[py::str(p.name)] = py::make_tuple(p.position.x(), p.position.y());
    return points;
}

py::dict motionOf(const Mechanism& m)
{
    py::list drivers;
    for (const Driver& d : m.motion().drivers)
        drivers.append(py::dict("by"_a = m.actuator(d.actuator).name, "start"_a = d.from, "stop"_a = d.to,
                                "speed"_a = d.speed, "acceleration"_a = d.acceleration));
    return py::dict("drivers"_a = drivers, "steps"_a = m.motion().steps);
}

PyPlan decomposePython(const PyMechanism& self, const py::object& actuators, const std::string& method)
{
    const std::vector<ActuatorId> ids = actuatorsOf(*self.m, actuators, "decompose");
    const Method how = methodNamed(method);
    Plan plan;
    {
        py::gil_scoped_release release;
        plan = decompose(*self.m, ids, how);
    }
    return {self, std::make_shared<const Plan>(std::move(plan))};
}

PyConditioning conditioningPython(const PyPlan& plan, const py::object& acted)
{
    const std::vector<ActuatorId> ids =
        acted.is_none() ? plan.plan->actuators : actuatorsOf(*plan.mechanism.m, acted, "conditioning");
    return toPython(*plan.mechanism.m, conditioning(*plan.mechanism.m, *plan.plan, ids));
}

std::vector<std::string> pairConditioningPython(const PyPlan& a, const PyPlan& b)
{
    requireSame(a.mechanism, b.mechanism, "pair_conditioning");
    return jointNames(*a.mechanism.m,
                      pairConditioning(*a.mechanism.m, *a.plan, *b.plan, a.plan->actuators, b.plan->actuators));
}

// ---- evaluation -------------------------------------------------------------------------

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shapeOf(const py::array& a)
{
    std::string text = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) text += (i ? ", " : "") + std::to_string(a.shape(i));
    return text + (a.ndim() == 1 ? ",)" : ")");
}

/// Checks x (n,) or (n, 1) with one coordinate, (n, dof) with several; returns n.
std::size_t configurations(const Doubles& x, std::size_t dof, const std::string& names)
{
    const bool ok = (x.ndim() == 1 && dof == 1) || (x.ndim() == 2 && static_cast<std::size_t>(x.shape(1)) == dof);
    if (!ok)
        throw py::value_error(fmt::format("evaluate: x has shape {}, expected (n, {}){} for the coordinates of {}",
                                          shapeOf(x), dof, dof == 1 ? " or (n,)" : "", names));
    return static_cast<std::size_t>(x.shape(0));
}

/// The configurations of a batched evaluation, copied (with the GIL held: another thread
/// may write to the caller's arrays while the engine runs without it).
struct Configurations {
    std::size_t rows = 0;
    std::vector<double> positions, rates1, rates2;
};

Configurations configurationsOf(const Mechanism& m, const Plan& plan, const py::object& xIn, const py::object& xdIn,
                                const py::object& xddIn)
{
    std::string names;
    for (ActuatorId a : plan.actuators) {
        const Actuator& actuator = m.actuator(a);
        if (!actuator.hasCoordinate())
            throw py::value_error(
                fmt::format("evaluate: actuator '{}' is a {} actuator and has no coordinate to "
                            "prescribe; evaluate a plan of actuators with coordinates",
                            actuator.name, toString(actuator.type)));
        names += (names.empty() ? "" : ", ") + actuator.name;
    }
    const Doubles x = Doubles::ensure(xIn);
    if (!x) throw py::type_error("evaluate: x must be an array of numbers");
    const std::size_t dof = plan.actuators.size();
    const std::size_t rows = configurations(x, dof, names);
    const auto rates = [&](const py::object& given, const char* name) {
        if (given.is_none()) return Doubles(std::vector<py::ssize_t>(x.shape(), x.shape() + x.ndim()));
        Doubles r = Doubles::ensure(given);
        if (!r) throw py::type_error(fmt::format("evaluate: {} must be an array of numbers", name));
        if (r.ndim() != x.ndim() || !std::equal(x.shape(), x.shape() + x.ndim(), r.shape()))
            throw py::value_error(
                fmt::format("evaluate: {} has shape {}, expected x's shape {}", name, shapeOf(r), shapeOf(x)));
        return r;
    };
    Doubles xd = rates(xdIn, "xd"), xdd = rates(xddIn, "xdd");
    if (xdIn.is_none()) std::fill_n(xd.mutable_data(), xd.size(), 0.0);
    if (xddIn.is_none()) std::fill_n(xdd.mutable_data(), xdd.size(), 0.0);
    const std::size_t n = rows * dof;
    return {rows, std::vector<double>(x.data(), x.data() + n), std::vector<double>(xd.data(), xd.data() + n),
            std::vector<double>(xdd.data(), xdd.data() + n)};
}

PyTable evaluatePython(const PyPlan& self, const py::object& xIn, const py::object& xdIn, const py::object& xddIn)
{
    const Configurations c = configurationsOf(*self.mechanism.m, *self.plan, xIn, xdIn, xddIn);
    auto table = std::make_shared<Table>();
    {
        py::gil_scoped_release release;
        *table = evaluateTable(*self.mechanism.m, *self.plan, c.positions, c.rates1, c.rates2, c.rows);
    }
    return {std::move(table)};
}

/// A list of names (a str alone is one name) of joints or points.
std::vector<std::string> namesGiven(const py::object& given, const char* what)
{
    if (py::isinstance<py::str>(given)) return {given.cast<std::string>()};
    if (!py::isinstance<py::sequence>(given))
        throw py::type_error(fmt::format("compile: {} expects a name or a list of names, got {}", what,
                                         py::str(given.get_type().attr("__name__")).cast<std::string>()));
    std::vector<std::string> names;
    for (const py::handle item : given) {
        if (!py::isinstance<py::str>(item))
            throw py::type_error(fmt::format("compile: {} expects names, got {}", what,
                                             py::str(item.get_type().attr("__name__")).cast<std::string>()));
        names.push_back(item.cast<std::string>());
    }
    if (names.empty()) throw py::value_error(fmt::format("compile: {} names nothing", what));
    return names;
}

PyProgram compilePython(const PyPlan& self, const py::object& outputs, const py::object& reactions,
                        const py::object& points)
{
    const Mechanism& m = *self.mechanism.m;
    PyProgram result;
    result.plan = self;
    Outputs chosen;
    const bool selected = !reactions.is_none() || !points.is_none();
    if (selected) {
        if (!outputs.is_none())
            throw py::value_error("compile: give outputs= or the selection reactions=, points=, not both");
        result.outputs = "selected";
        chosen = Outputs::reactions({});
        if (!reactions.is_none())
            for (const std::string& name : namesGiven(reactions, "reactions")) {
                chosen.reactionsAt.push_back(jointNamed(m, name));
                result.jointNames.push_back(name);
            }
        if (!points.is_none()) {
            for (const std::string& name : namesGiven(points, "points")) {
                result.points.push_back(pointNamed(m, name));
                result.pointNames.push_back(name);
            }
            chosen.motionOf = Outputs::motionOfPoints(m, result.points).motionOf;
        }
    }
    else {
        if (!outputs.is_none() && !py::isinstance<py::str>(outputs))
            throw py::type_error(fmt::format("compile: outputs is a str, got {}",
                                             py::str(outputs.get_type().attr("__name__")).cast<std::string>()));
        result.outputs = outputs.is_none() ? "everything" : outputs.cast<std::string>();
        if (result.outputs == "everything")
            chosen = Outputs::everything();
        else if (result.outputs == "kinematics")
            chosen = Outputs::kinematics();
        else if (result.outputs == "efforts")
            chosen = Outputs::effortsOnly();
        else {
            const std::string hint = didYouMean(result.outputs, {"everything", "kinematics", "efforts"});
            throw py::value_error(
                fmt::format("compile: unknown outputs '{}'{} (expected everything, kinematics or "
                            "efforts; or reactions=, points=)",
                            result.outputs, hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
        }
    }
    {
        py::gil_scoped_release release;
        result.program = std::make_shared<const Program>(compile(m, *self.plan, chosen));
    }
    return result;
}

PyProgram compileFunction(const PyMechanism& mechanism, const PyPlan& plan, const py::object& outputs,
                          const py::object& reactions, const py::object& points)
{
    requireSame(mechanism, plan.mechanism, "compile");
    return compilePython(plan, outputs, reactions, points);
}

PyTable evaluateProgram(const PyProgram& self, const py::object& xIn, const py::object& xdIn, const py::object& xddIn)
{
    const Configurations c = configurationsOf(*self.plan.mechanism.m, *self.plan.plan, xIn, xdIn, xddIn);
    auto table = std::make_shared<Table>();
    {
        py::gil_scoped_release release;
        *table = programTable(*self.program, self.points, c.positions, c.rates1, c.rates2, c.rows);
    }
    return {std::move(table)};
}

SweepOptions sweepOptions(double maxAngleStep, double maxLengthStep, int maxHalvings, double maxPredictedTurn)
{
    for (const auto& [value, name] :
         {std::pair{maxAngleStep, "max_angle_step"}, std::pair{maxLengthStep, "max_length_step"},
          std::pair{maxPredictedTurn, "max_predicted_turn"}})
        if (!(std::isfinite(value) && value > 0.0))
            throw py::value_error(fmt::format("sweep: {} must be positive and finite, got {}", name, value));
    if (maxHalvings < 0 || maxHalvings > 30)
        throw py::value_error(fmt::format("sweep: max_halvings must be 0 to 30, got {}", maxHalvings));
    SweepOptions options;
    options.maxAngleStep = maxAngleStep;
    options.maxLengthStep = maxLengthStep;
    options.maxHalvings = maxHalvings;
    options.maxPredictedTurn = maxPredictedTurn;
    return options;
}

PyTable sweepPython(const PyMechanism& self, double maxAngleStep, double maxLengthStep, int maxHalvings,
                    double maxPredictedTurn)
{
    const SweepOptions options = sweepOptions(maxAngleStep, maxLengthStep, maxHalvings, maxPredictedTurn);
    std::vector<ActuatorId> drivers;
    for (const Driver& d : self.m->motion().drivers) drivers.push_back(d.actuator);
    auto table = std::make_shared<Table>();
    {
        py::gil_scoped_release release;
        const Plan plan = decompose(*self.m, drivers);
        *table = sweepTable(*self.m, plan, sweep(*self.m, plan, options));
    }
    return {std::move(table)};
}

PyAnalysis analyzePython(const PyMechanism& self, const py::object& actuators, const std::string& method)
{
    AnalysisOptions options;
    options.method = methodNamed(method);
    if (!actuators.is_none()) options.only = actuatorsOf(*self.m, actuators, "analyze");
    PyAnalysis result;
    result.mechanism = self;
    auto analysis = std::make_shared<Analysis>();
    auto table = std::make_shared<Table>();
    {
        py::gil_scoped_release release;
        *analysis = analyze(*self.m, options);
        *table = analysisTable(*self.m, *analysis);
    }
    result.analysis = std::move(analysis);
    result.table = std::move(table);
    return result;
}

py::dict summaryOf(const PyAnalysis& self)
{
    const Summary s = summarize(*self.mechanism.m, *self.analysis);
    py::dict d("steps"_a = s.steps, "failed_steps"_a = s.failedSteps, "assembles"_a = s.failedSteps == 0,
               "status"_a = s.status, "problem"_a = s.problem);
    for (std::size_t i = 0; i < s.names.size(); ++i) d[py::str(s.names[i])] = s.values[i];
    return d;
}

}  // namespace
}  // namespace dyad::python

PYBIND11_MODULE(_dyad, module)
{
    using namespace dyad;
    using namespace dyad::python;
    module.doc() = "dyad: planar mechanism analysis by Assur group decomposition (the C++ engine's bindings).";

    // ---- errors
    py::class_<SourceLocation>(module, "Location", "Where an element stands in a model file (1-based; 0 = unknown).")
        .def_readonly("file", &SourceLocation::file)
        .def_readonly("line", &SourceLocation::line)
        .def_readonly("column", &SourceLocation::column)
        .def("__str__", [](const SourceLocation& w) { return toString(w); })
        .def("__repr__", [](const SourceLocation& w) {
            return fmt::format("Location(file={}, line={}, column={})", py::repr(py::str(w.file)).cast<std::string>(),
                               w.line, w.column);
        });
    modelErrorType() = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
        "dyad.ModelError",
        "A model that cannot be used. str(e) reads 'FILE:LINE:COL: ELEMENT: PROBLEM'; the parts are the attributes "
        "where (a dyad.Location), element and problem.",
        PyExc_ValueError, nullptr));
    module.attr("ModelError") = modelErrorType();
    py::register_exception_translator([](std::exception_ptr error) {
        try {
            if (error) std::rethrow_exception(error);
        }
        catch (const ModelError& e) {
            py::object instance = modelErrorType()(e.what());
            instance.attr("where") = py::cast(e.where());
            instance.attr("element") = e.element();
            instance.attr("problem") = e.problem();
            PyErr_SetObject(modelErrorType().ptr(), instance.ptr());
        }
    });

    // ---- results
    py::class_<PyTable>(module, "Table",
                        "Named columns, one row per step or configuration: NumPy arrays (float64, NaN where a value "
                        "was not computed; str for status and problem), read-only views of the C++ results. "
                        "pandas.DataFrame(table.columns()) takes them as they are.")
        .def("__len__", [](const PyTable& t) { return t.table->rows; })
        .def_property_readonly(
            "names",
            [](const PyTable& t) {
                std::vector<std::string> names;
                for (const Column& c : t.table->columns) names.push_back(c.name);
                return names;
            },
            "The column names, in order.")
        .def("__contains__", [](const PyTable& t, const std::string& name) { return t.table->find(name) != nullptr; })
        .def(
            "__getitem__",
            [](py::object self, const std::string& name) {
                const PyTable& t = self.cast<const PyTable&>();
                return columnArray(columnNamed(*t.table, name), t.table->rows, self);
            },
            "name"_a, "The column `name` (KeyError when there is none).")
        .def(
            "columns",
            [](py::object self) {
                const PyTable& t = self.cast<const PyTable&>();
                py::dict columns;
                for (const Column& c : t.table->columns) columns[py::str(c.name)] = columnArray(c, t.table->rows, self);
                return columns;
            },
            "A dict of every column (name → array), in order: pandas.DataFrame(t.columns()).")
        .def("__repr__", [](const PyTable& t) {
            return fmt::format("<dyad.Table: {} rows × {} columns>", t.table->rows, t.table->columns.size());
        });

    py::class_<PyGroup>(module, "Group", "One group of a plan (driver unit, Assur group) in solving order.")
        .def_readonly("kind", &PyGroup::kind, "crank, slider, unit, RRR, RRP, RPR, PRP, RPP, triad or generic")
        .def_readonly("assur_class", &PyGroup::assurClass, "1 driver unit, 2 dyad, 3 triad, 0 other")
        .def_readonly("solver", &PyGroup::solver, "closed-form or numeric")
        .def_readonly("branch", &PyGroup::branch, "assembly mode of a closed-form dyad, read off the drawing")
        .def_readonly("label", &PyGroup::label, "e.g. 'RRR{coupler, rocker}'")
        .def_readonly("links", &PyGroup::links)
        .def_readonly("joints", &PyGroup::joints, "internal then external joints")
        .def_readonly("internal_joints", &PyGroup::internalJoints)
        .def_readonly("external_joints", &PyGroup::externalJoints)
        .def_readonly("drivers", &PyGroup::drivers, "actuators whose locked coordinate is in this group")
        .def_readonly("depends_on", &PyGroup::dependsOn, "indices of the groups this one uses directly")
        .def("__repr__", [](const PyGroup& g) { return "<dyad.Group " + g.label + ">"; });

    py::class_<PyConditioning>(module, "Conditioning",
                               "Conditioning and non-conditioning joints of an actuator (set) in a plan.")
        .def_readonly("actuators", &PyConditioning::actuators)
        .def_readonly("acted_links", &PyConditioning::actedLinks, "bodies the actuators act on")
        .def_readonly("conditioning", &PyConditioning::conditioning, "reactions that may depend on the actuator")
        .def_readonly("non_conditioning", &PyConditioning::nonConditioning,
                      "reactions the same for every actuator producing the motion")
        .def("__repr__", [](const PyConditioning& c) {
            return fmt::format("<dyad.Conditioning of {}: conditioning {}>", fmt::join(c.actuators, "+"),
                               fmt::join(c.conditioning, ", "));
        });

    py::class_<PairRow>(module, "PairComparison", "Two actuator sets compared over the sweep.")
        .def_readonly("first", &PairRow::first)
        .def_readonly("second", &PairRow::second)
        .def_readonly("predicted_conditioning", &PairRow::predicted, "joints the pair rule predicts to differ")
        .def_property_readonly(
            "max_difference",
            [](const PairRow& p) {
                py::dict d;
                for (std::size_t j = 0; j < p.joints.size(); ++j) d[py::str(p.joints[j])] = p.maxDifference[j];
                return d;
            },
            "per joint: max over solved steps of |ΔF| + |ΔM|/L [N]")
        .def_readonly("scale", &PairRow::scale, "the largest reaction over the sweep [N]")
        .def("__repr__", [](const PairRow& p) { return "<dyad.PairComparison " + p.first + " ~ " + p.second + ">"; });

    // ---- plans
    py::class_<PyPlan>(module, "Plan", "The decomposition of a mechanism with its actuators: groups in solving order.")
        .def_property_readonly("mechanism", [](const PyPlan& p) { return p.mechanism; })
        .def_property_readonly("method", [](const PyPlan& p) { return std::string(toString(p.plan->method)); })
        .def_property_readonly("actuators",
                               [](const PyPlan& p) {
                                   std::vector<std::string> names;
                                   for (ActuatorId a : p.plan->actuators)
                                       names.push_back(p.mechanism.m->actuator(a).name);
                                   return names;
                               })
        .def_property_readonly("groups",
                               [](const PyPlan& p) {
                                   std::vector<PyGroup> groups;
                                   for (const Group& g : p.plan->groups) groups.push_back(toPython(*p.mechanism.m, g));
                                   return groups;
                               })
        .def("conditioning", &conditioningPython, "acted"_a = py::none(),
             "The conditioning joints of `acted` (a name or names; default: the plan's actuators) in this plan.")
        .def("evaluate", &evaluatePython, "x"_a, "xd"_a = py::none(), "xdd"_a = py::none(),
             "Evaluate the plan at configurations x (n,) or (n, dof) with rates xd, xdd (same shape; default "
             "0), each on its own (closed forms take the plan's branch; numeric groups start from the previous "
             "solution). Returns a Table: index, status, problem, coordinates, links, points and, unless the "
             "model is kinematic, A.effort per plan actuator and J.fx, J.fy (J.fn, J.m) per joint. Runs "
             "without the GIL.")
        .def("compile", &compilePython, py::kw_only(), "outputs"_a = py::none(), "reactions"_a = py::none(),
             "points"_a = py::none(),
             "Compile the plan into a Program computing `outputs`: 'everything' (default: what evaluate "
             "returns), 'kinematics' (links and points, no forces) or 'efforts' (the plan's actuators' "
             "efforts); or only reactions=[joint names] and/or the motion of points=[point names].")
        .def("__repr__", [](const PyPlan& p) {
            std::vector<std::string> labels;
            for (const Group& g : p.plan->groups) labels.push_back(g.label(*p.mechanism.m));
            return fmt::format("<dyad.Plan {}>", fmt::join(labels, " → "));
        });

    py::class_<PyProgram>(module, "Program",
                          "A plan compiled once into per-group kernels for chosen outputs (Plan.compile). Immutable; "
                          "threads may evaluate it at the same time.")
        .def_property_readonly(
            "plan", [](const PyProgram& p) { return p.plan; }, "the plan it was compiled from")
        .def_property_readonly(
            "name", [](const PyProgram& p) { return p.program->name(); }, "e.g. 'program #7 (four-bar: motor)'")
        .def_property_readonly(
            "outputs", [](const PyProgram& p) { return p.outputs; }, "everything, kinematics, efforts or selected")
        .def_property_readonly(
            "reactions", [](const PyProgram& p) { return p.jointNames; }, "the joints selected by reactions=")
        .def_property_readonly(
            "points", [](const PyProgram& p) { return p.pointNames; }, "the points selected by points=")
        .def_property_readonly(
            "computes_forces", [](const PyProgram& p) { return p.program->computesForces(); },
            "whether an output needs forces and the analysis is not kinematic")
        .def_property_readonly(
            "kernels",
            [](const PyProgram& p) {
                std::vector<std::string> kinds;
                for (std::size_t g = 0; g < p.plan.plan->groups.size(); ++g)
                    kinds.emplace_back(toString(p.program->kernel(g)));
                return kinds;
            },
            "by plan group: the closed-form pattern's kernel (crank, slider, RRR, RRP, ...) or numeric")
        .def("evaluate", &evaluateProgram, "x"_a, "xd"_a = py::none(), "xdd"_a = py::none(),
             "Evaluate the program at configurations x (n,) or (n, dof) with rates xd, xdd (same shape; default 0), "
             "as Plan.evaluate, with its own state for the call. Returns a Table of the columns the outputs "
             "compute (index, status, problem and the coordinates always; the others absent, not zero). Runs "
             "without the GIL.")
        .def("__repr__",
             [](const PyProgram& p) { return fmt::format("<dyad.Program {}: {}>", p.program->name(), p.outputs); });

    py::class_<PyAnalysis, PyTable>(module, "Analysis",
                                    "The whole analysis: a Table of every step's quantities (see docs/python.md) "
                                    "plus the plans, conditioning and pair comparisons.")
        .def_property_readonly(
            "sets",
            [](const PyAnalysis& a) {
                std::vector<std::string> names;
                for (const ActuatorSet& s : a.analysis->sets) names.push_back(s.name);
                return names;
            },
            "the actuator sets, the motion's first")
        .def_property_readonly("motion_plan",
                               [](const PyAnalysis& a) {
                                   return PyPlan{a.mechanism, std::make_shared<const Plan>(a.analysis->motionPlan)};
                               })
        .def_property_readonly("plans",
                               [](const PyAnalysis& a) {
                                   py::dict plans;
                                   for (std::size_t s = 0; s < a.analysis->sets.size(); ++s)
                                       plans[py::str(a.analysis->sets[s].name)] =
                                           PyPlan{a.mechanism, std::make_shared<const Plan>(a.analysis->forcePlans[s])};
                                   return plans;
                               })
        .def_property_readonly("conditioning",
                               [](const PyAnalysis& a) {
                                   py::dict sets;
                                   for (std::size_t s = 0; s < a.analysis->sets.size(); ++s)
                                       sets[py::str(a.analysis->sets[s].name)] =
                                           toPython(*a.mechanism.m, a.analysis->conditioning[s]);
                                   return sets;
                               })
        .def_property_readonly("pairs", [](const PyAnalysis& a) { return pairRows(*a.mechanism.m, *a.analysis); })
        .def("summary", &summaryOf,
             "What a design study keeps: steps, failed_steps, assembles, status, problem, peak_effort.A and "
             "dead_points.A per actuator, peak_reaction.J per joint.");

    // ---- mechanisms
    py::class_<PyMechanism>(module, "Mechanism",
                            "An immutable planar mechanism as drawn, with its actuators and motion.")
        .def_property_readonly("name", [](const PyMechanism& m) { return m.m->name(); })
        .def_property_readonly("source_file", [](const PyMechanism& m) { return m.m->sourceFile(); })
        .def_property_readonly(
            "dof", [](const PyMechanism& m) { return m.m->mobility(); }, "Grübler mobility")
        .def_property_readonly("length_scale", [](const PyMechanism& m) { return m.m->lengthScale(); })
        .def_property_readonly("analysis", [](const PyMechanism& m) { return std::string(toString(m.m->analysis())); })
        .def_property_readonly(
            "gravity", [](const PyMechanism& m) { return py::make_tuple(m.m->gravity().x(), m.m->gravity().y()); })
        .def_property_readonly(
            "points", [](const PyMechanism& m) { return pointsOf(*m.m); }, "drawn positions by name [m]")
        .def_property_readonly(
            "links", [](const PyMechanism& m) { return namesOf(m.m->links()); }, "ground first")
        .def_property_readonly("joints", [](const PyMechanism& m) { return namesOf(m.m->joints()); })
        .def_property_readonly("actuators", [](const PyMechanism& m) { return namesOf(m.m->actuators()); })
        .def_property_readonly(
            "motion", [](const PyMechanism& m) { return motionOf(*m.m); },
            "{'drivers': [{'by', 'start', 'stop', 'speed', 'acceleration'}], 'steps'} (SI)")
        .def("with_points", &withPointsPython, "moves"_a,
             "The same mechanism drawn with points moved: {'P': (x, y), ...} [m]. Link frames, lines and uniform "
             "bodies follow; explicit com/inertia stay.")
        .def("decompose", &decomposePython, "actuators"_a = py::none(), "method"_a = "plan",
             "The Plan for `actuators` (a name or names; default: the motion's drivers); method plan, numeric or "
             "global.")
        .def(
            "conditioning",
            [](const PyMechanism& self, const py::object& actuators) {
                return conditioningPython(decomposePython(self, actuators, "plan"), py::none());
            },
            "actuators"_a = py::none(), "The conditioning joints of `actuators` in their own plan.")
        .def(
            "pair_conditioning",
            [](const PyMechanism& self, const py::object& a, const py::object& b) {
                return pairConditioningPython(decomposePython(self, a, "plan"), decomposePython(self, b, "plan"));
            },
            "a"_a, "b"_a, "Joints the pair rule predicts to differ between actuators (sets) a and b.")
        .def("sweep", &sweepPython, py::kw_only(), "max_angle_step"_a = SweepOptions{}.maxAngleStep,
             "max_length_step"_a = SweepOptions{}.maxLengthStep, "max_halvings"_a = SweepOptions{}.maxHalvings,
             "max_predicted_turn"_a = SweepOptions{}.maxPredictedTurn,
             "The kinematics along the prescribed motion (continuation with branch tracking) as a Table. Runs "
             "without the GIL.")
        .def("analyze", &analyzePython, "actuators"_a = py::none(), "method"_a = "plan",
             "Sweep the motion and solve the forces under every actuator (or only `actuators`). Runs without the "
             "GIL.")
        .def("__repr__",
             [](const PyMechanism& m) {
                 return fmt::format("<dyad.Mechanism '{}': {} moving links, {} joints, {} actuators, DOF {}>",
                                    m.m->name(), m.m->movingLinkCount(), m.m->joints().size(), m.m->actuators().size(),
                                    m.m->mobility());
             })
        .def(py::pickle(
            [](const PyMechanism& m) { return py::make_tuple(m.recipe->text, m.recipe->source, m.recipe->moves); },
            [](const py::tuple& state) {
                if (state.size() != 3) throw py::value_error("Mechanism: invalid pickled state");
                Recipe recipe{state[0].cast<std::string>(), state[1].cast<std::string>(),
                              state[2].cast<decltype(Recipe::moves)>()};
                return rebuild(recipe);
            }));

    // ---- functions
    module.def(
        "load",
        [](const py::object& path) {
            return loadPath(py::module_::import("os").attr("fspath")(path).cast<std::string>());
        },
        "path"_a, "Load and check a model file (YAML or JSON). Raises dyad.ModelError.");
    module.def("loads", &loadText, "text"_a, "source"_a = "<string>",
               "Load a model from text; `source` names it in error messages.");
    module.def("decompose", &decomposePython, "mechanism"_a, "actuators"_a = py::none(), "method"_a = "plan",
               "Mechanism.decompose as a function.");
    module.def("conditioning", &conditioningPython, "plan"_a, "acted"_a = py::none(),
               "Plan.conditioning as a function.");
    module.def("compile", &compileFunction, "mechanism"_a, "plan"_a, py::kw_only(), "outputs"_a = py::none(),
               "reactions"_a = py::none(), "points"_a = py::none(),
               "Plan.compile as a function; the plan must have been decomposed from `mechanism`.");
    module.def("pair_conditioning", &pairConditioningPython, "plan_a"_a, "plan_b"_a,
               "Joints predicted to differ between the actuator sets of two plans of one mechanism.");
}
