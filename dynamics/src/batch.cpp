// Batched and parallel evaluation (dyad/dynamics/batch.hpp). The motion of a batch runs
// step after step through solveMotion (the angle unwrap and the numeric warm starts carry
// from one step to the next) unless the program's motion is stateless (crank and RRR
// kernels: chunks on threads, the angle unwrap a prefix pass); the force solves depend on
// their step's motion only, so they run in blocks on per-thread states.
// Each value is computed by the same code on the same inputs as evaluate() would, hence
// bitwise the same for any number of threads.
#include "dyad/dynamics/batch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include "batch_blocks.hpp"

#ifdef DYAD_HAS_TBB
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace dyad {

/// The private parts of a result, for the passes below.
struct BatchAccess {
    static void recordMotion(BatchResult& result, std::size_t step, std::span<const BodyState> bodies)
    {
        for (std::size_t slot = 0; slot < result.bodies_.size(); ++slot) {
            const BodyState& b = bodies[result.bodies_[slot].index()];
            MotionSeries& m = result.motion_[slot];
            m.x[step] = b.r.x();
            m.y[step] = b.r.y();
            m.phi[step] = b.phi;
            m.c[step] = b.c;
            m.s[step] = b.s;
            m.vx[step] = b.v.x();
            m.vy[step] = b.v.y();
            m.omega[step] = b.omega;
            m.ax[step] = b.a.x();
            m.ay[step] = b.a.y();
            m.alpha[step] = b.alpha;
        }
    }

    static void recordForces(BatchResult& result, std::size_t step, const ProgramState& state)
    {
        const std::span<const JointReaction> reactions = state.reactions();
        for (std::size_t slot = 0; slot < result.joints_.size(); ++slot) {
            const JointReaction& r = reactions[result.joints_[slot].index()];
            ReactionSeries& series = result.reactions_[slot];
            series.fx[step] = r.force.x();
            series.fy[step] = r.force.y();
            series.normal[step] = r.normal;
            series.moment[step] = r.moment;
        }
        const std::span<const double> efforts = state.efforts();
        for (std::size_t k = 0; k < result.efforts_.size(); ++k) result.efforts_[k][step] = efforts[k];
    }

    static void clearForces(BatchResult& result, std::size_t step)
    {
        for (ReactionSeries& series : result.reactions_)
            series.fx[step] = series.fy[step] = series.normal[step] = series.moment[step] = 0.0;
        for (std::vector<double>& effort : result.efforts_) effort[step] = 0.0;
    }

    static MotionSeries& motion(BatchResult& result, LinkId link)
    {
        return result.motion_[static_cast<std::size_t>(result.bodySlot_[link.index()])];
    }
    /// The series of a link / joint, null when the result does not record it.
    static MotionSeries* recorded(BatchResult& result, std::size_t link)
    {
        const int slot = result.bodySlot_[link];
        return slot < 0 ? nullptr : &result.motion_[static_cast<std::size_t>(slot)];
    }
    static ReactionSeries* recordedReaction(BatchResult& result, std::size_t joint)
    {
        const int slot = result.jointSlot_[joint];
        return slot < 0 ? nullptr : &result.reactions_[static_cast<std::size_t>(slot)];
    }
    static std::vector<ReactionSeries>& reactions(BatchResult& result) { return result.reactions_; }
    static std::vector<std::vector<double>>& efforts(BatchResult& result) { return result.efforts_; }
    static std::vector<StepStatus>& status(BatchResult& result) { return result.status_; }
    static std::vector<std::pair<std::size_t, Outcome>>& failures(BatchResult& result) { return result.failures_; }
};

/// The unwrapped angles of a state, for a batch whose angles were unwrapped after its motion.
struct BatchStateAccess {
    static double& phi(ProgramState& state, LinkId link) { return state.bodies_[link.index()].phi; }
    static std::vector<BodyState>& bodies(ProgramState& state) { return state.bodies_; }
    static std::vector<double>& x(ProgramState& state) { return state.x_; }
    static std::vector<double>& xd(ProgramState& state) { return state.xd_; }
    static std::vector<double>& xdd(ProgramState& state) { return state.xdd_; }
};

namespace {

using Failures = std::vector<std::pair<std::size_t, Outcome>>;

/// Steps per block of the parallel passes: enough to amortise a task, few enough to balance.
constexpr std::size_t kBlock = 512;

#ifdef DYAD_HAS_TBB
/// A parallel_for body that reaches the tasks through an atomic pointer: the hand-over that
/// oneTBB does inside libtbb (not instrumented) is then visible to ThreadSanitizer (preset
/// tsan), and each task releases its writes to the caller.
template <class Context>
class Relay {
public:
    explicit Relay(Context* context) { context_.store(context, std::memory_order_release); }
    Relay(const Relay& other)
    {
        context_.store(other.context_.load(std::memory_order_acquire), std::memory_order_release);
    }
    Relay& operator=(const Relay&) = delete;
    ~Relay() = default;
    void operator()(std::size_t i) const
    {
        Context* context = context_.load(std::memory_order_acquire);
        (*context->body)(i);
        (void)context->done.fetch_add(1, std::memory_order_acq_rel);
    }

private:
    std::atomic<Context*> context_;
};

/// Calls body(i) for every i in [0, count) on up to `threads` threads; returns when all
/// are done, their writes visible to the caller.
template <class Body>
void forEach(unsigned threads, std::size_t count, const Body& body)
{
    struct Context {
        const Body* body;
        std::atomic<std::size_t> done{0};
    };
    Context context{&body};
    tbb::task_arena arena(static_cast<int>(threads));
    arena.execute([&] { tbb::parallel_for(std::size_t{0}, count, Relay<Context>(&context)); });
    (void)context.done.load(std::memory_order_acquire);
}
#endif

void checkResult(const Program& program, const BatchResult& result, const char* function)
{
    if (result.programId() != program.id())
        throw std::invalid_argument(
            fmt::format("{}: the result was built for {}, not for {}", function, result.programName(), program.name()));
}

void checkState(const Program& program, const ProgramState& state, const char* function)
{
    if (state.programId() != program.id())
        throw std::invalid_argument(
            fmt::format("{}: the state was built for {}, not for {}", function, state.programName(), program.name()));
}

void checkDrivers(const Program& program, const BatchDrivers& drivers, std::size_t steps, const char* function)
{
    const std::size_t expected = steps * program.plan().actuators.size();
    const std::pair<std::span<const double>, const char*> spans[] = {
        {drivers.x, "driver coordinates"}, {drivers.xd, "driver rates"}, {drivers.xdd, "driver accelerations"}};
    for (const auto& [values, what] : spans) {
        if (values.size() != expected)
            throw std::invalid_argument(fmt::format("{}: {} {} given for {} steps of a plan with {} actuators",
                                                    function, values.size(), what, steps,
                                                    program.plan().actuators.size()));
        const auto bad = std::find_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); });
        if (bad != values.end())
            throw std::invalid_argument(fmt::format("{}: {} {} is not finite", function, what, bad - values.begin()));
    }
}

