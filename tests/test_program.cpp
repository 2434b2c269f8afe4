// Compiled programs: the same motion as the plan's solveKinematics, and the same reactions,
// efforts and failures as the plan solved through its rows by the numeric equilibrium, on
// every test mechanism and sample; a state tied to its
// program; threads; output subsets bitwise equal to the full program; the kernels chosen.
#include <doctest/doctest.h>
#include <fmt/format.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <thread>

#include "dyad/assur/conditioning.hpp"
#include "dyad/assur/kinematics.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"
#include "support/builder.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;

namespace {

namespace mech = dyad::test::mechanisms;

std::vector<ActuatorId> motionDrivers(const Mechanism& m)
{
    std::vector<ActuatorId> drivers;
    for (const Driver& d : m.motion().drivers) drivers.push_back(d.actuator);
    return drivers;
}

std::vector<ActuatorId> ids(const Mechanism& m, const std::vector<std::string>& names)
{
    std::vector<ActuatorId> out;
    for (const auto& n : names) out.push_back(m.actuatorId(n));
    return out;
}

/// |a − b| within tol of the scale.
bool near(double a, double b, double scale, double tol = 1e-12) { return std::abs(a - b) <= tol * scale; }

/// The plan with every group's equilibrium solved through its rows by the numeric block
/// J_kkᵀλ = W (no closed-form kernel): the reference the kernels are checked against.
Plan numericPlan(Plan plan)
{
    for (Group& group : plan.groups) group.solver = SolverKind::numeric;
    plan.closedForms.clear();
    return plan;
}

struct Comparison {
    int steps = 0, solved = 0, forceSteps = 0;
};

/// Runs the motion of `m` by its motion plan through both paths and compares the motion,
/// and the forces of `forcePlan` in that motion, at every step.
Comparison compareWithPlan(const Mechanism& m, const Plan& forcePlan, const std::string& name)
{
    Comparison result;
    const std::vector<ActuatorId> drivers = motionDrivers(m);
    const Plan motionPlan = decompose(m, drivers);
    Data data(m, motionPlan);
    const Plan referencePlan = numericPlan(forcePlan);
    const Program motion = compile(m, motionPlan);
    const Program forces = compile(m, forcePlan);
    ProgramState motionState(motion);
    ProgramState forceState(forces);
    const double L = m.lengthScale();
    const int steps = std::min(m.motion().steps, 40);
    for (int k = 0; k < steps; ++k) {
        std::vector<double> x, xd, xdd;
        for (std::size_t d = 0; d < drivers.size(); ++d) {
            x.push_back(m.motion().coordinate(d, k * m.motion().steps / steps));
            xd.push_back(m.motion().drivers[d].speed + 0.3);
            xdd.push_back(m.motion().drivers[d].acceleration - 0.2);
        }
        CAPTURE(name);
        CAPTURE(k);
        const Outcome reference = solveKinematics(m, motionPlan, data, x, xd, xdd);
        const Outcome compiled = solveMotion(motion, motionState, x, xd, xdd);
        ++result.steps;
        REQUIRE(toString(compiled.status) == toString(reference.status));
        CHECK(compiled.group == reference.group);
        CHECK(compiled.stage == reference.stage);
        if (!reference.ok()) {
            // Continue from the same state in both (the reference's may have moved).
            continue;
        }
        ++result.solved;
        double rate = 1.0, acceleration = 1.0;
        for (const BodyState& b : data.bodies) {
            rate = std::max({rate, b.v.norm() / L, std::abs(b.omega)});
            acceleration = std::max({acceleration, b.a.norm() / L, std::abs(b.alpha)});
        }
        for (std::size_t l = 1; l < data.bodies.size(); ++l) {
            CAPTURE(m.links()[l].name);
            const BodyState& r = data.bodies[l];
            const BodyState& c = motionState.bodies()[l];
            CHECK(near(c.r.x(), r.r.x(), L));
            CHECK(near(c.r.y(), r.r.y(), L));
            CHECK(near(c.c, r.c, 1.0));
            CHECK(near(c.s, r.s, 1.0));
            CHECK(near(c.phi, r.phi, 1.0));
            CHECK(near(c.v.x(), r.v.x(), rate * L));
            CHECK(near(c.v.y(), r.v.y(), rate * L));
            CHECK(near(c.omega, r.omega, rate));
            CHECK(near(c.a.x(), r.a.x(), acceleration * L, 1e-11));
            CHECK(near(c.a.y(), r.a.y(), acceleration * L, 1e-11));
            CHECK(near(c.alpha, r.alpha, acceleration, 1e-11));
        }
        const Reactions forceData = solveReactions(m, referencePlan, data.bodies, m.analysis());
        const Outcome& referenceForces = forceData.outcome;
        const Outcome compiledForces = solveForces(forces, forceState, data.bodies);
        REQUIRE(toString(compiledForces.status) == toString(referenceForces.status));
        CHECK(compiledForces.group == referenceForces.group);
        if (!referenceForces.ok()) continue;
        ++result.forceSteps;
        double force = 1e-300;
        for (const JointReaction& r : forceData.reactions)
            force = std::max({force, r.force.norm(), std::abs(r.normal)});
        for (double e : forceData.efforts) force = std::max(force, std::abs(e) / L);
        for (std::size_t j = 0; j < forceData.reactions.size(); ++j) {
            CAPTURE(m.joints()[j].name);
            const JointReaction& r = forceData.reactions[j];
            const JointReaction& c = forceState.reactions()[j];
            CHECK(near(c.force.x(), r.force.x(), force, 1e-11));
            CHECK(near(c.force.y(), r.force.y(), force, 1e-11));
            CHECK(near(c.normal, r.normal, force, 1e-11));
            CHECK(near(c.moment, r.moment, force * L, 1e-11));
        }
        for (std::size_t a = 0; a < forceData.efforts.size(); ++a)
            CHECK(near(forceState.efforts()[a], forceData.efforts[a], force * L, 1e-11));
    }
    return result;
}

/// A six-bar with a crank and a class-III triad (tests/support: triadMechanism): `motor`
/// gives crank{crank}; triad{ternary, l1, l2, l3}, `tilt` generic{ternary, l1, l2};
/// RRR{crank, l3}: two groups each.
Mechanism triadSixBar() { return mech::triadMechanism().build(); }

/// Bitwise equality of two body states' motion (and the angle when `angle`).
bool sameBits(const BodyState& a, const BodyState& b, bool angle)
{
    const double av[] = {a.r.x(), a.r.y(), a.v.x(), a.v.y(), a.a.x(), a.a.y(), a.c, a.s, a.omega, a.alpha};
    const double bv[] = {b.r.x(), b.r.y(), b.v.x(), b.v.y(), b.a.x(), b.a.y(), b.c, b.s, b.omega, b.alpha};
    return std::memcmp(av, bv, sizeof av) == 0 && (!angle || std::memcmp(&a.phi, &b.phi, sizeof a.phi) == 0);
}

bool sameBits(const JointReaction& a, const JointReaction& b)
{
    const double av[] = {a.force.x(), a.force.y(), a.normal, a.moment};
    const double bv[] = {b.force.x(), b.force.y(), b.normal, b.moment};
    return std::memcmp(av, bv, sizeof av) == 0;
}

}  // namespace

