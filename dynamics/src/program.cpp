// Compiled programs (dyad/dynamics/program.hpp): the plan's groups as a flat list of
// kernels with resolved operands, a forward pass over the groups the outputs need and a
// backward pass (reverse order) over the groups whose equilibrium they need.
#include "dyad/dynamics/program.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/constraints.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/linear_algebra.hpp"
#include "dyad/assur/sweep.hpp"
#include "dyad/core/log.hpp"
#include "block_program.hpp"
#include "patterns/patterns.hpp"
#include "row_reaction.hpp"
#include "singular_groups.hpp"

namespace dyad {

namespace {
struct KernelEntry;
}

namespace detail {

/// One group of a pass: its kernel (null: the numeric solve), terms and index, and (backward
/// pass) the ranges of its masses and of its joints with a normal force.
struct ProgramStep {
    const KernelEntry* kernel = nullptr;
    const void* terms = nullptr;
    std::uint32_t group = 0;
    std::uint32_t massBegin = 0, massEnd = 0;
    std::uint32_t normalBegin = 0, normalEnd = 0;
};

struct ProgramData {
    std::uint64_t id = 0;
    std::string name;
    Mechanism mechanism;
    Plan plan;
    Outputs outputs;
    AnalysisMode mode = AnalysisMode::kinetostatic;
    bool forces = false;
    bool loads = false;  ///< the mechanism has loads (else the wrenches start at zero)
    double positionScale = 1.0;
    std::vector<std::string> labels;      ///< by group
    std::vector<KernelKind> kinds;        ///< by group
    std::vector<std::uint32_t> slot;      ///< by group: index into its kernel's terms
    std::vector<char> forwardNeeded;      ///< by group
    std::vector<char> backwardNeeded;     ///< by group
    std::vector<std::uint32_t> forward;   ///< groups of the forward pass, in solving order
    std::vector<std::uint32_t> backward;  ///< groups of the backward pass, in reverse order
    patterns::TermStore terms;
    std::vector<MassTerm> masses;  ///< by group: masses[massBegin[g] .. massBegin[g + 1])
    std::vector<std::uint32_t> massBegin;
    std::vector<std::uint32_t> nonRevolute;  ///< by group: joints with a normal force, [normalBegin[g] ..)
    std::vector<std::uint32_t> normalBegin;
    std::vector<const void*> termsOf;  ///< by group: its kernel's terms (in `terms`; null for numeric)
    std::vector<ProgramStep> forwardSteps, backwardSteps;  ///< the passes' groups, in order

