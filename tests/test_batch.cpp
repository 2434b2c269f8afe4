// Batches (dyad/dynamics/batch.hpp): bitwise the values of evaluate() step by step, for one
// thread and several, with failures, numeric groups, output subsets, the force solves of a
// recorded motion and independent batches; results and states tied to their program.
// The multi-threaded cases also run under ThreadSanitizer (preset tsan).
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "dyad/dynamics/batch.hpp"
#include "support/builder.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;

namespace {

namespace mech = dyad::test::mechanisms;

bool same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

std::vector<ActuatorId> ids(const Mechanism& m, const std::vector<std::string>& names)
{
    std::vector<ActuatorId> out;
    for (const auto& n : names) out.push_back(m.actuatorId(n));
    return out;
}

std::vector<ActuatorId> motionDrivers(const Mechanism& m)
{
    std::vector<ActuatorId> drivers;
    for (const Driver& d : m.motion().drivers) drivers.push_back(d.actuator);
    return drivers;
}

/// Driver values for `steps` steps: each driver from its motion's start over `span`
/// radians (or metres), with rates and accelerations that vary from step to step.
struct Drivers {
    std::vector<double> x, xd, xdd;
    [[nodiscard]] BatchDrivers view() const { return {x, xd, xdd}; }
};

Drivers sweep(const Mechanism& m, std::size_t actuators, std::size_t steps, double span)
{
    Drivers d;
    for (std::size_t k = 0; k < steps; ++k)
        for (std::size_t a = 0; a < actuators; ++a) {
            const double start = a < m.motion().drivers.size() ? m.motion().coordinate(a, 0) : 0.0;
            const double t = static_cast<double>(k) / static_cast<double>(steps);
            d.x.push_back(start + span * t);
            d.xd.push_back(1.0 + 0.5 * std::sin(7.0 * t + static_cast<double>(a)));
            d.xdd.push_back(0.3 * std::cos(5.0 * t));
        }
    return d;
}

/// evaluate() step by step with a fresh state: every link's state, every reaction and
/// effort, every outcome, and the state after the last step.
struct Reference {
    std::vector<std::vector<BodyState>> bodies;
    std::vector<std::vector<JointReaction>> reactions;
    std::vector<std::vector<double>> efforts;
    std::vector<Outcome> outcomes;
};

Reference stepByStep(const Program& program, const Drivers& d, std::size_t steps)
{
    Reference r;
    ProgramState state(program);
    const std::size_t n = program.plan().actuators.size();
    for (std::size_t k = 0; k < steps; ++k) {
        const std::span<const double> x(d.x), xd(d.xd), xdd(d.xdd);
        r.outcomes.push_back(
            evaluate(program, state, x.subspan(k * n, n), xd.subspan(k * n, n), xdd.subspan(k * n, n)));
        r.bodies.emplace_back(state.bodies().begin(), state.bodies().end());
        r.reactions.emplace_back(state.reactions().begin(), state.reactions().end());
        r.efforts.emplace_back(state.efforts().begin(), state.efforts().end());
    }
    return r;
}

bool sameBody(const BodyState& a, const BodyState& b)
{
    return same(a.r.x(), b.r.x()) && same(a.r.y(), b.r.y()) && same(a.v.x(), b.v.x()) && same(a.v.y(), b.v.y()) &&
           same(a.a.x(), b.a.x()) && same(a.a.y(), b.a.y()) && same(a.phi, b.phi) && same(a.c, b.c) && same(a.s, b.s) &&
           same(a.omega, b.omega) && same(a.alpha, b.alpha);
}

bool sameReaction(const JointReaction& a, const JointReaction& b)
{
    return same(a.force.x(), b.force.x()) && same(a.force.y(), b.force.y()) && same(a.normal, b.normal) &&
           same(a.moment, b.moment);
}

bool sameOutcome(const Outcome& a, const Outcome& b)
{
    return a.status == b.status && a.group == b.group && a.stage == b.stage && a.measureName == b.measureName &&
           same(a.measure, b.measure);
}

/// How many steps of `result` differ from the reference in any recorded value (0: bitwise equal).
std::size_t differences(const BatchResult& result, const Reference& r, bool forces = true, bool motion = true)
{
    std::size_t wrong = 0;
    for (std::size_t k = 0; k < result.steps(); ++k) {
        bool ok = result.status()[k] == r.outcomes[k].status && sameOutcome(result.outcome(k), r.outcomes[k]);
        if (motion)
            for (LinkId l : result.bodies()) ok = ok && sameBody(result.body(l, k), r.bodies[k][l.index()]);
        if (forces) {
            for (JointId j : result.joints())
                ok = ok && sameReaction(result.jointReaction(j, k), r.reactions[k][j.index()]);
            if (result.recordsEfforts())
                for (std::size_t a = 0; a < r.efforts[k].size(); ++a)
                    ok = ok && same(result.effort(a)[k], r.efforts[k][a]);
        }
        if (!ok) ++wrong;
    }
    return wrong;
}

/// The batch (threads as given) against evaluate() step by step, and the state it leaves.
void checkBatch(const Program& program, const Drivers& d, std::size_t steps, unsigned threads)
{
    CAPTURE(program.name());
    CAPTURE(threads);
    const Reference r = stepByStep(program, d, steps);
    ProgramState state(program);
    BatchResult result(program, steps);
    evaluateBatch(program, state, d.view(), result, threads);
    CHECK(differences(result, r) == 0);
    bool stateSame = true;
    for (std::size_t l = 0; l < state.bodies().size(); ++l)
        stateSame = stateSame && sameBody(state.bodies()[l], r.bodies.back()[l]);
    for (std::size_t j = 0; j < state.reactions().size(); ++j)
        stateSame = stateSame && sameReaction(state.reactions()[j], r.reactions.back()[j]);
    CHECK(stateSame);
    for (std::size_t a = 0; a < state.efforts().size(); ++a) CHECK(same(state.efforts()[a], r.efforts.back()[a]));
    if (!r.outcomes.empty() && r.outcomes.back().ok()) {  // the driver values of the last step
        const std::size_t n = program.plan().actuators.size();
        for (std::size_t a = 0; a < n; ++a) {
            CHECK(same(state.x()[a], d.x[(steps - 1) * n + a]));
            CHECK(same(state.xd()[a], d.xd[(steps - 1) * n + a]));
            CHECK(same(state.xdd()[a], d.xdd[(steps - 1) * n + a]));
        }
    }
}

}  // namespace