TEST_CASE("every test mechanism and actuator set: the program agrees with the plan's passes")
{
    int cases = 0, steps = 0, forceSteps = 0;
    for (const mech::Case& c : mech::cases()) {
        const Mechanism m = c.make().build();
        if (m.motion().drivers.empty()) continue;
        const Plan forcePlan = decompose(m, ids(m, c.actuators));
        const Comparison result = compareWithPlan(m, forcePlan, c.name);
        ++cases;
        steps += result.solved;
        forceSteps += result.forceSteps;
    }
    CHECK(cases >= 30);
    CHECK(steps > 500);
    CHECK(forceSteps > 500);
}

TEST_CASE("every sample, every actuator: the program agrees with the plan's passes")
{
    int samples = 0;
    for (const auto& entry : std::filesystem::directory_iterator(DYAD_SAMPLES_DIR)) {
        if (entry.path().extension() != ".yaml") continue;
        const Mechanism m = loadMechanism(entry.path().string());
        const std::vector<ActuatorId> drivers = motionDrivers(m);
        if (drivers.size() != 1) {
            (void)compareWithPlan(m, decompose(m, drivers), entry.path().filename().string());
            ++samples;
            continue;
        }
        for (std::uint32_t a = 0; a < m.actuators().size(); ++a) {
            const ActuatorId actuator[] = {ActuatorId{a}};
            (void)compareWithPlan(m, decompose(m, actuator),
                                  entry.path().filename().string() + "/" + m.actuators()[a].name);
        }
        ++samples;
    }
    CHECK(samples >= 10);
}