unsigned threadCount(unsigned threads)
{
#ifdef DYAD_HAS_TBB
    const auto available = static_cast<unsigned>(tbb::this_task_arena::max_concurrency());
    return threads == 0 ? std::max(available, 1u) : std::min(threads, std::max(available, 1u));
#else
    (void)threads;
    return 1;
#endif
}

#ifdef DYAD_HAS_TBB
void mergeFailures(Failures& into, std::vector<Failures>& parts)
{
    for (Failures& part : parts) into.insert(into.end(), part.begin(), part.end());
    std::sort(into.begin(), into.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
}
#endif

/// The forces of step `step` from its solved motion `bodies`, with `state` of this thread.
void forcesOfStep(const Program& program, ProgramState& state, std::span<const BodyState> bodies, std::size_t step,
                  BatchResult& result, Failures& failures)
{
    Outcome outcome = solveForces(program, state, bodies);
    if (outcome.ok()) {
        BatchAccess::recordForces(result, step, state);
        return;
    }
    BatchAccess::status(result)[step] = outcome.status;
    BatchAccess::clearForces(result, step);
    failures.emplace_back(step, std::move(outcome));
}

void resetResult(BatchResult& result)
{
    std::fill(BatchAccess::status(result).begin(), BatchAccess::status(result).end(), StepStatus::ok);
    BatchAccess::failures(result).clear();
}

/// Evaluates step k through evaluate() and records it; whether its motion solved.
bool evaluateStep(const Program& program, ProgramState& state, const BatchDrivers& drivers, BatchResult& result,
                  std::size_t k, Failures& failures)
{
    const std::size_t n = program.plan().actuators.size();
    Outcome outcome = evaluate(program, state, drivers.x.subspan(k * n, n), drivers.xd.subspan(k * n, n),
                               drivers.xdd.subspan(k * n, n));
    BatchAccess::recordMotion(result, k, state.bodies());
    if (program.computesForces()) BatchAccess::recordForces(result, k, state);  // zero after a failure
    BatchAccess::status(result)[k] = outcome.status;
    const bool solved = motionSolved(outcome);
    if (!outcome.ok()) failures.emplace_back(k, std::move(outcome));
    return solved;
}

/// A crank/RRR program's group-major form for one result: its passes, the bodies they
/// move and how their angles are set.
struct BlockLayout {
    detail::BlockProgram passes;
    std::vector<std::uint32_t> moved;       ///< the bodies of the forward pass
    std::vector<std::uint32_t> unwrapped;   ///< RRR bodies whose angle is kept (a prefix pass)
    std::vector<std::uint32_t> fixedAngle;  ///< RRR bodies whose angle is not kept (it stays)
};

/// The layout when the program has a group-major form (detail::blockProgram) that writes
/// everything the result records, and no dyad pushes its two pins' forces onto one body.
std::optional<BlockLayout> blockLayout(const Program& program, BatchResult& result)
{
    std::optional<detail::BlockProgram> passes = detail::blockProgram(program);
    if (!passes) return std::nullopt;
    const Mechanism& mechanism = program.mechanism();
    std::vector<char> moved(mechanism.links().size(), 0), written(mechanism.joints().size(), 0);
    std::vector<char> effort(program.plan().actuators.size(), 0);
    BlockLayout layout;
    for (const detail::BlockStep& step : passes->forward) {
        if (const patterns::CrankTerms* t = step.crank)
            moved[t->body] = 1;
        else {
            const patterns::RRRTerms& r = *step.rrr;
            moved[r.i] = moved[r.j] = 1;
            (r.keepAngleI ? layout.unwrapped : layout.fixedAngle).push_back(r.i);
            (r.keepAngleJ ? layout.unwrapped : layout.fixedAngle).push_back(r.j);
        }
    }
    for (const detail::BlockStep& step : passes->backward) {
        if (const patterns::CrankTerms* t = step.crank) {
            written[t->joint] = 1;
            effort[t->driver] = 1;
        }
        else {
            const patterns::RRRTerms& r = *step.rrr;
            if (r.a == r.c && r.a != 0) return std::nullopt;
            for (std::uint32_t j : r.joints) written[j] = 1;
        }
    }
    for (LinkId l : result.bodies())
        if (!moved[l.index()]) return std::nullopt;
    for (JointId j : result.joints())
        if (!written[j.index()]) return std::nullopt;
    if (result.recordsEfforts() && std::find(effort.begin(), effort.end(), 0) != effort.end()) return std::nullopt;
    for (std::uint32_t l = 0; l < moved.size(); ++l)
        if (moved[l]) layout.moved.push_back(l);
    layout.passes = std::move(*passes);
    return layout;
}

/// The scratch of one thread's blocks: the arrays of every value the result does not
/// record (by link, joint and actuator) and the effective wrenches.
class BlockWorkspace {
public:
    /// For blocks of up to `blockSteps` steps (at most kBlockSteps).
    BlockWorkspace(const Program& program, const ProgramState& state, std::size_t blockSteps)
        : links_(program.mechanism().links().size()),
          joints_(program.mechanism().joints().size()),
          actuators_(program.plan().actuators.size()),
          blockSteps_(blockSteps),
          storage_((links_ * 14 + joints_ * 2 + actuators_ + 1) * blockSteps, 0.0)
    {
        arrays_.ground = state.bodies()[0];
        arrays_.bodies.resize(links_);
        arrays_.effective.resize(links_);
        arrays_.reactions.resize(joints_);
        arrays_.efforts.resize(actuators_);
        arrays_.actuators = actuators_;
    }

    /// The operands of steps [first, first + n) (n ≤ blockSteps): the result's arrays
    /// where it records a value, else scratch.
    detail::BlockArrays& arrays(BatchResult& result, const BatchDrivers& drivers, std::size_t first, std::size_t n)
    {
        double* next = storage_.data();
        const auto scratch = [&] {
            double* at = next;
            next += blockSteps_;
            return at;
        };
        for (std::size_t l = 0; l < links_; ++l) {
            detail::MotionArrays& m = arrays_.bodies[l];
            double* own[11];
            for (double*& a : own) a = scratch();
            MotionSeries* series = l == 0 ? nullptr : BatchAccess::recorded(result, l);
            const auto at = [&](std::vector<double>& v, int k) { return series ? v.data() + first : own[k]; };
            if (series)
                m = {at(series->x, 0),  at(series->y, 1),  at(series->phi, 2),   at(series->c, 3),
                     at(series->s, 4),  at(series->vx, 5), at(series->vy, 6),    at(series->omega, 7),
                     at(series->ax, 8), at(series->ay, 9), at(series->alpha, 10)};
            else
                m = {own[0], own[1], own[2], own[3], own[4], own[5], own[6], own[7], own[8], own[9], own[10]};
            arrays_.effective[l] = {scratch(), scratch(), scratch()};
            std::fill_n(arrays_.effective[l].fx, n, 0.0);
            std::fill_n(arrays_.effective[l].fy, n, 0.0);
            std::fill_n(arrays_.effective[l].moment, n, 0.0);
        }
        for (std::size_t j = 0; j < joints_; ++j) {
            ReactionSeries* series = BatchAccess::recordedReaction(result, j);
            double* fx = scratch();
            double* fy = scratch();
            arrays_.reactions[j] = series ? detail::ForceArrays{series->fx.data() + first, series->fy.data() + first}
                                          : detail::ForceArrays{fx, fy};
        }
        std::vector<std::vector<double>>& efforts = BatchAccess::efforts(result);
        for (std::size_t a = 0; a < actuators_; ++a) {
            double* own = scratch();
            arrays_.efforts[a] = efforts.empty() ? own : efforts[a].data() + first;
        }
        arrays_.failed = scratch();
        std::fill_n(arrays_.failed, n, 0.0);
        arrays_.x = drivers.x.data() + first * actuators_;
        arrays_.xd = drivers.xd.data() + first * actuators_;
        arrays_.xdd = drivers.xdd.data() + first * actuators_;
        return arrays_;
    }

private:
    std::size_t links_, joints_, actuators_, blockSteps_;
    std::vector<double> storage_;
    detail::BlockArrays arrays_;
};

/// Steps [first, first + n) group-major, continuing from `state`. False (the state
/// untouched) when a check failed at some step: the caller evaluates the block step by step.
bool evaluateBlock(const Program& program, const BlockLayout& layout, BlockWorkspace& workspace, ProgramState& state,
                   const BatchDrivers& drivers, BatchResult& result, std::size_t first, std::size_t n)
{
    const detail::BlockArrays& io = workspace.arrays(result, drivers, first, n);
    detail::forwardBlock(layout.passes, io, n);
    if (program.computesForces()) detail::backwardBlock(layout.passes, io, n);
    if (std::any_of(io.failed, io.failed + n, [](double f) { return f != 0.0; })) return false;
    std::vector<BodyState>& bodies = BatchStateAccess::bodies(state);
    for (std::uint32_t l : layout.unwrapped) {
        // The turn of each step from the previous one, as setRotation takes it (patterns.hpp).
        const detail::MotionArrays& m = io.bodies[l];
        double pc = bodies[l].c, ps = bodies[l].s, phi = bodies[l].phi;
        for (std::size_t q = 0; q < n; ++q) {
            const double sine = m.s[q] * pc - m.c[q] * ps;
            const double cosine = m.c[q] * pc + m.s[q] * ps;
            phi += cosine > 0.0 ? std::atan(sine / cosine) : std::atan2(sine, cosine);
            m.phi[q] = phi;
            pc = m.c[q];
            ps = m.s[q];
        }
    }
    for (std::uint32_t l : layout.fixedAngle) std::fill_n(io.bodies[l].phi, n, bodies[l].phi);
    for (ReactionSeries& r : BatchAccess::reactions(result)) {  // revolutes: no normal force, no couple
        std::fill_n(r.normal.data() + first, n, 0.0);
        std::fill_n(r.moment.data() + first, n, 0.0);
    }
    // The state after the block's last step: its bodies and driver values.
    const std::size_t last = n - 1;
    for (std::uint32_t l : layout.moved) {
        const detail::MotionArrays& m = io.bodies[l];
        BodyState& b = bodies[l];
        b.r = Vec2(m.x[last], m.y[last]);
        b.v = Vec2(m.vx[last], m.vy[last]);
        b.a = Vec2(m.ax[last], m.ay[last]);
        b.phi = m.phi[last];
        b.c = m.c[last];
        b.s = m.s[last];
        b.omega = m.omega[last];
        b.alpha = m.alpha[last];
    }
    const std::size_t actuators = program.plan().actuators.size();
    const std::size_t at = (first + last) * actuators;
    for (std::size_t a = 0; a < actuators; ++a) {
        BatchStateAccess::x(state)[a] = drivers.x[at + a];
        BatchStateAccess::xd(state)[a] = drivers.xd[at + a];
        BatchStateAccess::xdd(state)[a] = drivers.xdd[at + a];
    }
    return true;
}

/// Steps [begin, end) in order from `state`: with a layout, blocks of kBlockSteps
/// group-major (a block where a check fails step by step instead), the last step through
/// evaluate() (which leaves the state as the serial run does); without, step by step.
void evaluateRange(const Program& program, const BlockLayout* layout, ProgramState& state, const BatchDrivers& drivers,
                   BatchResult& result, std::size_t begin, std::size_t end, Failures& failures)
{
    std::size_t k = begin;
    if (layout && end - begin > 1) {
        BlockWorkspace workspace(program, state, std::min(detail::kBlockSteps, end - 1 - begin));
        for (; k + 1 < end;) {
            const std::size_t n = std::min(detail::kBlockSteps, end - 1 - k);
            if (!evaluateBlock(program, *layout, workspace, state, drivers, result, k, n))
                for (std::size_t j = k; j < k + n; ++j) evaluateStep(program, state, drivers, result, j, failures);
            k += n;
        }
    }
    for (; k < end; ++k) evaluateStep(program, state, drivers, result, k, failures);
}

#ifdef DYAD_HAS_TBB
/// The RRR bodies whose angle the program unwraps, when every step's motion is a function
/// of its driver values alone but for those angles: every forward group a crank measured
/// from ground or an RRR dyad (no warm start, no angle read). Else nothing.
std::optional<std::vector<LinkId>> statelessMotion(const Program& program)
{
    const Plan& plan = program.plan();
    const Outputs& outputs = program.outputs();
    std::vector<LinkId> unwrapped;
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        if (!program.runsForward(g)) continue;
        const Group& group = plan.groups[g];
        switch (program.kernel(g)) {
        case KernelKind::crank:
            for (std::uint32_t r : group.rows) {
                const Row& row = plan.rows[r];
                const bool fromGround =
                    row.kind == RowKind::driveOrientation ||
                    (row.kind == RowKind::driveAngle && (row.links[0] == kGround || row.links[1] == kGround));
                if (row.actuator && !fromGround) return std::nullopt;
            }
            break;
        case KernelKind::RRR:
            for (LinkId l : group.links)
                if (outputs.angles && (outputs.allMotion || std::find(outputs.motionOf.begin(), outputs.motionOf.end(),
                                                                      l) != outputs.motionOf.end()))
                    unwrapped.push_back(l);
            break;
        default: return std::nullopt;  // the other kernels may read the previous configuration
        }
    }
    return unwrapped;
}