    ProgramData(const Mechanism& m, const Plan& p) : mechanism(m), plan(p) {}
    ProgramData(const ProgramData&) = delete;  // termsOf points into its own `terms`
    ProgramData& operator=(const ProgramData&) = delete;
};

}  // namespace detail

const detail::ProgramData& programData(const Program& program)
{
    if (!program.data_) throw std::invalid_argument("a default Program holds no compiled plan");
    return *program.data_;
}

/// The private parts of a state, for the passes below.
struct StateAccess {
    static std::vector<BodyState>& bodies(ProgramState& s) { return s.bodies_; }
    static std::vector<double>& x(ProgramState& s) { return s.x_; }
    static std::vector<double>& xd(ProgramState& s) { return s.xd_; }
    static std::vector<double>& xdd(ProgramState& s) { return s.xdd_; }
    static std::vector<GroupWorkspace>& workspaces(ProgramState& s) { return s.workspaces_; }
    static Eigen::VectorXd& multipliers(ProgramState& s) { return s.multipliers_; }
    static std::vector<Wrench>& effective(ProgramState& s) { return s.effective_; }
    static std::vector<JointReaction>& reactions(ProgramState& s) { return s.reactions_; }
    static std::vector<double>& efforts(ProgramState& s) { return s.efforts_; }
};

namespace {

using Stage = KinematicStage;

std::atomic<std::uint64_t> nextProgramId{1};

// ----- the kernel table --------------------------------------------------------------------

/// Which bodies' unwrapped angles a kernel reads (for the bodies whose angle it sets).
enum class AngleUse {
    none,            ///< it sets its bodies' rotations from positions
    driverRow,       ///< the driver's reference (the crank: φ = φ_ref ± (x − offset))
    copiedWhenKept,  ///< it copies rotations from the bodies its rows touch
    allRows,         ///< the numeric solve: every body its rows touch
};

using patterns::ForcePass;
using patterns::MotionPass;

/// One kernel of the catalogue (dynamics/src/patterns/), its terms stored in ProgramData::terms.
struct KernelEntry {
    std::string_view name;
    AngleUse angles = AngleUse::allRows;
    /// Does the group's closed-form layout fit the pattern (kernels of closed-form groups).
    bool (*match)(const ClosedFormLayout&) = nullptr;
    /// Do the group's rows fit the pattern (kernels of groups the plan solves numerically).
    bool (*matchGroup)(const Mechanism&, const Plan&, const Group&) = nullptr;
    /// Appends the group's terms, returns their index (`layout`: null for matchGroup's kernels).
    std::uint32_t (*compile)(detail::ProgramData&, const Group&, const ClosedFormLayout* layout,
                             std::span<const char> keepAngle) = nullptr;
    /// The terms stored at an index (once every group is compiled: the store no longer grows).
    const void* (*termsAt)(const detail::ProgramData&, std::uint32_t slot) = nullptr;
    patterns::ForwardResult (*forward)(const void* terms, const MotionPass&, Stage last) = nullptr;
    /// False at a singular equilibrium (the caller solves the group's rows instead).
    bool (*backward)(const void* terms, const ForcePass&) = nullptr;
    /// The backward pass adds the group's gravity and inertia itself (its terms hold them),
    /// so the pass adds no masses before it.
    bool weighsItsBodies = false;
};

template <class Terms>
std::uint32_t store(detail::ProgramData& p, Terms terms)
{
    auto& all = std::get<std::vector<Terms>>(p.terms);
    all.push_back(std::move(terms));
    return static_cast<std::uint32_t>(all.size() - 1);
}

template <class Terms>
const void* termsAt(const detail::ProgramData& p, std::uint32_t slot)
{
    return &std::get<std::vector<Terms>>(p.terms)[slot];
}

/// The gravity and inertia of one body as its kernel adds them in the program's mode.
patterns::BodyWeight bodyWeight(const detail::ProgramData& p, std::uint32_t body)
{
    const Link& link = p.mechanism.links()[body];
    patterns::BodyWeight w;
    if (!link.mass || p.mode == AnalysisMode::kinematic) return w;
    w.weight = link.mass->mass * p.mechanism.gravity();
    w.com = link.mass->com - link.origin;
    if (p.mode == AnalysisMode::kinetostatic) {
        w.inertialMass = link.mass->mass;
        w.inertia = link.mass->inertia;
    }
    return w;
}

// The kernels that weigh their own bodies (the crank and the RRR dyad: the four-bar's
// backward pass without a separate mass loop); the others' masses are added by the pass.
template <class Terms>
constexpr bool weighsItsBodies = false;
template <>
constexpr bool weighsItsBodies<patterns::CrankTerms> = true;
template <>
constexpr bool weighsItsBodies<patterns::RRRTerms> = true;

template <class Terms>
void weighBodies(const detail::ProgramData&, Terms&)
{
}
template <>
void weighBodies(const detail::ProgramData& p, patterns::CrankTerms& t)
{
    t.weight = bodyWeight(p, t.body);
}
template <>
void weighBodies(const detail::ProgramData& p, patterns::RRRTerms& t)
{
    t.weightI = bodyWeight(p, t.i);
    t.weightJ = bodyWeight(p, t.j);
}

template <class Terms,
          Terms (*Compile)(const Mechanism&, const Plan&, const Group&, const ClosedFormLayout&, std::span<const char>),
          patterns::ForwardResult (*Forward)(const Terms&, std::span<BodyState>, const patterns::Drivers&, Stage),
          bool (*Backward)(const Terms&, std::span<const BodyState>, std::span<Wrench>, std::span<JointReaction>,
                           std::span<double>)>
constexpr KernelEntry entry(std::string_view name, AngleUse angles, bool (*match)(const ClosedFormLayout&))
{
    return {
        name,
        angles,
        match,
        nullptr,
        [](detail::ProgramData& p, const Group& group, const ClosedFormLayout* layout, std::span<const char> keep) {
            Terms terms = Compile(p.mechanism, p.plan, group, *layout, keep);
            weighBodies(p, terms);
            return store(p, std::move(terms));
        },
        termsAt<Terms>,
        [](const void* terms, const MotionPass& pass, Stage last) {
            return Forward(*static_cast<const Terms*>(terms), pass.bodies, pass.drivers, last);
        },
        [](const void* terms, const ForcePass& pass) {
            return Backward(*static_cast<const Terms*>(terms), pass.bodies, pass.effective, pass.reactions,
                            pass.efforts);
        },
        weighsItsBodies<Terms>,
    };
}

// The crank's and the RRR dyad's units, in the catalogue's shape.
patterns::CrankTerms compileCrank(const Mechanism& m, const Plan& plan, const Group&, const ClosedFormLayout& layout,
                                  std::span<const char>)
{
    return patterns::compileCrank(m, plan, layout);
}
patterns::RRRTerms compileRRR(const Mechanism& m, const Plan& plan, const Group& group, const ClosedFormLayout& layout,
                              std::span<const char> keepAngle)
{
    patterns::RRRTerms t = patterns::compileRRR(m, plan, group, layout);
    t.keepAngleI = keepAngle[t.i] != 0;
    t.keepAngleJ = keepAngle[t.j] != 0;
    return t;
}
patterns::ForwardResult crankForward(const patterns::CrankTerms& t, std::span<BodyState> bodies,
                                     const patterns::Drivers& d, Stage last)
{
    patterns::crankForward(t, bodies, d.x[t.driver], d.xd[t.driver], d.xdd[t.driver], last);
    return {};
}
bool crankBackward(const patterns::CrankTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                   std::span<JointReaction> reactions, std::span<double> efforts)
{
    patterns::crankBackward(t, bodies, effective, reactions, efforts);
    return true;
}
patterns::ForwardResult rrrForward(const patterns::RRRTerms& t, std::span<BodyState> bodies, const patterns::Drivers&,
                                   Stage last)
{
    return patterns::rrrForward(t, bodies, last);
}
bool rrrBackward(const patterns::RRRTerms& t, std::span<const BodyState> bodies, std::span<Wrench> effective,
                 std::span<JointReaction> reactions, std::span<double>)
{
    return patterns::rrrBackward(t, bodies, effective, reactions);
}

// The triad's and the driven dyad's units: matched from the group's rows (the plan solves
// these groups numerically); a configuration they decline is handed to the numeric solve.
bool matchTriad(const Mechanism& m, const Plan& plan, const Group& group)
{
    return plan.method == Method::plan && patterns::matchTriad(m, plan, group);
}
constexpr patterns::ForwardResult handOver{Finding{}, Stage::position, true};

constexpr KernelEntry kTriad{
    "triad",
    AngleUse::allRows,
    nullptr,
    matchTriad,
    [](detail::ProgramData& p, const Group& group, const ClosedFormLayout*, std::span<const char>) {
        return store(p, patterns::compileTriad(p.mechanism, group));
    },
    termsAt<patterns::TriadTerms>,
    [](const void* terms, const MotionPass& pass, Stage last) {
        return patterns::triadForward(*static_cast<const patterns::TriadTerms*>(terms), pass.bodies, last)
                   ? patterns::ForwardResult{}
                   : handOver;
    },
    [](const void* terms, const ForcePass& pass) {
        return patterns::triadBackward(*static_cast<const patterns::TriadTerms*>(terms), pass.bodies, pass.effective,
                                       pass.reactions);
    },
};

/// A kernel of a driven group (drivenDyad, cylinderRRR, cylinderDyad): matched from the
/// group's rows on the plan method, its forward handing a configuration it declines to the
/// numeric solve.
template <class Terms, std::optional<Terms> (*Match)(const Mechanism&, const Plan&, const Group&),
          bool (*Forward)(const Terms&, std::span<BodyState>, double, double, double, Stage),
          bool (*Backward)(const Terms&, std::span<const BodyState>, std::span<Wrench>, std::span<JointReaction>,
                           std::span<double>)>
constexpr KernelEntry drivenEntry(std::string_view name)
{
    return {
        name,
        AngleUse::allRows,
        nullptr,
        [](const Mechanism& m, const Plan& plan, const Group& group) {
            return plan.method == Method::plan && Match(m, plan, group).has_value();
        },
        [](detail::ProgramData& p, const Group& group, const ClosedFormLayout*, std::span<const char>) {
            return store(p, *Match(p.mechanism, p.plan, group));
        },
        termsAt<Terms>,
        [](const void* terms, const MotionPass& pass, Stage last) {
            const auto& t = *static_cast<const Terms*>(terms);
            const patterns::Drivers& d = pass.drivers;
            return Forward(t, pass.bodies, d.x[t.driver], d.xd[t.driver], d.xdd[t.driver], last)
                       ? patterns::ForwardResult{}
                       : handOver;
        },
        [](const void* terms, const ForcePass& pass) {
            return Backward(*static_cast<const Terms*>(terms), pass.bodies, pass.effective, pass.reactions,
                            pass.efforts);
        },
    };
}

/// Indexed by KernelKind.
constexpr std::array<KernelEntry, 15> kKernels{
    entry<patterns::CrankTerms, compileCrank, crankForward, crankBackward>("crank", AngleUse::driverRow,
                                                                           patterns::matchCrank),
    entry<patterns::SliderTerms, patterns::compileSlider, patterns::sliderForward, patterns::sliderBackward>(
        "slider", AngleUse::copiedWhenKept, patterns::matchSlider),
    entry<patterns::RevoluteDistanceTerms, patterns::compileRevoluteDistance, patterns::revoluteDistanceForward,
          patterns::revoluteDistanceBackward>("revoluteDistance", AngleUse::none, patterns::matchRevoluteDistance),
    entry<patterns::RevoluteSlotTerms, patterns::compileRevoluteSlot, patterns::revoluteSlotForward,
          patterns::revoluteSlotBackward>("revoluteSlot", AngleUse::none, patterns::matchRevoluteSlot),
    entry<patterns::PrismaticSlotTerms, patterns::compilePrismaticSlot, patterns::prismaticSlotForward,
          patterns::prismaticSlotBackward>("prismaticSlot", AngleUse::copiedWhenKept, patterns::matchPrismaticSlot),
    entry<patterns::RRRTerms, compileRRR, rrrForward, rrrBackward>("RRR", AngleUse::none, patterns::matchRRR),
    entry<patterns::RRPTerms, patterns::compileRRP, patterns::rrpForward, patterns::rrpBackward>(
        "RRP", AngleUse::copiedWhenKept, patterns::matchRRP),
    entry<patterns::RPRTerms, patterns::compileRPR, patterns::rprForward, patterns::rprBackward>("RPR", AngleUse::none,
                                                                                                 patterns::matchRPR),
    entry<patterns::PRPTerms, patterns::compilePRP, patterns::prpForward, patterns::prpBackward>(
        "PRP", AngleUse::copiedWhenKept, patterns::matchPRP),
    entry<patterns::RPPTerms, patterns::compileRPP, patterns::rppForward, patterns::rppBackward>(
        "RPP", AngleUse::copiedWhenKept, patterns::matchRPP),
    kTriad,
    drivenEntry<patterns::DrivenDyadTerms, patterns::matchDrivenDyad, patterns::drivenDyadForward,
                patterns::drivenDyadBackward>("drivenDyad"),
    drivenEntry<patterns::CylinderRRRTerms, patterns::matchCylinderRRR, patterns::cylinderRRRForward,
                patterns::cylinderRRRBackward>("cylinderRRR"),
    drivenEntry<patterns::CylinderDyadTerms, patterns::matchCylinderDyad, patterns::cylinderDyadForward,
                patterns::cylinderDyadBackward>("cylinderDyad"),
    KernelEntry{"numeric", AngleUse::allRows},
};
static_assert(kKernels.size() == static_cast<std::size_t>(KernelKind::numeric) + 1);
static_assert(std::all_of(kKernels.begin(), kKernels.end(),
                          [](const KernelEntry& k) { return (k.forward == nullptr) == (k.backward == nullptr); }),
              "a kernel has both passes or neither (the numeric solve)");

const KernelEntry& kernelOf(KernelKind kind) { return kKernels[static_cast<std::size_t>(kind)]; }

const char* stageName(Stage stage)
{
    switch (stage) {
    case Stage::position: return "position";
    case Stage::velocity: return "velocity";
    case Stage::acceleration: return "acceleration";
    }
    return "";
}

double positionScale(const Mechanism& mechanism)
{
    double scale = mechanism.lengthScale();
    for (const Point& p : mechanism.points()) scale = std::max(scale, p.position.cwiseAbs().maxCoeff());
    return scale;
}

bool sameRow(const Row& a, const Row& b)
{
    return a.kind == b.kind && a.links == b.links && a.joint == b.joint && a.actuator == b.actuator;
}

/// Throws unless `plan` was decomposed from `mechanism` (its rows are the mechanism's rows
/// for its actuators, and its groups index them and the links consistently).
void checkPlan(const Mechanism& mechanism, const Plan& plan)
{
    const std::vector<Row> rows = constraintRows(mechanism, plan.actuators);
    const auto mismatch = [&](const std::string& why) {
        return std::invalid_argument(
            fmt::format("compile: the plan was not decomposed from mechanism '{}': {}", mechanism.name(), why));
    };
    if (rows.size() != plan.rows.size())
        throw mismatch(
            fmt::format("it has {} rows, the mechanism {} for the plan's actuators", plan.rows.size(), rows.size()));
    for (std::size_t r = 0; r < rows.size(); ++r)
        if (!sameRow(rows[r], plan.rows[r])) throw mismatch(fmt::format("row {} differs", r));
    std::vector<int> owner(rows.size(), -1);
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        const Group& group = plan.groups[g];
        if (group.links.empty() || group.rows.size() != 3 * group.links.size())
            throw mismatch(fmt::format("group {} has {} rows for {} bodies", g, group.rows.size(), group.links.size()));
        for (LinkId l : group.links)
            if (l == kGround || l.index() >= mechanism.links().size())
                throw mismatch(fmt::format("group {} names link {}", g, l.index()));
        for (std::uint32_t r : group.rows) {
            if (r >= rows.size() || owner[r] >= 0)
                throw mismatch(fmt::format("group {} names row {} (out of range or in two groups)", g, r));
            owner[r] = static_cast<int>(g);
        }
    }
}

std::string programName(std::uint64_t id, const Mechanism& mechanism, const Plan& plan)
{
    std::string actuators;
    for (ActuatorId a : plan.actuators) actuators += (actuators.empty() ? "" : "+") + mechanism.actuator(a).name;
    return fmt::format("program #{} ({}: {})", id, mechanism.name(), actuators.empty() ? "no actuator" : actuators);
}

/// Marks every group reachable from the marked ones along `arcs` (adjacency by group).
void closeOver(std::vector<char>& marked, const std::vector<std::vector<std::uint32_t>>& arcs)
{
    std::vector<std::uint32_t> stack;
    for (std::uint32_t g = 0; g < marked.size(); ++g)
        if (marked[g]) stack.push_back(g);
    while (!stack.empty()) {
        const std::uint32_t g = stack.back();
        stack.pop_back();
        for (std::uint32_t h : arcs[g])
            if (!marked[h]) {
                marked[h] = 1;
                stack.push_back(h);
            }
    }
}

void checkState(const detail::ProgramData& p, const ProgramState& state, const char* function)
{
    if (state.programId() != p.id)
        throw std::invalid_argument(
            fmt::format("{}: the state was built for {}, not for {}", function, state.programName(), p.name));
}

/// Throws unless `values` holds one finite value per actuator ("solveMotion: ...").
void checkDrivers(const detail::ProgramData& p, std::span<const double> values, const char* what)
{
    if (values.size() != p.plan.actuators.size())
        throw std::invalid_argument(fmt::format("solveMotion: {} {} given for a plan with {} actuators", values.size(),
                                                what, p.plan.actuators.size()));
    for (std::size_t k = 0; k < values.size(); ++k)
        if (!std::isfinite(values[k]))
            throw std::invalid_argument(fmt::format("solveMotion: {} {} is not finite", what, k));
}

/// checkDrivers of the coordinates, rates and accelerations, in that order (out of line:
/// only to name what is wrong).
[[gnu::cold, gnu::noinline]] void throwBadDriverValues(const detail::ProgramData& p, std::span<const double> x,
                                                       std::span<const double> xd, std::span<const double> xdd)
{
    checkDrivers(p, x, "driver coordinates");
    checkDrivers(p, xd, "driver rates");
    checkDrivers(p, xdd, "driver accelerations");
}

/// Throws unless x, xd and xdd each hold one finite value per actuator. The common case
/// is one branch: v·0 is 0 for a finite v and NaN for an infinite or NaN one.
inline void checkDriverValues(const detail::ProgramData& p, std::span<const double> x, std::span<const double> xd,
                              std::span<const double> xdd)
{
    const std::size_t n = p.plan.actuators.size();
    double probe = 0.0;
    if (x.size() == n && xd.size() == n && xdd.size() == n)
        for (std::size_t k = 0; k < n; ++k) probe += x[k] * 0.0 + xd[k] * 0.0 + xdd[k] * 0.0;
    else
        probe = 1.0;
    if (probe != 0.0) throwBadDriverValues(p, x, xd, xdd);
}

/// The group's reactions and efforts from its row multipliers (as solveReactions does):
/// pin rows are the reaction's components, a driver row's −λ is its effort, the other
/// joint rows' generalized forces −J_{r,b}ᵀλ are reduced to the joint's point.
void rowReactions(const detail::ProgramData& p, const Group& group, std::span<const BodyState> bodies,
                  const Eigen::VectorXd& lambda, std::span<JointReaction> reactions, std::span<double> efforts)
{
    const Mechanism& mechanism = p.mechanism;
    for (std::uint32_t r : group.rows) {
        const Row& row = p.plan.rows[r];
        const double value = lambda[static_cast<Eigen::Index>(r)];
        if (row.actuator) {
            const int k = driverIndex(p.plan, row);
            if (k >= 0) efforts[static_cast<std::size_t>(k)] = -value;
            continue;
        }
        if (!row.joint) continue;
        JointReaction& reaction = reactions[row.joint->index()];
        if (row.kind == RowKind::pinX || row.kind == RowKind::pinY) {
            reaction.force[row.kind == RowKind::pinX ? 0 : 1] += value;
            continue;
        }
        addJointRowReaction(mechanism, mechanism.joint(*row.joint), evaluateRow(mechanism, row, bodies, 0.0), bodies,
                            value, reaction);
    }
}

/// The equilibrium of group g through its row multipliers: J_kkᵀλ = W on the scaled block
/// with the group's own workspace. Pushes the rows' forces onto the earlier bodies. Kept out
/// of line: inlined, it makes the backward pass's kernel loop spill.
[[gnu::noinline]] Outcome rowBackward(const detail::ProgramData& p, ProgramState& state, std::uint32_t g,
                                      std::span<const BodyState> bodies)
{
    const Mechanism& mechanism = p.mechanism;
    const Group& group = p.plan.groups[g];
    std::vector<Wrench>& effective = StateAccess::effective(state);
    Eigen::VectorXd& lambda = StateAccess::multipliers(state);
    {
        GroupWorkspace& w = StateAccess::workspaces(state)[g];
        const double length = mechanism.lengthScale();
        assembleGroup(mechanism, p.plan, group, bodies, {}, w, true);
        w.lu.compute(w.jacobian);
        const double rcond = reciprocalCondition(w.lu, w.jacobian, w.scratch);
        const auto singular = [&] {
            return Outcome{classifySingularGroup(mechanism, p.plan, group, bodies), p.labels[g], kReactionsStage,
                           "rcond", rcond};
        };
        if (!(rcond >= kSingularRcond)) return singular();
        for (std::size_t k = 0; k < group.links.size(); ++k) {
            const Wrench& wrench = effective[group.links[k].index()];
            w.rhs.segment<3>(static_cast<Eigen::Index>(3 * k)) << wrench.force.x(), wrench.force.y(),
                wrench.moment / length;
        }
        solveWith(w.lu, w.rhs, w.step, w.scratch, true);
        if (!w.step.allFinite()) return singular();
        for (std::size_t i = 0; i < group.rows.size(); ++i)
            lambda[group.rows[i]] = rowScale(p.plan.rows[group.rows[i]], length) * w.step[static_cast<Eigen::Index>(i)];
    }
    for (std::uint32_t r : group.rows)
        if (!std::isfinite(lambda[r]))
            return Outcome{StepStatus::singular, p.labels[g], kReactionsStage, "multiplier", 0.0};
    // The rows' forces on the earlier bodies they touch: −J_{r,b}ᵀλ_r.
    for (std::uint32_t r : group.rows) {
        const Row& row = p.plan.rows[r];
        const auto earlier = [&](LinkId l) {
            return l != kGround && std::find(group.links.begin(), group.links.end(), l) == group.links.end();
        };
        if (!earlier(row.links[0]) && !earlier(row.links[1])) continue;
        const RowTerms terms = evaluateRow(mechanism, row, bodies, 0.0);
        for (int side = 0; side < 2; ++side) {
            if (!earlier(row.links[side])) continue;
            const auto& d = side == 0 ? terms.d0 : terms.d1;
            Wrench& w = effective[row.links[side].index()];
            w.force -= lambda[r] * Vec2(d[0], d[1]);
            w.moment -= lambda[r] * d[2];
        }
    }
    std::vector<JointReaction>& reactions = StateAccess::reactions(state);
    for (std::uint32_t r : group.rows)
        if (p.plan.rows[r].joint) reactions[p.plan.rows[r].joint->index()] = JointReaction{};
    rowReactions(p, group, bodies, lambda, reactions, StateAccess::efforts(state));
    return Outcome::success();
}

// The debug messages of the passes, out of line (the kernel loops stay small).
[[gnu::cold, gnu::noinline]] void logHandOver(std::string_view kernel, const std::string& group)
{
    logger()->debug("{} kernel of {}: not clearly regular here, solving it numerically", kernel, group);
}
[[gnu::cold, gnu::noinline]] void logSingularEquilibrium(const std::string& group)
{
    logger()->debug("closed-form reactions of {} unavailable; solving numerically", group);
}

/// The outcome of a kernel's failure, named after its group and stage (out of line: rare).
[[gnu::cold, gnu::noinline]] void nameFailure(const patterns::ForwardResult& result, const std::string& group,
                                              Outcome& failure)
{
    failure = named(result.finding, group, stageName(result.stage));
}

/// Group g by the local Newton solve (its numeric kernel, or a configuration its closed
/// form declined); on failure the stage and the outcome. Out of line: the kernel loop
/// stays small.
[[gnu::noinline]] void numericForward(const detail::ProgramData& p, ProgramState& state, std::uint32_t g,
                                      const MotionPass& pass, Stage last, std::size_t& failedAt, Outcome& failure)
{
    const patterns::Drivers& d = pass.drivers;
    const std::array<std::span<const double>, 3> values{d.x, d.xd, d.xdd};
    double scale = p.positionScale;
    Stage failedStage = Stage::position;
    Outcome outcome =
        solveGroupKinematics(p.mechanism, p.plan, g, pass.bodies, StateAccess::workspaces(state)[g], values,
                             Stage::position, last, StateAccess::x(state), scale, SolveOptions{}, failedStage);
    if (!outcome.ok()) {
        failedAt = static_cast<std::size_t>(failedStage);
        failure = std::move(outcome);
    }
}

void clearForces(ProgramState& state)
{
    for (JointReaction& r : StateAccess::reactions(state)) r = JointReaction{};
    for (double& e : StateAccess::efforts(state)) e = 0.0;
}

/// Every backward group writes all of its joints' reactions and its efforts (the others
/// stay zero), so a pass needs no clearing first; a failure clears everything.
/// The outcome is written only on failure (the caller's stays ok otherwise).
[[gnu::always_inline]] inline void backwardPass(const detail::ProgramData& p, ProgramState& state,
                                                std::span<const BodyState> bodies, Outcome& outcome)
{
    std::vector<Wrench>& effective = StateAccess::effective(state);
    std::vector<JointReaction>& reactions = StateAccess::reactions(state);
    std::vector<double>& efforts = StateAccess::efforts(state);
    // The loads on every body (none in kinematic mode); each group's gravity and inertia
    // when the pass reaches it.
    if (p.loads)
        bodyWrenches(p.mechanism, bodies, p.mode, std::span<const MassTerm>{}, effective);
    else
        std::fill(effective.begin(), effective.end(), Wrench{});
    const Vec2 gravity = p.mechanism.gravity();
    const bool inertial = p.mode == AnalysisMode::kinetostatic;
    const ForcePass pass{bodies, effective, reactions, efforts};
    for (const detail::ProgramStep& step : p.backwardSteps) {
        for (std::uint32_t k = step.massBegin; k < step.massEnd; ++k) {
            const MassTerm& term = p.masses[k];
            addMassWrench(term, bodies[term.link], gravity, inertial, effective[term.link]);
        }
        // The closed-form kernels' singular cases fall back to the numeric equilibrium
        // (which tells a dead point from a singularity of the motion).
        if (!step.kernel || !step.kernel->backward(step.terms, pass)) {
            if (step.kernel) {
                logSingularEquilibrium(p.labels[step.group]);
                // A kernel declines before it weighs its bodies: the rows' solve needs their masses.
                if (step.kernel->weighsItsBodies)
                    for (std::uint32_t k = p.massBegin[step.group]; k < p.massBegin[step.group + 1]; ++k) {
                        const MassTerm& term = p.masses[k];
                        addMassWrench(term, bodies[term.link], gravity, inertial, effective[term.link]);
                    }
            }
            Outcome rows = rowBackward(p, state, step.group, bodies);
            if (!rows.ok()) {
                clearForces(state);
                outcome = std::move(rows);
                return;
            }
        }
        // Normal forces of the group's prismatic and slot joints, from their reactions.
        for (std::uint32_t k = step.normalBegin; k < step.normalEnd; ++k) {
            const Joint& joint = p.mechanism.joints()[p.nonRevolute[k]];
            const Vec2 normal = bodies[joint.links[0].index()].turn(perp(joint.axis));
            reactions[p.nonRevolute[k]].normal = reactions[p.nonRevolute[k]].force.dot(normal);
        }
    }
}

}  // namespace