TEST_CASE("failures: cannot assemble, toggle and dead point as the plan reports them")
{
    // Beyond a non-Grashof four-bar's toggle the RRR cannot assemble; at the toggle it is singular.
    test::MechanismBuilder builder = mech::nonGrashofFourBar();
    const double toggle = mech::nonGrashofToggle();
    builder.drive("motor", toggle - 0.02, toggle + 0.02, 5, 1.0);
    const Mechanism m = builder.build();
    const Plan plan = decompose(m, motionDrivers(m));
    const Program program = compile(m, plan);
    for (const double x : {toggle + 0.01, toggle - 1e-13, toggle - 0.01}) {
        CAPTURE(x);
        ProgramState state(program);
        Data data(m, plan);
        const double xs[] = {x}, xd[] = {1.0}, xdd[] = {0.0};
        const Outcome reference = solveKinematics(m, plan, data, xs, xd, xdd);
        const Outcome compiled = solveMotion(program, state, xs, xd, xdd);
        CHECK(toString(compiled.status) == toString(reference.status));
        CHECK(compiled.group == reference.group);
        CHECK(compiled.stage == reference.stage);
        CHECK(compiled.measureName == reference.measureName);
        CAPTURE(compiled.measure);
        CAPTURE(reference.measure);
        CAPTURE(compiled.measureName);
        // (at a toggle the transmission sine is the square root of a round-off-sized
        // discriminant: both paths agree to √ε)
        CHECK(std::abs(compiled.measure - reference.measure) <= 1e-8 + 1e-6 * std::abs(reference.measure));
    }
    ProgramState state(program);
    const double past[] = {toggle + 0.01}, xd[] = {1.0}, xdd[] = {0.0};
    CHECK(toString(solveMotion(program, state, past, xd, xdd).status) == "cannot-assemble");
    const double at[] = {toggle - 1e-13};
    CHECK(toString(solveMotion(program, state, at, xd, xdd).status) == "singular");

    // A piston-driven slider-crank's crank–rod group at top dead centre under the crank's
    // motion: the piston's dead point, as the plan reports it.
    const Mechanism slider = mech::deadCentreSliderCrank("motor").build();
    const Plan motor = decompose(slider, ids(slider, {"motor"}));
    const Plan piston = decompose(slider, ids(slider, {"piston"}));
    Data data(slider, motor);
    const Plan referencePiston = numericPlan(piston);
    const Program motion = compile(slider, motor);
    const Program force = compile(slider, piston);
    CHECK(toString(force.kernel(1)) == "RRR");
    ProgramState motionState(motion);
    ProgramState forceState(force);
    for (const double angle : {0.0, 0.4}) {
        CAPTURE(angle);
        const double x[] = {angle}, rate[] = {2.0}, acc[] = {0.0};
        REQUIRE(solveKinematics(slider, motor, data, x, rate, acc).ok());
        REQUIRE(solveMotion(motion, motionState, x, rate, acc).ok());
        const Outcome reference = solveReactions(slider, referencePiston, data.bodies, slider.analysis()).outcome;
        const Outcome compiled = solveForces(force, forceState, motionState.bodies());
        CHECK(toString(compiled.status) == toString(reference.status));
        CHECK(toString(compiled.status) == (angle == 0.0 ? "dead-point" : "ok"));
        CHECK(compiled.group == reference.group);
        CHECK(compiled.measureName == reference.measureName);
        for (const JointReaction& r : forceState.reactions()) CHECK(std::isfinite(r.force.norm()));
    }
}