/// A stateless motion (statelessMotion) in chunks on threads. Chunk 0 continues from the
/// caller's state, the others from a fresh state: from a chunk's first fully solved step on,
/// every value but the unwrapped angles is what the serial run gives; the steps before it
/// (whose unsolved quantities keep the previous step's values) are evaluated again, in chunk
/// order, from the state the previous chunk ended with. Then the angles are unwrapped by the
/// kernels' own formula: the turns from step to step in parallel, their sum as a prefix.
void evaluateInChunks(const Program& program, ProgramState& state, const BatchDrivers& drivers, BatchResult& result,
                      unsigned threads, const std::vector<LinkId>& unwrapped, const BlockLayout* layout)
{
    const std::size_t n = program.plan().actuators.size();
    const std::size_t steps = result.steps();
    const bool forces = program.computesForces();
    const std::size_t chunks = std::clamp<std::size_t>(steps / kBlock, 1, 4 * static_cast<std::size_t>(threads));
    std::vector<std::size_t> begin(chunks + 1);
    for (std::size_t c = 0; c <= chunks; ++c) begin[c] = steps * c / chunks;
    const std::vector<BodyState> initial(state.bodies().begin(), state.bodies().end());
    std::vector<std::optional<ProgramState>> ends(chunks);
    std::vector<std::size_t> firstSolved(chunks);
    std::vector<Failures> failures(chunks);
    const auto step = [&](ProgramState& s, std::size_t k, Failures& into) {
        Outcome outcome = evaluate(program, s, drivers.x.subspan(k * n, n), drivers.xd.subspan(k * n, n),
                                   drivers.xdd.subspan(k * n, n));
        BatchAccess::recordMotion(result, k, s.bodies());
        if (forces) BatchAccess::recordForces(result, k, s);
        BatchAccess::status(result)[k] = outcome.status;
        const bool solved = motionSolved(outcome);
        if (!outcome.ok()) into.emplace_back(k, std::move(outcome));
        return solved;
    };
    forEach(threads, chunks, [&](std::size_t c) {
        ProgramState s = c == 0 ? state : ProgramState(program);
        evaluateRange(program, layout, s, drivers, result, begin[c], begin[c + 1], failures[c]);
        // The first step whose motion solved: not a failure, or a failure of the reactions.
        firstSolved[c] = begin[c + 1];
        std::size_t k = begin[c];
        for (const auto& [failed, outcome] : failures[c]) {
            if (failed > k || outcome.stage == kReactionsStage) break;
            k = failed + 1;
        }
        firstSolved[c] = std::min(k, begin[c + 1]);
        ends[c].emplace(std::move(s));
    });
    for (std::size_t c = 1; c < chunks; ++c) {
        const std::size_t stop = firstSolved[c];
        if (stop == begin[c]) continue;
        ProgramState s = *ends[c - 1];
        Failures redone;
        for (std::size_t k = begin[c]; k < stop; ++k) step(s, k, redone);
        Failures& f = failures[c];
        f.erase(f.begin(),
                std::find_if(f.begin(), f.end(), [&](const auto& failure) { return failure.first >= stop; }));
        f.insert(f.begin(), redone.begin(), redone.end());
        if (stop == begin[c + 1]) ends[c].emplace(std::move(s));
    }
    Failures& all = BatchAccess::failures(result);
    for (Failures& f : failures) all.insert(all.end(), f.begin(), f.end());
    state = std::move(*ends[chunks - 1]);
    for (LinkId l : unwrapped) {
        MotionSeries& m = BatchAccess::motion(result, l);
        const BodyState& start = initial[l.index()];
        // The turn of each step from the previous one, as setRotation takes it (patterns.hpp).
        forEach(threads, chunks, [&](std::size_t c) {
            for (std::size_t k = begin[c]; k < begin[c + 1]; ++k) {
                const double pc = k == 0 ? start.c : m.c[k - 1], ps = k == 0 ? start.s : m.s[k - 1];
                const double sine = m.s[k] * pc - m.c[k] * ps;
                const double cosine = m.c[k] * pc + m.s[k] * ps;
                m.phi[k] = cosine > 0.0 ? std::atan(sine / cosine) : std::atan2(sine, cosine);
            }
        });
        double phi = start.phi;
        for (double& turn : m.phi) {
            phi += turn;
            turn = phi;
        }
        if (steps > 0) BatchStateAccess::phi(state, l) = phi;
    }
}