// ---------------------------------------------------------------------------------------

Outputs Outputs::kinematics()
{
    Outputs o;
    o.allReactions = false;
    o.efforts = false;
    return o;
}

Outputs Outputs::effortsOnly()
{
    Outputs o;
    o.allMotion = false;
    o.angles = false;
    o.allReactions = false;
    return o;
}

Outputs Outputs::reactions(std::vector<JointId> joints)
{
    Outputs o;
    o.allMotion = false;
    o.angles = false;
    o.allReactions = false;
    o.reactionsAt = std::move(joints);
    o.efforts = false;
    return o;
}

Outputs Outputs::motionOfPoints(const Mechanism& mechanism, std::span<const PointId> points)
{
    Outputs o;
    o.allMotion = false;
    o.angles = false;
    o.allReactions = false;
    o.efforts = false;
    for (PointId p : points) {
        if (p.index() >= mechanism.points().size())
            throw std::invalid_argument(fmt::format("Outputs::motionOfPoints: point {} of a mechanism with {} points",
                                                    p.index(), mechanism.points().size()));
        for (std::uint32_t l = 1; l < mechanism.links().size(); ++l)
            if (mechanism.links()[l].hasPoint(p)) {
                o.motionOf.push_back(LinkId{l});
                break;
            }
    }
    return o;
}