TEST_CASE("a state belongs to its program: another program's state throws")
{
    const Mechanism m = triadSixBar();
    const Plan motorPlan = decompose(m, ids(m, {"motor"}));
    const Plan tiltPlan = decompose(m, ids(m, {"tilt"}));
    REQUIRE(motorPlan.groups.size() == tiltPlan.groups.size());  // the counts cannot tell them apart
    const Program motor = compile(m, motorPlan);
    const Program tilt = compile(m, tiltPlan);
    CHECK(motor.name() == fmt::format("program #{} (class-III triad: motor)", motor.id()));
    CHECK(tilt.name() == fmt::format("program #{} (class-III triad: tilt)", tilt.id()));
    ProgramState motorState(motor);
    ProgramState tiltState(tilt);
    const double x[] = {m.motion().coordinate(0, 1)}, xd[] = {1.0}, xdd[] = {0.0};
    CHECK_THROWS_WITH_AS(
        solveMotion(tilt, motorState, x, xd, xdd),
        fmt::format("solveMotion: the state was built for {}, not for {}", motor.name(), tilt.name()).c_str(),
        std::invalid_argument);
    CHECK_THROWS_WITH_AS(
        solveForces(motor, tiltState),
        fmt::format("solveForces: the state was built for {}, not for {}", tilt.name(), motor.name()).c_str(),
        std::invalid_argument);
    CHECK_THROWS_WITH_AS(
        solveForces(tilt, motorState, motorState.bodies()),
        fmt::format("solveForces: the state was built for {}, not for {}", motor.name(), tilt.name()).c_str(),
        std::invalid_argument);
    CHECK_THROWS_WITH_AS(
        evaluate(tilt, motorState, x, xd, xdd),
        fmt::format("solveMotion: the state was built for {}, not for {}", motor.name(), tilt.name()).c_str(),
        std::invalid_argument);
    // Two compilations of one plan are two programs.
    const Program again = compile(m, motorPlan);
    CHECK(again.id() != motor.id());
    CHECK_THROWS_AS(solveMotion(again, motorState, x, xd, xdd), std::invalid_argument);
    // A copy is the same program.
    const Program copy = motor;
    CHECK(solveMotion(copy, motorState, x, xd, xdd).ok());
    CHECK(evaluate(motor, motorState, x, xd, xdd).ok());
    // The program keeps its own mechanism and plan.
    const Program* survivor = nullptr;
    std::optional<Program> kept;
    {
        const Mechanism temporary = triadSixBar();
        kept = compile(temporary, decompose(temporary, ids(temporary, {"motor"})));
        survivor = &*kept;
    }
    ProgramState state(*survivor);
    CHECK(evaluate(*survivor, state, x, xd, xdd).ok());
    CHECK(survivor->mechanism().name() == "class-III triad");
}