/// A motion with warm starts: solved step after step on the calling thread, a super-block
/// of steps at a time, each super-block's force solves then spread over the threads in
/// blocks (per-thread states).
void evaluateInParallel(const Program& program, ProgramState& state, const BatchDrivers& drivers, BatchResult& result,
                        unsigned threads)
{
    const std::size_t n = program.plan().actuators.size();
    const std::size_t links = program.mechanism().links().size();
    const std::size_t steps = result.steps();
    const std::size_t super = 16 * kBlock * threads;
    tbb::enumerable_thread_specific<ProgramState> states([&] { return ProgramState(program); });
    tbb::enumerable_thread_specific<Failures> forceFailures;
    Failures& motionFailures = BatchAccess::failures(result);
    std::vector<BodyState> bodies(std::min(steps, super) * links);
    std::vector<char> solved(std::min(steps, super));
    for (std::size_t first = 0; first < steps; first += super) {
        const std::size_t last = std::min(steps, first + super);
        for (std::size_t k = first; k < last; ++k) {
            const auto x = drivers.x.subspan(k * n, n), xd = drivers.xd.subspan(k * n, n),
                       xdd = drivers.xdd.subspan(k * n, n);
            // The last step through evaluate(), which leaves the state as a serial run does.
            Outcome outcome =
                k + 1 == steps ? evaluate(program, state, x, xd, xdd) : solveMotion(program, state, x, xd, xdd);
            const bool ok = motionSolved(outcome);
            const std::span<const BodyState> now = state.bodies();
            std::copy(now.begin(), now.end(), bodies.begin() + static_cast<long>((k - first) * links));
            solved[k - first] = ok ? 1 : 0;
            BatchAccess::recordMotion(result, k, now);
            if (!ok) {
                BatchAccess::status(result)[k] = outcome.status;
                BatchAccess::clearForces(result, k);
                motionFailures.emplace_back(k, std::move(outcome));
            }
        }
        const std::size_t blocks = (last - first + kBlock - 1) / kBlock;
        forEach(threads, blocks, [&](std::size_t b) {
            ProgramState& local = states.local();
            Failures& failures = forceFailures.local();
            for (std::size_t k = first + b * kBlock; k < std::min(last, first + (b + 1) * kBlock); ++k) {
                if (!solved[k - first]) continue;
                forcesOfStep(program, local, std::span<const BodyState>(bodies).subspan((k - first) * links, links), k,
                             result, failures);
            }
        });
    }
    std::vector<Failures> parts(forceFailures.begin(), forceFailures.end());
    mergeFailures(motionFailures, parts);
}
#endif

}  // namespace