TEST_CASE("a batch gives bitwise the values of evaluate() step by step, serial and on threads")
{
    const Mechanism m = mech::grashofCrankRocker().build();  // assembles at every crank angle
    const Program program = compile(m, decompose(m, ids(m, {"motor"})));
    REQUIRE(toString(program.kernel(0)) == "crank");
    REQUIRE(toString(program.kernel(1)) == "RRR");
    const std::size_t steps = 3001;  // several blocks of the parallel pipeline, the last one partial
    const Drivers d = sweep(m, 1, steps, 3.0 * mech::kTurn);
    for (unsigned threads : {1u, 2u, 3u, 0u}) checkBatch(program, d, steps, threads);

    // The arrays: one value per step, the crank's angle as driven.
    BatchResult result(program, steps);
    ProgramState state(program);
    evaluateBatch(program, state, d.view(), result, 2);
    const LinkId crank = m.linkId("crank");
    CHECK(result.motion(crank).omega.size() == steps);
    CHECK(result.solved() == steps);
    CHECK(result.failures().empty());
    CHECK(result.bodies().size() == 3);
    CHECK(result.joints().size() == 4);
    CHECK(result.motion(crank).omega[10] == doctest::Approx(d.xd[10]));
    // A second batch continues from the state: bitwise the steps 3001 … 6001 of one run.
    BatchResult again(program, steps);
    evaluateBatch(program, state, d.view(), again, 2);
    Drivers twice = d;
    for (auto [into, from] : {std::pair{&twice.x, &d.x}, {&twice.xd, &d.xd}, {&twice.xdd, &d.xdd}})
        into->insert(into->end(), from->begin(), from->end());
    const Reference r = stepByStep(program, twice, 2 * steps);
    std::size_t wrong = 0;
    for (std::size_t k = 0; k < steps; ++k)
        for (LinkId l : again.bodies()) wrong += sameBody(again.body(l, k), r.bodies[steps + k][l.index()]) ? 0 : 1;
    CHECK(wrong == 0);
    CHECK(std::abs(again.motion(m.linkId("coupler")).phi[0] - result.motion(m.linkId("coupler")).phi[0]) < 1e-9);
}