TEST_CASE("misuse: a plan of another mechanism, outputs out of range, wrong driver values")
{
    const Mechanism fourBar = mech::fourBar().build();
    const Mechanism six = triadSixBar();
    const Plan sixPlan = decompose(six, ids(six, {"motor"}));
    CHECK_THROWS_WITH_AS(compile(fourBar, sixPlan),
                         "compile: the plan was not decomposed from mechanism 'four-bar': it has 15 rows, the "
                         "mechanism 9 for the plan's actuators",
                         std::invalid_argument);
    const Plan plan = decompose(fourBar, ids(fourBar, {"motor"}));
    Plan edited = plan;
    edited.groups[1].rows[0] = edited.groups[0].rows[0];
    CHECK_THROWS_WITH_AS(compile(fourBar, edited),
                         "compile: the plan was not decomposed from mechanism 'four-bar': group 1 names row 0 (out "
                         "of range or in two groups)",
                         std::invalid_argument);
    Outputs outputs = Outputs::reactions({JointId{9}});
    CHECK_THROWS_WITH_AS(compile(fourBar, plan, outputs),
                         "compile: the outputs name joint 9, the mechanism has 4 joints", std::invalid_argument);
    outputs = Outputs::kinematics();
    outputs.allMotion = false;
    outputs.motionOf = {LinkId{7}};
    CHECK_THROWS_WITH_AS(compile(fourBar, plan, outputs), "compile: the outputs name link 7, the mechanism has 4 links",
                         std::invalid_argument);
    const PointId badPoint[] = {PointId{99}};
    CHECK_THROWS_WITH_AS(Outputs::motionOfPoints(fourBar, badPoint),
                         "Outputs::motionOfPoints: point 99 of a mechanism with 7 points", std::invalid_argument);
    const Program program = compile(fourBar, plan);
    ProgramState state(program);
    const double two[] = {0.1, 0.2}, one[] = {0.1}, nan[] = {std::nan("")};
    CHECK_THROWS_WITH_AS(solveMotion(program, state, two, one, one),
                         "solveMotion: 2 driver coordinates given for a plan with 1 actuators", std::invalid_argument);
    CHECK_THROWS_WITH_AS(solveMotion(program, state, one, nan, one), "solveMotion: driver rates 0 is not finite",
                         std::invalid_argument);
    const std::vector<BodyState> few(2);
    CHECK_THROWS_WITH_AS(solveForces(program, state, few), "solveForces: 2 body states for 4 links",
                         std::invalid_argument);
    const Program empty;
    CHECK_THROWS_WITH_AS((void)empty.name(), "a default Program holds no compiled plan", std::invalid_argument);
}

TEST_CASE("two threads evaluating one program with their own states: bitwise the results of one thread")
{
    for (const auto& make : {mech::triadMechanism, mech::fourBar, mech::foldingShelf}) {
        const Mechanism m = make().build();
        const Program program = compile(m, decompose(m, motionDrivers(m)));
        const auto run = [&](std::vector<BodyState>& bodies, std::vector<JointReaction>& reactions,
                             std::vector<double>& efforts) {
            ProgramState state(program);
            for (int k = 0; k < m.motion().steps; ++k) {
                const double x[] = {m.motion().coordinate(0, k)}, xd[] = {1.0}, xdd[] = {0.5};
                (void)evaluate(program, state, x, xd, xdd);
                bodies.insert(bodies.end(), state.bodies().begin(), state.bodies().end());
                reactions.insert(reactions.end(), state.reactions().begin(), state.reactions().end());
                efforts.insert(efforts.end(), state.efforts().begin(), state.efforts().end());
            }
        };
        std::vector<BodyState> b0, b1, b2;
        std::vector<JointReaction> r0, r1, r2;
        std::vector<double> e0, e1, e2;
        run(b0, r0, e0);
        std::thread t1([&] { run(b1, r1, e1); });
        std::thread t2([&] { run(b2, r2, e2); });
        t1.join();
        t2.join();
        REQUIRE(b1.size() == b0.size());
        REQUIRE(b2.size() == b0.size());
        bool same = true;
        for (std::size_t k = 0; k < b0.size(); ++k)
            same = same && sameBits(b0[k], b1[k], true) && sameBits(b0[k], b2[k], true);
        for (std::size_t k = 0; k < r0.size(); ++k) same = same && sameBits(r0[k], r1[k]) && sameBits(r0[k], r2[k]);
        same = same && std::memcmp(e0.data(), e1.data(), e0.size() * sizeof(double)) == 0 &&
               std::memcmp(e0.data(), e2.data(), e0.size() * sizeof(double)) == 0;
        CHECK(same);
    }
}