// ---------------------------------------------------------------------------------------

BatchResult::BatchResult(const Program& program, std::size_t steps)
    : programId_(program.id()), programName_(program.name()), steps_(steps)
{
    const Mechanism& mechanism = program.mechanism();
    const Outputs& outputs = program.outputs();
    bodySlot_.assign(mechanism.links().size(), -1);
    jointSlot_.assign(mechanism.joints().size(), -1);
    for (std::uint32_t l = 1; l < mechanism.links().size(); ++l)
        if (outputs.allMotion ||
            std::find(outputs.motionOf.begin(), outputs.motionOf.end(), LinkId{l}) != outputs.motionOf.end()) {
            bodySlot_[l] = static_cast<int>(bodies_.size());
            bodies_.push_back(LinkId{l});
        }
    if (program.computesForces()) {
        for (std::uint32_t j = 0; j < mechanism.joints().size(); ++j)
            if (outputs.allReactions || std::find(outputs.reactionsAt.begin(), outputs.reactionsAt.end(), JointId{j}) !=
                                            outputs.reactionsAt.end()) {
                jointSlot_[j] = static_cast<int>(joints_.size());
                joints_.push_back(JointId{j});
            }
        if (outputs.efforts) efforts_.assign(program.plan().actuators.size(), std::vector<double>(steps, 0.0));
    }
    motion_.resize(bodies_.size());
    for (MotionSeries& m : motion_)
        for (std::vector<double>* v : {&m.x, &m.y, &m.phi, &m.c, &m.s, &m.vx, &m.vy, &m.omega, &m.ax, &m.ay, &m.alpha})
            v->assign(steps, 0.0);
    reactions_.resize(joints_.size());
    for (ReactionSeries& r : reactions_)
        for (std::vector<double>* v : {&r.fx, &r.fy, &r.normal, &r.moment}) v->assign(steps, 0.0);
    status_.assign(steps, StepStatus::ok);
}