std::string_view toString(KernelKind kind)
{
    const auto k = static_cast<std::size_t>(kind);
    return k < kKernels.size() ? kKernels[k].name : "";
}

std::uint64_t Program::id() const { return programData(*this).id; }
const std::string& Program::name() const { return programData(*this).name; }
const Mechanism& Program::mechanism() const { return programData(*this).mechanism; }
const Plan& Program::plan() const { return programData(*this).plan; }
const Outputs& Program::outputs() const { return programData(*this).outputs; }
KernelKind Program::kernel(std::size_t group) const { return programData(*this).kinds.at(group); }
bool Program::runsForward(std::size_t group) const { return programData(*this).forwardNeeded.at(group) != 0; }
bool Program::runsBackward(std::size_t group) const { return programData(*this).backwardNeeded.at(group) != 0; }
bool Program::computesForces() const { return programData(*this).forces; }

std::optional<detail::BlockProgram> detail::blockProgram(const Program& program)
{
    const ProgramData& p = programData(program);
    if (p.loads) return std::nullopt;
    const auto convert = [&](const std::vector<ProgramStep>& steps, std::vector<BlockStep>& into) {
        for (const ProgramStep& step : steps) {
            if (!step.kernel || step.massBegin != step.massEnd) return false;
            const KernelKind kind = p.kinds[step.group];
            if (kind == KernelKind::crank) {
                const auto* crank = static_cast<const patterns::CrankTerms*>(step.terms);
                if (crank->reference != 0) return false;
                into.push_back({crank, nullptr});
            }
            else if (kind == KernelKind::RRR)
                into.push_back({nullptr, static_cast<const patterns::RRRTerms*>(step.terms)});
            else
                return false;
        }
        return true;
    };
    BlockProgram block;
    if (!convert(p.forwardSteps, block.forward) || !convert(p.backwardSteps, block.backward)) return std::nullopt;
    return block;
}