TEST_CASE("failures in a batch: the statuses, outcomes and values of evaluate(), serial and on threads")
{
    // Through a non-Grashof four-bar's toggle: steps past it cannot assemble (the bodies keep
    // their last solved state), then the crank comes back and the dyad assembles again.
    test::MechanismBuilder builder = mech::nonGrashofFourBar();
    const double toggle = mech::nonGrashofToggle();
    builder.drive("motor", toggle - 0.3, toggle + 0.3, 5, 1.0);
    const Mechanism m = builder.build();
    const Program program = compile(m, decompose(m, motionDrivers(m)));
    const std::size_t steps = 2000;
    Drivers d;
    for (std::size_t k = 0; k < steps; ++k) {
        const double t = static_cast<double>(k) / static_cast<double>(steps);
        d.x.push_back(toggle + 0.2 * std::sin(2.0 * mech::kTurn * t));
        d.xd.push_back(1.0);
        d.xdd.push_back(0.0);
    }
    const Reference r = stepByStep(program, d, steps);
    std::size_t failed = 0;
    for (const Outcome& o : r.outcomes) failed += o.ok() ? 0 : 1;
    REQUIRE(failed > 100);
    REQUIRE(failed < steps - 100);
    for (unsigned threads : {1u, 2u}) {
        checkBatch(program, d, steps, threads);
        ProgramState state(program);
        BatchResult result(program, steps);
        evaluateBatch(program, state, d.view(), result, threads);
        CHECK(result.failures().size() == failed);
        CHECK(result.solved() == steps - failed);
        std::size_t beyond = 0;  // the others are singular at the toggle
        for (const auto& [step, outcome] : result.failures()) beyond += outcome.status == StepStatus::cannotAssemble;
        CHECK(beyond > 100);
    }
    // A dead point is a failure of the forces: the piston of a slider-crank at top dead centre.
    const Mechanism slider = mech::deadCentreSliderCrank("motor").build();
    const Program piston = compile(slider, decompose(slider, ids(slider, {"piston"})));
    const Program motor = compile(slider, decompose(slider, ids(slider, {"motor"})));
    const std::size_t few = 1500;
    Drivers crank;
    for (std::size_t k = 0; k < few; ++k) {
        crank.x.push_back(k % 500 == 0 ? 0.0 : 0.001 * static_cast<double>(k));
        crank.xd.push_back(2.0);
        crank.xdd.push_back(0.0);
    }
    ProgramState motion(motor);
    BatchResult recorded(motor, few);
    evaluateBatch(motor, motion, crank.view(), recorded, 1);
    REQUIRE(recorded.solved() == few);
    std::vector<BodyState> bodies;
    ProgramState replay(motor);
    std::vector<Outcome> reference;
    ProgramState forceState(piston);
    std::vector<std::vector<JointReaction>> reactions;
    for (std::size_t k = 0; k < few; ++k) {
        const std::span<const double> x(crank.x), xd(crank.xd), xdd(crank.xdd);
        REQUIRE(solveMotion(motor, replay, x.subspan(k, 1), xd.subspan(k, 1), xdd.subspan(k, 1)).ok());
        bodies.insert(bodies.end(), replay.bodies().begin(), replay.bodies().end());
        reference.push_back(solveForces(piston, forceState, replay.bodies()));
        reactions.emplace_back(forceState.reactions().begin(), forceState.reactions().end());
    }
    for (unsigned threads : {1u, 2u}) {
        CAPTURE(threads);
        BatchResult forces(piston, few);
        solveForcesOver(piston, bodies, forces, threads);
        CHECK(forces.failures().size() == 3);
        std::size_t wrong = 0;
        for (std::size_t k = 0; k < few; ++k) {
            bool ok = sameOutcome(forces.outcome(k), reference[k]) && forces.status()[k] == reference[k].status;
            for (JointId j : forces.joints())
                ok = ok && sameReaction(forces.jointReaction(j, k), reactions[k][j.index()]);
            wrong += ok ? 0 : 1;
        }
        CHECK(wrong == 0);
        CHECK(toString(forces.outcome(500).status) == "dead-point");
    }
}