const MotionSeries& BatchResult::motion(LinkId link) const
{
    if (link.index() >= bodySlot_.size() || bodySlot_[link.index()] < 0)
        throw std::invalid_argument(
            fmt::format("BatchResult::motion: link {} is not recorded by {}", link.index(), programName_));
    return motion_[static_cast<std::size_t>(bodySlot_[link.index()])];
}

const ReactionSeries& BatchResult::reaction(JointId joint) const
{
    if (joint.index() >= jointSlot_.size() || jointSlot_[joint.index()] < 0)
        throw std::invalid_argument(
            fmt::format("BatchResult::reaction: joint {} is not recorded by {}", joint.index(), programName_));
    return reactions_[static_cast<std::size_t>(jointSlot_[joint.index()])];
}

std::span<const double> BatchResult::effort(std::size_t actuator) const
{
    if (actuator >= efforts_.size())
        throw std::invalid_argument(fmt::format("BatchResult::effort: actuator {} of {} recorded by {}", actuator,
                                                efforts_.size(), programName_));
    return efforts_[actuator];
}

Outcome BatchResult::outcome(std::size_t step) const
{
    if (step >= steps_) throw std::invalid_argument(fmt::format("BatchResult::outcome: step {} of {}", step, steps_));
    const auto at = std::lower_bound(failures_.begin(), failures_.end(), step,
                                     [](const auto& failure, std::size_t s) { return failure.first < s; });
    return at != failures_.end() && at->first == step ? at->second : Outcome::success();
}