Program compile(const Mechanism& mechanism, const Plan& plan, const Outputs& outputs)
{
    checkPlan(mechanism, plan);
    const std::size_t links = mechanism.links().size();
    const std::size_t joints = mechanism.joints().size();
    for (LinkId l : outputs.motionOf)
        if (l.index() >= links)
            throw std::invalid_argument(
                fmt::format("compile: the outputs name link {}, the mechanism has {} links", l.index(), links));
    for (JointId j : outputs.reactionsAt)
        if (j.index() >= joints)
            throw std::invalid_argument(
                fmt::format("compile: the outputs name joint {}, the mechanism has {} joints", j.index(), joints));

    auto p = std::make_shared<detail::ProgramData>(mechanism, plan);
    p->id = nextProgramId.fetch_add(1);
    p->name = programName(p->id, mechanism, plan);
    p->outputs = outputs;
    p->mode = outputs.mode.value_or(mechanism.analysis());
    p->positionScale = positionScale(mechanism);
    p->loads = !mechanism.loads().empty();
    Plan& own = p->plan;
    if (own.closedForms.size() != own.groups.size()) cacheClosedFormLayouts(p->mechanism, own);
    const std::size_t groups = own.groups.size();

    // Which group owns each body and row; which groups use which (a row of h touching a
    // body of g: h depends on g).
    std::vector<int> groupOfLink(links, -1);
    for (std::uint32_t g = 0; g < groups; ++g)
        for (LinkId l : own.groups[g].links) groupOfLink[l.index()] = static_cast<int>(g);
    std::vector<int> groupOfJoint(joints, -1);
    std::vector<std::vector<std::uint32_t>> uses(groups), usedBy(groups);
    for (std::uint32_t g = 0; g < groups; ++g)
        for (std::uint32_t r : own.groups[g].rows) {
            const Row& row = own.rows[r];
            if (row.joint) groupOfJoint[row.joint->index()] = static_cast<int>(g);
            for (LinkId l : row.links) {
                const int h = groupOfLink[l.index()];
                if (h < 0 || h == static_cast<int>(g)) continue;
                if (std::find(uses[g].begin(), uses[g].end(), static_cast<std::uint32_t>(h)) == uses[g].end()) {
                    uses[g].push_back(static_cast<std::uint32_t>(h));
                    usedBy[static_cast<std::size_t>(h)].push_back(g);
                }
            }
        }

    // Backward: the groups holding a requested reaction or effort and every group that
    // pushes its reactions onto them (the groups using them, transitively).
    p->forces =
        p->mode != AnalysisMode::kinematic && (outputs.efforts || outputs.allReactions || !outputs.reactionsAt.empty());
    std::vector<char> backward(groups, 0);
    if (p->forces) {
        for (std::uint32_t g = 0; g < groups; ++g) {
            if (outputs.allReactions) backward[g] = 1;
            if (outputs.efforts)
                for (std::uint32_t r : own.groups[g].rows)
                    if (own.rows[r].actuator) backward[g] = 1;
        }
        for (JointId j : outputs.reactionsAt)
            if (groupOfJoint[j.index()] >= 0) backward[static_cast<std::size_t>(groupOfJoint[j.index()])] = 1;
        closeOver(backward, usedBy);
    }
    // Forward: the groups of the requested motion, of the backward pass and of the bodies
    // a spring ties to those, with every group they use, transitively.
    std::vector<char> forward = backward;
    for (std::uint32_t g = 0; g < groups; ++g)
        if (outputs.allMotion) forward[g] = 1;
    for (LinkId l : outputs.motionOf)
        if (groupOfLink[l.index()] >= 0) forward[static_cast<std::size_t>(groupOfLink[l.index()])] = 1;
    if (p->forces)
        for (const Load& load : mechanism.loads()) {
            if (load.type != LoadType::spring) continue;
            const int g0 = groupOfLink[load.links[0].index()];
            const int g1 = groupOfLink[load.links[1].index()];
            const bool touches0 = g0 >= 0 && backward[static_cast<std::size_t>(g0)];
            const bool touches1 = g1 >= 0 && backward[static_cast<std::size_t>(g1)];
            if ((touches0 || touches1) && g0 >= 0) forward[static_cast<std::size_t>(g0)] = 1;
            if ((touches0 || touches1) && g1 >= 0) forward[static_cast<std::size_t>(g1)] = 1;
        }
    closeOver(forward, uses);
    p->forwardNeeded = forward;
    p->backwardNeeded = backward;
    for (std::uint32_t g = 0; g < groups; ++g)
        if (forward[g]) p->forward.push_back(g);
    for (std::uint32_t g = static_cast<std::uint32_t>(groups); g-- > 0;)
        if (backward[g]) p->backward.push_back(g);

    // The bodies whose unwrapped angle is kept: the requested ones, the references of the
    // crank drivers, and every body a row of a group solved through its rows touches (their
    // residuals and Newton iterations read the angle).
    std::vector<char> keepAngle(links, 0);
    if (outputs.angles) {
        if (outputs.allMotion) std::fill(keepAngle.begin(), keepAngle.end(), 1);
        for (LinkId l : outputs.motionOf) keepAngle[l.index()] = 1;
    }

    // Kernels: the first of the catalogue whose pattern the group's layout fits.
    p->kinds.assign(groups, KernelKind::numeric);
    p->slot.assign(groups, 0);
    for (std::uint32_t g = 0; g < groups; ++g) {
        p->labels.push_back(own.groups[g].label(mechanism));
        const std::optional<ClosedFormLayout>& layout = own.closedForms[g];
        const bool closedForm = own.groups[g].solver == SolverKind::closedForm && layout;
        for (std::size_t k = 0; k < kKernels.size(); ++k)
            if (closedForm ? kKernels[k].match && kKernels[k].match(*layout)
                           : kKernels[k].matchGroup && kKernels[k].matchGroup(mechanism, own, own.groups[g])) {
                p->kinds[g] = static_cast<KernelKind>(k);
                break;
            }
    }
    // A kernel reads the angle only of the bodies its rows touch: a crank that of its
    // driver's reference always, the other kernels only to copy it onto a body whose angle
    // is kept; the numeric solves read every angle of their rows. Later groups first, so
    // that what a group needs reaches the groups before it.
    for (std::uint32_t g = static_cast<std::uint32_t>(groups); g-- > 0;) {
        const Group& group = own.groups[g];
        const bool kept =
            std::any_of(group.links.begin(), group.links.end(), [&](LinkId l) { return keepAngle[l.index()] != 0; });
        for (std::uint32_t r : group.rows) {
            const Row& row = own.rows[r];
            const AngleUse use = kernelOf(p->kinds[g]).angles;
            const bool reads = use == AngleUse::allRows || (use == AngleUse::driverRow && row.actuator) ||
                               (use == AngleUse::copiedWhenKept && kept);
            if (reads)
                for (LinkId l : row.links) keepAngle[l.index()] = 1;
        }
    }
    keepAngle[0] = 1;
    for (std::uint32_t g = 0; g < groups; ++g) {
        const KernelEntry& kernel = kernelOf(p->kinds[g]);
        if (kernel.compile)
            p->slot[g] =
                kernel.compile(*p, own.groups[g], own.closedForms[g] ? &*own.closedForms[g] : nullptr, keepAngle);
    }
    p->termsOf.assign(groups, nullptr);
    for (std::uint32_t g = 0; g < groups; ++g)
        if (kernelOf(p->kinds[g]).termsAt) p->termsOf[g] = kernelOf(p->kinds[g]).termsAt(*p, p->slot[g]);

    // Masses by group, and the joints with a normal force.
    p->massBegin.assign(1, 0);
    p->normalBegin.assign(1, 0);
    for (std::uint32_t g = 0; g < groups; ++g) {
        for (LinkId l : own.groups[g].links) {
            const Link& link = mechanism.links()[l.index()];
            if (link.mass)
                p->masses.push_back({l.index(), link.mass->mass, link.mass->com - link.origin, link.mass->inertia});
        }
        p->massBegin.push_back(static_cast<std::uint32_t>(p->masses.size()));
        for (std::uint32_t j = 0; j < joints; ++j)
            if (groupOfJoint[j] == static_cast<int>(g) && mechanism.joints()[j].type != JointType::revolute)
                p->nonRevolute.push_back(j);
        p->normalBegin.push_back(static_cast<std::uint32_t>(p->nonRevolute.size()));
    }
    const auto step = [&](std::uint32_t g) {
        const KernelEntry& kernel = kernelOf(p->kinds[g]);
        const bool weighed = p->mode != AnalysisMode::kinematic && !kernel.weighsItsBodies;
        return detail::ProgramStep{kernel.forward ? &kernel : nullptr,
                                   p->termsOf[g],
                                   g,
                                   p->massBegin[g],
                                   weighed ? p->massBegin[g + 1] : p->massBegin[g],
                                   p->normalBegin[g],
                                   p->normalBegin[g + 1]};
    };
    for (std::uint32_t g : p->forward) p->forwardSteps.push_back(step(g));
    for (std::uint32_t g : p->backward) p->backwardSteps.push_back(step(g));

    Program program;
    program.data_ = std::move(p);
    return program;
}