TEST_CASE("numeric groups and two drivers in a batch: bitwise the step-by-step values")
{
    const Mechanism triad = mech::triadMechanism().build();
    const Drivers d = sweep(triad, 1, 1200, 0.2);
    // The triad by its kernel (warm-started Newton), and by the numeric method's Newton solve.
    const Program triadKernel = compile(triad, decompose(triad, motionDrivers(triad)));
    REQUIRE(toString(triadKernel.kernel(1)) == "triad");
    for (unsigned threads : {1u, 2u}) checkBatch(triadKernel, d, 1200, threads);
    const Program triadProgram = compile(triad, decompose(triad, motionDrivers(triad), Method::numeric));
    REQUIRE(toString(triadProgram.kernel(1)) == "numeric");
    for (unsigned threads : {1u, 2u}) checkBatch(triadProgram, d, 1200, threads);

    const Mechanism five = mech::fiveBar().build();
    const Program fiveProgram = compile(five, decompose(five, ids(five, {"m1", "m4"})));
    const Drivers two = sweep(five, 2, 1100, 0.5);
    for (unsigned threads : {1u, 2u}) checkBatch(fiveProgram, two, 1100, threads);
}

TEST_CASE("the force solves of a recorded motion on threads: bitwise the serial solves")
{
    // The four-bar's motion by its motor, the forces when a force at E drives it (analyze's
    // second actuator set).
    const Mechanism m = mech::fourBar().build();
    const Program motor = compile(m, decompose(m, ids(m, {"motor"})));
    const Program hand = compile(m, decompose(m, ids(m, {"hand"})));
    const std::size_t steps = 4000;
    const Drivers d = sweep(m, 1, steps, 2.0 * mech::kTurn);
    ProgramState state(motor);
    BatchResult motion(motor, steps);
    evaluateBatch(motor, state, d.view(), motion, 1);
    const std::size_t links = m.links().size();
    std::vector<BodyState> bodies(steps * links);
    for (std::size_t k = 0; k < steps; ++k)
        for (LinkId l : motion.bodies()) bodies[k * links + l.index()] = motion.body(l, k);
    std::vector<char> solved(steps, 1);
    solved[17] = 0;  // a step whose motion failed: its forces zero, its status the one given
    BatchResult serial(hand, steps), parallel(hand, steps);
    solveForcesOver(hand, bodies, serial, 1, solved, StepStatus::singular);
    solveForcesOver(hand, bodies, parallel, 2, solved, StepStatus::singular);
    CHECK(toString(serial.status()[17]) == "singular");
    CHECK(serial.solved() == steps - 1);
    std::size_t wrong = 0;
    for (std::size_t k = 0; k < steps; ++k) {
        bool ok = serial.status()[k] == parallel.status()[k] && same(serial.effort(0)[k], parallel.effort(0)[k]);
        for (JointId j : serial.joints())
            ok = ok && sameReaction(serial.jointReaction(j, k), parallel.jointReaction(j, k));
        wrong += ok ? 0 : 1;
    }
    CHECK(wrong == 0);
    // Against the single-step entry with the program's own state.
    ProgramState single(hand);
    REQUIRE(solveForces(hand, single, std::span<const BodyState>(bodies).subspan(100 * links, links)).ok());
    CHECK(same(single.efforts()[0], parallel.effort(0)[100]));
    CHECK(std::abs(serial.effort(0)[100]) > 0.0);
}

TEST_CASE("independent batches side by side: each as if run alone")
{
    const Mechanism four = mech::fourBar().build();
    const Mechanism triad = mech::triadMechanism().build();
    const Program motor = compile(four, decompose(four, ids(four, {"motor"})));
    const Program tilt = compile(four, decompose(four, ids(four, {"tilt"})));
    const Program triadProgram = compile(triad, decompose(triad, motionDrivers(triad)));
    const Drivers d4 = sweep(four, 1, 900, mech::kTurn);
    const Drivers dt = sweep(triad, 1, 700, 0.2);
    Drivers tiltDrivers = d4;
    for (double& x : tiltDrivers.x) x *= 0.1;
    ProgramState s1(motor), s2(motor), s3(tilt), s4(triadProgram);
    BatchResult r1(motor, 900), r2(motor, 900), r3(tilt, 900), r4(triadProgram, 700);
    const BatchJob jobs[] = {{&motor, &s1, d4.view(), &r1},
                             {&motor, &s2, d4.view(), &r2},
                             {&tilt, &s3, tiltDrivers.view(), &r3},
                             {&triadProgram, &s4, dt.view(), &r4}};
    evaluateBatches(jobs, 2);
    CHECK(differences(r1, stepByStep(motor, d4, 900)) == 0);
    CHECK(differences(r2, stepByStep(motor, d4, 900)) == 0);
    CHECK(differences(r3, stepByStep(tilt, tiltDrivers, 900)) == 0);
    CHECK(differences(r4, stepByStep(triadProgram, dt, 700)) == 0);
}