std::size_t BatchResult::solved() const
{
    return static_cast<std::size_t>(std::count(status_.begin(), status_.end(), StepStatus::ok));
}

BodyState BatchResult::body(LinkId link, std::size_t step) const
{
    const MotionSeries& m = motion(link);
    if (step >= steps_) throw std::invalid_argument(fmt::format("BatchResult::body: step {} of {}", step, steps_));
    BodyState b;
    b.r = Vec2(m.x[step], m.y[step]);
    b.v = Vec2(m.vx[step], m.vy[step]);
    b.a = Vec2(m.ax[step], m.ay[step]);
    b.phi = m.phi[step];
    b.c = m.c[step];
    b.s = m.s[step];
    b.omega = m.omega[step];
    b.alpha = m.alpha[step];
    return b;
}

JointReaction BatchResult::jointReaction(JointId joint, std::size_t step) const
{
    const ReactionSeries& r = reaction(joint);
    if (step >= steps_)
        throw std::invalid_argument(fmt::format("BatchResult::jointReaction: step {} of {}", step, steps_));
    return JointReaction{Vec2(r.fx[step], r.fy[step]), r.normal[step], r.moment[step]};
}

bool parallelBuild()
{
#ifdef DYAD_HAS_TBB
    return true;
#else
    return false;
#endif
}