// ---------------------------------------------------------------------------------------

ProgramState::ProgramState(const Program& program)
{
    const detail::ProgramData& p = programData(program);
    const Mechanism& mechanism = p.mechanism;
    programId_ = p.id;
    programName_ = p.name;
    drawn_.resize(mechanism.links().size());
    for (std::size_t l = 0; l < drawn_.size(); ++l) drawn_[l].r = mechanism.links()[l].origin;
    bodies_ = drawn_;
    const std::size_t actuators = p.plan.actuators.size();
    x_.resize(actuators);
    for (std::size_t k = 0; k < actuators; ++k) x_[k] = drawnCoordinate(mechanism, p.plan.actuators[k]);
    xd_.assign(actuators, 0.0);
    xdd_.assign(actuators, 0.0);
    workspaces_.resize(p.plan.groups.size());
    for (std::size_t g = 0; g < p.plan.groups.size(); ++g) {
        const auto rows = static_cast<Eigen::Index>(p.plan.groups[g].rows.size());
        GroupWorkspace& w = workspaces_[g];
        w.jacobian.setZero(rows, rows);
        w.residual.setZero(rows);
        w.step.setZero(rows);
        w.rhs.setZero(rows);
        w.lu = Eigen::PartialPivLU<Eigen::MatrixXd>(rows);
        assembleGroup(mechanism, p.plan, p.plan.groups[g], bodies_, x_, w, true);
        w.lu.compute(w.jacobian);
    }
    multipliers_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(p.plan.rows.size()));
    effective_.resize(mechanism.links().size());
    reactions_.resize(mechanism.joints().size());
    efforts_.assign(actuators, 0.0);
}