TEST_CASE("output subsets: a result records only what the program computes")
{
    const Mechanism m = mech::fourBar().build();
    const Plan plan = decompose(m, ids(m, {"motor"}));
    const Program efforts = compile(m, plan, Outputs::effortsOnly());
    const Program kinematics = compile(m, plan, Outputs::kinematics());
    const Program full = compile(m, plan);
    const Drivers d = sweep(m, 1, 1000, mech::kTurn);
    BatchResult onlyEfforts(efforts, 1000), onlyMotion(kinematics, 1000);
    ProgramState se(efforts), sk(kinematics);
    evaluateBatch(efforts, se, d.view(), onlyEfforts, 2);
    evaluateBatch(kinematics, sk, d.view(), onlyMotion, 2);
    CHECK(onlyEfforts.bodies().empty());
    CHECK(onlyEfforts.joints().empty());
    CHECK(onlyEfforts.recordsEfforts());
    CHECK(onlyMotion.joints().empty());
    CHECK_FALSE(onlyMotion.recordsEfforts());
    CHECK(onlyMotion.bodies().size() == 3);
    const Reference r = stepByStep(full, d, 1000);
    std::size_t wrong = 0;
    for (std::size_t k = 0; k < 1000; ++k) wrong += same(onlyEfforts.effort(0)[k], r.efforts[k][0]) ? 0 : 1;
    CHECK(wrong == 0);
    CHECK(differences(onlyMotion, r, false) == 0);
    CHECK_THROWS_WITH_AS((void)onlyEfforts.motion(m.linkId("crank")),
                         fmt::format("BatchResult::motion: link 1 is not recorded by {}", efforts.name()).c_str(),
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)onlyMotion.effort(0),
                         fmt::format("BatchResult::effort: actuator 0 of 0 recorded by {}", kinematics.name()).c_str(),
                         std::invalid_argument);
}

TEST_CASE("misuse of a batch throws before evaluating anything")
{
    const Mechanism m = mech::fourBar().build();
    const Program motor = compile(m, decompose(m, ids(m, {"motor"})));
    const Program tilt = compile(m, decompose(m, ids(m, {"tilt"})));
    const Drivers d = sweep(m, 1, 10, 1.0);
    ProgramState state(motor), tiltState(tilt);
    BatchResult result(motor, 10), tiltResult(tilt, 10), shorter(motor, 9);
    CHECK_THROWS_WITH_AS(
        evaluateBatch(motor, tiltState, d.view(), result),
        fmt::format("evaluateBatch: the state was built for {}, not for {}", tilt.name(), motor.name()).c_str(),
        std::invalid_argument);
    CHECK_THROWS_WITH_AS(
        evaluateBatch(motor, state, d.view(), tiltResult),
        fmt::format("evaluateBatch: the result was built for {}, not for {}", tilt.name(), motor.name()).c_str(),
        std::invalid_argument);
    CHECK_THROWS_WITH_AS(evaluateBatch(motor, state, d.view(), shorter),
                         "evaluateBatch: 10 driver coordinates given for 9 steps of a plan with 1 actuators",
                         std::invalid_argument);
    Drivers bad = d;
    bad.xdd[4] = std::nan("");
    const BodyState before = state.bodies()[1];
    CHECK_THROWS_WITH_AS(evaluateBatch(motor, state, bad.view(), result, 2),
                         "evaluateBatch: driver accelerations 4 is not finite", std::invalid_argument);
    CHECK(sameBody(state.bodies()[1], before));  // nothing evaluated
    std::vector<BodyState> bodies(10 * m.links().size() - 1);
    CHECK_THROWS_WITH_AS(solveForcesOver(motor, bodies, result),
                         "solveForcesOver: 39 body states for 10 steps of 4 links", std::invalid_argument);
    bodies.resize(10 * m.links().size());
    const std::vector<char> flags(3, 1);
    CHECK_THROWS_WITH_AS(solveForcesOver(motor, bodies, result, 2, flags),
                         "solveForcesOver: 3 solved flags for 10 steps", std::invalid_argument);
    CHECK_THROWS_WITH_AS(solveForcesOver(motor, bodies, result, 1, {}, StepStatus::ok),
                         "solveForcesOver: the status of an unsolved motion cannot be ok", std::invalid_argument);
    BatchResult other(motor, 10);
    const BatchJob twice[] = {{&motor, &state, d.view(), &result}, {&motor, &state, d.view(), &other}};
    CHECK_THROWS_WITH_AS(evaluateBatches(twice), "evaluateBatches: jobs 0 and 1 share a state or a result",
                         std::invalid_argument);
    const BatchJob empty[] = {{&motor, nullptr, d.view(), &result}};
    CHECK_THROWS_WITH_AS(evaluateBatches(empty), "evaluateBatches: job 0 has a null program, state or result",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)result.outcome(10), "BatchResult::outcome: step 10 of 10", std::invalid_argument);
    CHECK_THROWS_WITH_AS((void)result.body(m.linkId("crank"), 10), "BatchResult::body: step 10 of 10",
                         std::invalid_argument);
    // An empty batch does nothing.
    BatchResult none(motor, 0);
    evaluateBatch(motor, state, {}, none, 2);
    CHECK(none.steps() == 0);
}