TEST_CASE("output subsets: bitwise the full program's values for what they compute, and only that")
{
    for (const mech::Case& c : mech::cases()) {
        const Mechanism m = c.make().build();
        if (m.motion().drivers.empty()) continue;
        CAPTURE(c.name);
        const Plan motionPlan = decompose(m, motionDrivers(m));
        const Plan forcePlan = decompose(m, ids(m, c.actuators));
        const Program fullMotion = compile(m, motionPlan);
        const Program fullForces = compile(m, forcePlan);
        std::vector<std::pair<Outputs, std::string>> subsets;
        subsets.emplace_back(Outputs::kinematics(), "kinematics");
        subsets.emplace_back(Outputs::effortsOnly(), "efforts");
        for (std::uint32_t j = 0; j < m.joints().size(); j += 2)
            subsets.emplace_back(Outputs::reactions({JointId{j}}), "reaction " + m.joints()[j].name);
        for (std::uint32_t p = 0; p < m.points().size(); p += 3) {
            const PointId point[] = {PointId{p}};
            subsets.emplace_back(Outputs::motionOfPoints(m, point), "point " + m.points()[p].name);
        }
        for (const auto& [outputs, what] : subsets) {
            CAPTURE(what);
            // The motion program for the subset's motion; the force program for its forces.
            Outputs motionOutputs = outputs;
            motionOutputs.allReactions = false;
            motionOutputs.reactionsAt.clear();
            motionOutputs.efforts = false;
            const Program subMotion = compile(m, motionPlan, motionOutputs);
            const Program subForces = compile(m, forcePlan, outputs);
            CHECK(subMotion.computesForces() == false);
            ProgramState fullMotionState(fullMotion), subMotionState(subMotion);
            ProgramState fullForceState(fullForces), subForceState(subForces);
            bool same = true;
            for (int k = 0; k < std::min(m.motion().steps, 12); ++k) {
                std::vector<double> x, xd, xdd;
                for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
                    x.push_back(m.motion().coordinate(d, k));
                    xd.push_back(0.7);
                    xdd.push_back(-0.3);
                }
                const Outcome full = solveMotion(fullMotion, fullMotionState, x, xd, xdd);
                const Outcome sub = solveMotion(subMotion, subMotionState, x, xd, xdd);
                if (!full.ok()) break;
                REQUIRE(sub.ok());
                for (std::uint32_t l = 1; l < m.links().size(); ++l) {
                    const int g = motionPlan.groupOfLink[l];
                    const bool wanted = outputs.allMotion || std::find(outputs.motionOf.begin(), outputs.motionOf.end(),
                                                                       LinkId{l}) != outputs.motionOf.end();
                    if (wanted) CHECK(subMotion.runsForward(static_cast<std::size_t>(g)));
                    if (g >= 0 && subMotion.runsForward(static_cast<std::size_t>(g)))
                        same =
                            same && sameBits(fullMotionState.bodies()[l], subMotionState.bodies()[l], outputs.angles);
                }
                // The forces in the full motion (every body known).
                const Outcome fullF = solveForces(fullForces, fullForceState, fullMotionState.bodies());
                const Outcome subF = solveForces(subForces, subForceState, fullMotionState.bodies());
                CHECK(toString(subF.status) == toString(fullF.status));
                if (!fullF.ok()) continue;
                if (outputs.efforts)
                    same = same && std::memcmp(fullForceState.efforts().data(), subForceState.efforts().data(),
                                               fullForceState.efforts().size() * sizeof(double)) == 0;
                for (JointId j : outputs.reactionsAt)
                    same = same && sameBits(fullForceState.reaction(j), subForceState.reaction(j));
            }
            CHECK(same);
        }
    }
}