void ProgramState::reset()
{
    bodies_ = drawn_;
    for (JointReaction& r : reactions_) r = JointReaction{};
    for (double& e : efforts_) e = 0.0;
}

namespace {

/// The forward pass (solveMotion without its checks); the outcome is written only on failure.
[[gnu::always_inline]] inline void forwardPass(const detail::ProgramData& p, ProgramState& state,
                                               std::span<const double> x, std::span<const double> xd,
                                               std::span<const double> xdd, Outcome& failure)
{
    const MotionPass pass{StateAccess::bodies(state), patterns::Drivers{x, xd, xdd}};
    std::size_t failedAt = 3;  // the first stage that failed in some group
    for (const detail::ProgramStep& step : p.forwardSteps) {
        if (failedAt == 0) break;  // nothing left to solve in the later groups
        const auto last = static_cast<Stage>(failedAt - 1);
        if (step.kernel) {
            const patterns::ForwardResult result = step.kernel->forward(step.terms, pass, last);
            if (!result.handOver) {
                if (!result.finding.ok()) {
                    failedAt = static_cast<std::size_t>(result.stage);
                    nameFailure(result, p.labels[step.group], failure);
                }
                continue;
            }
            logHandOver(step.kernel->name, p.labels[step.group]);
        }
        numericForward(p, state, step.group, pass, last, failedAt, failure);
    }
    // The driver values of the stages solved everywhere (element by element: a handful of
    // values, where std::copy of each array compiles to a memmove call).
    double* storedX = StateAccess::x(state).data();
    double* storedXd = StateAccess::xd(state).data();
    double* storedXdd = StateAccess::xdd(state).data();
    if (failedAt == 3)
        for (std::size_t k = 0; k < x.size(); ++k) {
            storedX[k] = x[k];
            storedXd[k] = xd[k];
            storedXdd[k] = xdd[k];
        }
    else
        for (std::size_t k = 0; k < x.size(); ++k) {
            if (failedAt > 0) storedX[k] = x[k];
            if (failedAt > 1) storedXd[k] = xd[k];
        }
}

}  // namespace