TEST_CASE("group-major batches of crank and RRR programs: bitwise the step-by-step values")
{
    // A full turn, rates and accelerations varying: several blocks of 256 steps, the last
    // partial, and on two threads several chunks.
    const std::size_t steps = 2500;
    const Mechanism m = mech::grashofCrankRocker().build();
    const Plan plan = decompose(m, ids(m, {"motor"}));
    const Drivers d = sweep(m, 1, steps, mech::kTurn);
    Outputs lean = Outputs::effortsOnly();  // the benchmark's hand outputs
    lean.allReactions = true;
    lean.motionOf = {m.linkId("coupler"), m.linkId("rocker")};
    Outputs statics = Outputs::everything();
    statics.mode = AnalysisMode::statics;
    for (const Outputs& outputs : {Outputs::everything(), lean, Outputs::kinematics(), Outputs::effortsOnly(),
                                   Outputs::reactions({m.jointId("Q")}), statics}) {
        const Program program = compile(m, plan, outputs);
        REQUIRE(batchesGroupMajor(program));
        for (unsigned threads : {1u, 2u}) checkBatch(program, d, steps, threads);
    }

    // Frame origins away from the pins (each link's first point is its origin), masses off
    // the bars' lines: every arm of the kernels turned.
    test::MechanismBuilder off("four-bar, origins off the pins");
    off.point("O", 0, 0).point("P", 0.3, 0.4).point("Q", 1.1, 0.9).point("R", 1.2, 0).point("S", 0.6, 0.9);
    off.ground({"O", "R"});
    off.link("crank", {"P", "O"}, 1.0).mass(1.0, 0.1, 0.2, 0.05);
    off.link("coupler", {"S", "P", "Q"}, 2.0).mass(2.0, 0.7, 0.6, 0.2);
    off.link("rocker", {"Q", "R"}, 1.5);
    off.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    off.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    off.angle("motor", "O");
    const Mechanism offPins = off.build();
    const Program offProgram = compile(offPins, decompose(offPins, ids(offPins, {"motor"})));
    REQUIRE(batchesGroupMajor(offProgram));
    const Drivers turn = sweep(offPins, 1, steps, 2.0 * mech::kTurn);
    for (unsigned threads : {1u, 2u}) checkBatch(offProgram, turn, steps, threads);

    // A crank on a moving body (an orientation driver on the arm's second link) and an RRR
    // dyad on both arms: the pins' motion and forces carried between moving bodies.
    test::MechanismBuilder arm("arm and dyad");
    arm.point("O", 0, 0)
        .point("U", 0.2, -0.2)
        .point("P", 0.5, 0.1)
        .point("Q", 0.9, 0.5)
        .point("S", 1.4, 1.0)
        .point("R", 1.8, 0.2);
    arm.ground({"O", "R"});
    arm.link("upper", {"U", "O", "P"}, 1.0).link("lower", {"P", "Q"}, 0.8);
    arm.link("bar", {"Q", "S"}, 0.6).link("strut", {"R", "S"}, 0.9);
    arm.revolute("O", "ground", "upper").revolute("P", "upper", "lower");
    arm.revolute("Q", "lower", "bar").revolute("S", "bar", "strut").revolute("R", "ground", "strut");
    arm.angle("shoulder", "O").orientation("wrist", "lower");
    const Mechanism armMechanism = arm.build();
    const Program armProgram = compile(armMechanism, decompose(armMechanism, ids(armMechanism, {"shoulder", "wrist"})));
    REQUIRE(toString(armProgram.kernel(0)) == "crank");
    REQUIRE(toString(armProgram.kernel(1)) == "crank");
    REQUIRE(toString(armProgram.kernel(2)) == "RRR");
    REQUIRE(batchesGroupMajor(armProgram));
    Drivers small;  // the arm swings ±0.2 rad about its drawn pose: the dyad assembles throughout
    const ProgramState drawn(armProgram);
    for (std::size_t k = 0; k < steps; ++k) {
        const double t = static_cast<double>(k) / static_cast<double>(steps);
        small.x.push_back(drawn.x()[0] + 0.2 * std::sin(mech::kTurn * t));
        small.x.push_back(drawn.x()[1] + 0.2 * std::cos(mech::kTurn * t) - 0.2);
        small.xd.push_back(1.0 + 0.5 * std::sin(3.0 * t));
        small.xd.push_back(-0.7 + 0.2 * std::cos(4.0 * t));
        small.xdd.push_back(0.3 * std::cos(5.0 * t));
        small.xdd.push_back(0.1 * std::sin(6.0 * t));
    }
    const Reference armReference = stepByStep(armProgram, small, steps);
    REQUIRE(std::all_of(armReference.outcomes.begin(), armReference.outcomes.end(),
                        [](const Outcome& o) { return o.ok(); }));
    for (unsigned threads : {1u, 2u}) checkBatch(armProgram, small, steps, threads);

    // A non-Grashof four-bar swinging through its toggle inside blocks: the blocks with a
    // failed check run step by step, the others group-major.
    test::MechanismBuilder builder = mech::nonGrashofFourBar();
    const double toggle = mech::nonGrashofToggle();
    builder.drive("motor", toggle - 0.3, toggle + 0.3, 5, 1.0);
    const Mechanism toggling = builder.build();
    const Program past = compile(toggling, decompose(toggling, motionDrivers(toggling)));
    REQUIRE(batchesGroupMajor(past));
    Drivers through;  // one excursion past the toggle, about step 1500
    for (std::size_t k = 0; k < steps; ++k) {
        const double t = static_cast<double>(k) / static_cast<double>(steps);
        through.x.push_back(toggle - 0.2 + 0.3 * std::exp(-std::pow((t - 0.6) / 0.03, 2.0)));
        through.xd.push_back(1.0 + t);
        through.xdd.push_back(0.5 - t);
    }
    const Reference pastReference = stepByStep(past, through, steps);
    std::size_t failed = 0;
    for (const Outcome& o : pastReference.outcomes) failed += o.ok() ? 0 : 1;
    REQUIRE(failed > 10);
    REQUIRE(pastReference.outcomes[1280].ok());
    REQUIRE(!pastReference.outcomes[1500].ok());
    for (unsigned threads : {1u, 2u}) checkBatch(past, through, steps, threads);

    // A group of another kernel (the slider-crank's RRP dyad), a mechanism with a load:
    // step by step.
    const Mechanism slider = mech::sliderCrank().build();
    const Program sliderProgram = compile(slider, decompose(slider, ids(slider, {"motor"})));
    CHECK_FALSE(batchesGroupMajor(sliderProgram));
    for (unsigned threads : {1u, 2u}) checkBatch(sliderProgram, sweep(slider, 1, steps, mech::kTurn), steps, threads);
    test::MechanismBuilder sprung = mech::grashofCrankRocker();
    sprung.spring("crank", "P", "rocker", "Q", 10.0, 0.5);
    const Mechanism loaded = sprung.build();
    CHECK_FALSE(batchesGroupMajor(compile(loaded, decompose(loaded, ids(loaded, {"motor"})))));
}