TEST_CASE("only what the scene needs: skipped groups, no forces in a kinematic scene, no angle unwrap")
{
    // crank-tree: motor → crank{crank}; RRR{l1a, l1b}; RRR{l2a, l2b}; RRR{l3a, l3b}
    const Mechanism tree = mech::crankTree().build();
    const Plan plan = decompose(tree, ids(tree, {"motor"}));
    REQUIRE(plan.groups.size() == 4);
    const PointId onFirstBranch[] = {tree.links()[tree.linkId("l1a").index()].points.back()};
    const Program points = compile(tree, plan, Outputs::motionOfPoints(tree, onFirstBranch));
    int forward = 0;
    for (std::size_t g = 0; g < plan.groups.size(); ++g) forward += points.runsForward(g);
    CHECK(forward < 4);
    CHECK(points.runsForward(0));
    CHECK_FALSE(points.computesForces());

    // The reactions of the last group need only it (and the motion of everything it uses).
    const Program last = compile(tree, plan, Outputs::reactions({plan.groups[3].externalJoints[0]}));
    CHECK(last.runsBackward(3));
    CHECK_FALSE(last.runsBackward(0));
    // The crank's effort needs every group's equilibrium.
    const Program effort = compile(tree, plan, Outputs::effortsOnly());
    for (std::size_t g = 0; g < plan.groups.size(); ++g) CHECK(effort.runsBackward(g));

    // A kinematic scene computes no forces.
    const Mechanism fourBar = mech::fourBar().build();
    const Plan motor = decompose(fourBar, ids(fourBar, {"motor"}));
    const Program kinematic = compile(fourBar, motor, Outputs::kinematics());
    CHECK_FALSE(kinematic.computesForces());
    Outputs kinematicMode;
    kinematicMode.mode = AnalysisMode::kinematic;
    CHECK_FALSE(compile(fourBar, motor, kinematicMode).computesForces());
    ProgramState state(kinematic);
    const double x[] = {1.2}, xd[] = {1.0}, xdd[] = {0.0};
    REQUIRE(evaluate(kinematic, state, x, xd, xdd).ok());
    for (const JointReaction& r : state.reactions()) CHECK(r.force.norm() == 0.0);

    // Without angle outputs the dyad's bodies keep their drawn angle (no unwrap), with them not.
    const Program efforts = compile(fourBar, motor, Outputs::effortsOnly());
    const Program full = compile(fourBar, motor);
    ProgramState effortState(efforts), fullState(full);
    REQUIRE(evaluate(efforts, effortState, x, xd, xdd).ok());
    REQUIRE(evaluate(full, fullState, x, xd, xdd).ok());
    const LinkId coupler = fourBar.linkId("coupler");
    CHECK(effortState.body(coupler).phi == 0.0);
    CHECK(fullState.body(coupler).phi != 0.0);
    CHECK(effortState.efforts()[0] == fullState.efforts()[0]);
}

TEST_CASE("the kernels: closed forms where the plan has them, the local Newton solve elsewhere")
{
    const auto kernels = [](const Mechanism& m, const std::vector<std::string>& actuators) {
        const Program program = compile(m, decompose(m, ids(m, actuators)));
        std::vector<std::string> out;
        for (std::size_t g = 0; g < program.plan().groups.size(); ++g) out.emplace_back(toString(program.kernel(g)));
        return out;
    };
    using V = std::vector<std::string>;
    CHECK(kernels(mech::fourBar().build(), {"motor"}) == V{"crank", "RRR"});
    CHECK(kernels(mech::fourBar().build(), {"cylinder"}) == V{"revoluteDistance", "RRR"});
    CHECK(kernels(mech::sliderCrank().build(), {"motor"}) == V{"crank", "RRP"});
    CHECK(kernels(mech::sliderCrank().build(), {"piston"}) == V{"slider", "RRR"});
    CHECK(kernels(mech::triadMechanism().build(), {"motor"}) == V{"crank", "triad"});
    CHECK(kernels(mech::quickReturn().build(), {"motor"}) == V{"crank", "revoluteSlot", "RRP"});
    CHECK(kernels(mech::stephensonIII().build(), {"thrust"}) == V{"numeric", "triad"});  // unit{link6}
    // One catalogue: the kernels of the group kinds crank … triad are those kinds, by value
    // and by name; drivenDyad and numeric are no group kind.
    for (int k = 0; k <= static_cast<int>(GroupKind::triad); ++k)
        CHECK(toString(static_cast<KernelKind>(k)) == toString(static_cast<GroupKind>(k)));
    CHECK(toString(KernelKind::drivenDyad) == "drivenDyad");
    CHECK(toString(KernelKind::numeric) == "numeric");
    // The numeric method's plan solves every group by the local Newton solve.
    const Mechanism triad = mech::triadMechanism().build();
    const Program numeric = compile(triad, decompose(triad, ids(triad, {"motor"}), Method::numeric));
    for (std::size_t g = 0; g < numeric.plan().groups.size(); ++g) CHECK(std::string(toString(numeric.kernel(g))) == "numeric");
}