Outcome solveMotion(const Program& program, ProgramState& state, std::span<const double> x, std::span<const double> xd,
                    std::span<const double> xdd)
{
    const detail::ProgramData& p = programData(program);
    checkState(p, state, "solveMotion");
    checkDriverValues(p, x, xd, xdd);
    Outcome outcome;
    forwardPass(p, state, x, xd, xdd, outcome);
    return outcome;
}

Outcome solveForces(const Program& program, ProgramState& state)
{
    const detail::ProgramData& p = programData(program);
    checkState(p, state, "solveForces");
    Outcome outcome;
    if (p.forces) backwardPass(p, state, StateAccess::bodies(state), outcome);
    return outcome;
}

Outcome solveForces(const Program& program, ProgramState& state, std::span<const BodyState> motion)
{
    const detail::ProgramData& p = programData(program);
    checkState(p, state, "solveForces");
    if (motion.size() != p.mechanism.links().size())
        throw std::invalid_argument(
            fmt::format("solveForces: {} body states for {} links", motion.size(), p.mechanism.links().size()));
    Outcome outcome;
    if (p.forces) backwardPass(p, state, motion, outcome);
    return outcome;
}

Outcome evaluate(const Program& program, ProgramState& state, std::span<const double> x, std::span<const double> xd,
                 std::span<const double> xdd)
{
    const detail::ProgramData& p = programData(program);
    checkState(p, state, "solveMotion");
    checkDriverValues(p, x, xd, xdd);
    Outcome outcome;
    forwardPass(p, state, x, xd, xdd, outcome);
    if (!outcome.ok())
        clearForces(state);
    else if (p.forces)
        backwardPass(p, state, StateAccess::bodies(state), outcome);
    return outcome;
}

}  // namespace dyad