bool batchesGroupMajor(const Program& program)
{
    BatchResult probe(program, 0);
    return blockLayout(program, probe).has_value();
}

void evaluateBatch(const Program& program, ProgramState& state, const BatchDrivers& drivers, BatchResult& result,
                   unsigned threads)
{
    checkState(program, state, "evaluateBatch");
    checkResult(program, result, "evaluateBatch");
    checkDrivers(program, drivers, result.steps(), "evaluateBatch");
    resetResult(result);
    const unsigned n = threadCount(threads);
    const std::optional<BlockLayout> layout = blockLayout(program, result);
#ifdef DYAD_HAS_TBB
    if (n > 1 && result.steps() >= 2 * kBlock) {
        if (const std::optional<std::vector<LinkId>> unwrapped = statelessMotion(program)) {
            evaluateInChunks(program, state, drivers, result, n, *unwrapped, layout ? &*layout : nullptr);
            return;
        }
        if (program.computesForces()) {
            evaluateInParallel(program, state, drivers, result, n);
            return;
        }
    }
#endif
    (void)n;
    evaluateRange(program, layout ? &*layout : nullptr, state, drivers, result, 0, result.steps(),
                  BatchAccess::failures(result));
}

void solveForcesOver(const Program& program, std::span<const BodyState> motion, BatchResult& result, unsigned threads,
                     std::span<const char> solved, StepStatus motionStatus)
{
    checkResult(program, result, "solveForcesOver");
    const std::size_t links = program.mechanism().links().size();
    const std::size_t steps = result.steps();
    if (motion.size() != steps * links)
        throw std::invalid_argument(
            fmt::format("solveForcesOver: {} body states for {} steps of {} links", motion.size(), steps, links));
    if (!solved.empty() && solved.size() != steps)
        throw std::invalid_argument(fmt::format("solveForcesOver: {} solved flags for {} steps", solved.size(), steps));
    if (motionStatus == StepStatus::ok)
        throw std::invalid_argument("solveForcesOver: the status of an unsolved motion cannot be ok");
    resetResult(result);
    if (!program.computesForces()) return;
    const auto run = [&](std::size_t begin, std::size_t end, ProgramState& state, Failures& failures) {
        for (std::size_t k = begin; k < end; ++k) {
            if (!solved.empty() && !solved[k]) {
                BatchAccess::status(result)[k] = motionStatus;
                BatchAccess::clearForces(result, k);
                continue;
            }
            forcesOfStep(program, state, motion.subspan(k * links, links), k, result, failures);
        }
    };
    const unsigned n = threadCount(threads);
#ifdef DYAD_HAS_TBB
    if (n > 1 && steps > kBlock) {
        tbb::enumerable_thread_specific<ProgramState> states([&] { return ProgramState(program); });
        tbb::enumerable_thread_specific<Failures> failures;
        forEach(n, (steps + kBlock - 1) / kBlock, [&](std::size_t b) {
            run(b * kBlock, std::min(steps, (b + 1) * kBlock), states.local(), failures.local());
        });
        std::vector<Failures> parts(failures.begin(), failures.end());
        mergeFailures(BatchAccess::failures(result), parts);
        return;
    }
#endif
    (void)n;
    ProgramState state(program);
    run(0, steps, state, BatchAccess::failures(result));
}

void evaluateBatches(std::span<const BatchJob> jobs, unsigned threads)
{
    for (std::size_t i = 0; i < jobs.size(); ++i) {
        const BatchJob& job = jobs[i];
        if (!job.program || !job.state || !job.result)
            throw std::invalid_argument(fmt::format("evaluateBatches: job {} has a null program, state or result", i));
        checkState(*job.program, *job.state, "evaluateBatches");
        checkResult(*job.program, *job.result, "evaluateBatches");
        checkDrivers(*job.program, job.drivers, job.result->steps(), "evaluateBatches");
        for (std::size_t j = 0; j < i; ++j)
            if (jobs[j].state == job.state || jobs[j].result == job.result)
                throw std::invalid_argument(
                    fmt::format("evaluateBatches: jobs {} and {} share a state or a result", j, i));
    }
    const unsigned n = threadCount(threads);
#ifdef DYAD_HAS_TBB
    if (n > 1 && jobs.size() > 1) {
        forEach(n, jobs.size(), [&](std::size_t i) {
            evaluateBatch(*jobs[i].program, *jobs[i].state, jobs[i].drivers, *jobs[i].result, 1);
        });
        return;
    }
#endif
    (void)n;
    for (const BatchJob& job : jobs) evaluateBatch(*job.program, *job.state, job.drivers, *job.result, 1);
}

}  // namespace dyad