TEST_CASE("the closed forms run where the plan has them: no group falls back to the Newton solve")
{
    // The plan's passes log every closed form that hands a group to the numeric solver; on
    // the regular steps of every test mechanism none does, and the program runs every
    // closed-form group's own kernel (the one named as its kind).
    const auto sink = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
    const auto log = std::make_shared<spdlog::logger>("dyad", sink);
    log->set_level(spdlog::level::debug);
    spdlog::register_logger(log);
    int closedFormGroups = 0;
    for (const mech::Case& c : mech::cases()) {
        const Mechanism m = c.make().build();
        if (m.motion().drivers.empty()) continue;
        CAPTURE(c.name);
        const Plan motionPlan = decompose(m, motionDrivers(m));
        const Plan forcePlan = decompose(m, ids(m, c.actuators));
        const Program program = compile(m, forcePlan);
        for (std::size_t g = 0; g < forcePlan.groups.size(); ++g) {
            const GroupKind kind = forcePlan.groups[g].kind;
            if (forcePlan.groups[g].solver != SolverKind::closedForm) continue;
            ++closedFormGroups;
            CHECK(toString(program.kernel(g)) == toString(kind));  // the kind's own kernel, not numeric
        }
        Data data(m, motionPlan);
        ProgramState forces(program);
        for (int k = 0; k < m.motion().steps; ++k) {
            std::vector<double> x, xd, xdd;
            for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
                x.push_back(m.motion().coordinate(d, k));
                xd.push_back(1.0);
                xdd.push_back(0.5);
            }
            if (!solveKinematics(m, motionPlan, data, x, xd, xdd).ok()) continue;
            (void)solveForces(program, forces, data.bodies);
        }
    }
    const auto fallbacks = [&] {
        int count = 0;
        for (const std::string& line : sink->last_formatted())
            if (line.find("solving it numerically") != std::string::npos ||
                line.find("solving numerically") != std::string::npos) {
                MESSAGE(line);
                ++count;
            }
        return count;
    };
    CHECK(closedFormGroups > 40);
    CHECK(fallbacks() == 0);
    // The log does show a fallback: the piston's dead point hands RRR{crank, rod} over.
    const Mechanism slider = mech::deadCentreSliderCrank("motor").build();
    const Plan motor = decompose(slider, ids(slider, {"motor"}));
    const Plan piston = decompose(slider, ids(slider, {"piston"}));
    Data data(slider, motor);
    const Program pistonProgram = compile(slider, piston);
    ProgramState forces(pistonProgram);
    const double x[] = {0.0}, xd[] = {2.0}, xdd[] = {0.0};
    REQUIRE(solveKinematics(slider, motor, data, x, xd, xdd).ok());
    CHECK(toString(solveForces(pistonProgram, forces, data.bodies).status) == "dead-point");
    spdlog::drop("dyad");
    CHECK(fallbacks() == 1);
}
