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
    static std::vector<StepStatus>& status(BatchResult& result) { return result.status_; }
    static std::vector<std::pair<std::size_t, Outcome>>& failures(BatchResult& result) { return result.failures_; }
};

/// The unwrapped angles of a state, for a batch whose angles were unwrapped after its motion.
struct BatchStateAccess {
    static double& phi(ProgramState& state, LinkId link) { return state.bodies_[link.index()].phi; }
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

void evaluateSerially(const Program& program, ProgramState& state, const BatchDrivers& drivers, BatchResult& result)
{
    const std::size_t n = program.plan().actuators.size();
    const bool forces = program.computesForces();
    for (std::size_t k = 0; k < result.steps(); ++k) {
        Outcome outcome = evaluate(program, state, drivers.x.subspan(k * n, n), drivers.xd.subspan(k * n, n),
                                   drivers.xdd.subspan(k * n, n));
        BatchAccess::recordMotion(result, k, state.bodies());
        if (forces) BatchAccess::recordForces(result, k, state);  // zero after a failure
        if (!outcome.ok()) {
            BatchAccess::status(result)[k] = outcome.status;
            BatchAccess::failures(result).emplace_back(k, std::move(outcome));
        }
    }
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
                      unsigned threads, const std::vector<LinkId>& unwrapped)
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
        const bool solved = outcome.ok() || outcome.stage == std::string_view("reactions");  // the motion solved
        if (!outcome.ok()) into.emplace_back(k, std::move(outcome));
        return solved;
    };
    forEach(threads, chunks, [&](std::size_t c) {
        ProgramState s = c == 0 ? state : ProgramState(program);
        firstSolved[c] = begin[c + 1];
        for (std::size_t k = begin[c]; k < begin[c + 1]; ++k)
            if (step(s, k, failures[c]) && firstSolved[c] == begin[c + 1]) firstSolved[c] = k;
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
            const bool ok = outcome.ok() || outcome.stage == std::string_view("reactions");  // the motion solved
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

void evaluateBatch(const Program& program, ProgramState& state, const BatchDrivers& drivers, BatchResult& result,
                   unsigned threads)
{
    checkState(program, state, "evaluateBatch");
    checkResult(program, result, "evaluateBatch");
    checkDrivers(program, drivers, result.steps(), "evaluateBatch");
    resetResult(result);
    const unsigned n = threadCount(threads);
#ifdef DYAD_HAS_TBB
    if (n > 1 && result.steps() >= 2 * kBlock) {
        if (const std::optional<std::vector<LinkId>> unwrapped = statelessMotion(program)) {
            evaluateInChunks(program, state, drivers, result, n, *unwrapped);
            return;
        }
        if (program.computesForces()) {
            evaluateInParallel(program, state, drivers, result, n);
            return;
        }
    }
#endif
    (void)n;
    evaluateSerially(program, state, drivers, result);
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
