// The catalogue of closed-form kernels (dynamics/src/patterns): every closed-form group of
// every test mechanism and sample runs its pattern's own kernel (not the numeric
// fallback), and its motion, reactions and efforts agree with the plan's closed forms
// (solveKinematics + solveReactions) over sweeps through assembly failures, toggles and
// dead points, on the drawn geometries and on randomly perturbed ones.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <numbers>
#include <random>
#include <string>

#include "dyad/assur/kinematics.hpp"
#include "dyad/core/errors.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/kinetostatics.hpp"
#include "dyad/dynamics/program.hpp"
#include "support/builder.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;

namespace {

namespace mech = dyad::test::mechanisms;

struct Subject {
    std::string name;
    MechanismSpec spec;
    std::vector<std::string> actuators;       ///< of the motion
    std::vector<std::string> forceActuators;  ///< of the forces in that motion (empty: the same)
    std::optional<double> centre;             ///< of the sweep of the first actuator (default: as drawn)
};

/// A Scotch yoke with a slot: the yoke slides along ground's x axis, the crank's pin A runs
/// in the yoke's vertical slot (`inYoke`), or the yoke's pin A runs in a slot along the
/// crank: prismaticSlot{yoke} under `motor`, the slot on either side.
test::MechanismBuilder slottedYoke(bool inYoke)
{
    test::MechanismBuilder b(inYoke ? "slotted yoke" : "yoke on a slotted crank");
    b.point("O", 0, 0).point("K", 0.15, 0.1).point("A", 0.3, 0.2).point("Y", 0.3, -0.3);
    b.ground({"O"});
    if (inYoke) {
        b.link("crank", {"O", "A"}, 0.5).link("yoke", {"Y"}, 2.0);
        b.slot("slot", "yoke", "crank", "A", 0, 1).prismatic("guide", "ground", "yoke", "Y", 1, 0);
    }
    else {
        const Vec2 axis = Vec2(0.3, 0.2).normalized();
        b.link("crank", {"O", "K"}, 0.5).link("yoke", {"Y", "A"}, 2.0);
        b.slot("slot", "crank", "yoke", "A", axis.x(), axis.y()).prismatic("guide", "ground", "yoke", "Y", 0, 1);
    }
    b.revolute("O", "ground", "crank");
    b.angle("motor", "O");
    return b;
}

/// A loaded mechanism's spec, to rebuild it with moved points.
MechanismSpec specOf(const Mechanism& m)
{
    MechanismSpec spec;
    spec.name = m.name();
    spec.gravity = m.gravity();
    spec.points.assign(m.points().begin(), m.points().end());
    spec.links.assign(m.links().begin(), m.links().end());
    spec.joints.assign(m.joints().begin(), m.joints().end());
    spec.actuators.assign(m.actuators().begin(), m.actuators().end());
    spec.loads.assign(m.loads().begin(), m.loads().end());
    spec.motion = m.motion();
    spec.analysis = m.analysis();
    return spec;
}

/// Every test mechanism with each of its actuator sets, every sample with each actuator.
std::vector<Subject> subjects()
{
    std::vector<Subject> all;
    for (const mech::Case& c : mech::cases()) all.push_back({c.name, c.make().spec(), c.actuators, {}, {}});
    all.push_back({"slotted-lever/motor", mech::slottedLever().spec(), {"motor"}, {}, {}});
    all.push_back({"slotted-yoke/motor", slottedYoke(true).spec(), {"motor"}, {}, {}});
    all.push_back({"slotted-crank-yoke/motor", slottedYoke(false).spec(), {"motor"}, {}, {}});
    all.push_back({"dead-centre/piston", mech::deadCentreSliderCrank("piston").spec(), {"piston"}, {}, {}});
    // The crank's motion, the piston's forces: its dead point at the drawing.
    all.push_back(
        {"dead-centre/motor+piston", mech::deadCentreSliderCrank("motor").spec(), {"motor"}, {"piston"}, 0.0});
    all.push_back({"slider-crank/motor+piston", mech::sliderCrank().spec(), {"motor"}, {"piston"}, {}});
    all.push_back({"scotch-yoke/motor+push", mech::scotchYoke().spec(), {"motor"}, {"push"}, {}});
    for (const auto& entry : std::filesystem::directory_iterator(DYAD_SAMPLES_DIR)) {
        if (entry.path().extension() != ".yaml") continue;
        const Mechanism m = loadMechanism(entry.path().string());
        const std::string file = entry.path().filename().string();
        if (m.motion().drivers.size() != 1) {
            std::vector<std::string> drivers;
            for (const Driver& d : m.motion().drivers) drivers.push_back(m.actuator(d.actuator).name);
            all.push_back({file + "/motion", specOf(m), drivers, {}, {}});
            continue;
        }
        for (const Actuator& a : m.actuators())
            if (a.type != ActuatorType::force && a.type != ActuatorType::torque)
                all.push_back({file + "/" + a.name, specOf(m), {a.name}, {}, {}});
    }
    return all;
}

/// The spec with every point moved by up to `amount`·(length scale) in x and y.
MechanismSpec perturbed(MechanismSpec spec, std::mt19937& random, double amount)
{
    double scale = 0.0;
    for (const Point& p : spec.points) scale = std::max(scale, p.position.norm());
    std::uniform_real_distribution<double> offset(-amount * scale, amount * scale);
    for (Point& p : spec.points) p.position += Vec2(offset(random), offset(random));
    return spec;
}

struct Tally {
    std::map<std::string, int> kernelSteps;  ///< by kernel: steps its group solved (forward and backward)
    int steps = 0, failures = 0, forceFailures = 0, compared = 0;
};

bool near(double a, double b, double scale, double tol) { return std::abs(a - b) <= tol * scale; }

/// Sweeps the subject's actuators over `steps` values (angles a turn and a half about the
/// drawing, slides and distances ±60% of the length scale), both paths from the drawn
/// configuration after each failure, and compares everything. Subjects with a numeric
/// group are left to test_program (their Newton solves near singular configurations
/// agree only to the solver's tolerance); returns false for them.
bool sweep(const Subject& subject, const Mechanism& m, int steps, Tally& tally)
{
    std::vector<ActuatorId> actuators, forceActuators;
    for (const std::string& a : subject.actuators) actuators.push_back(m.actuatorId(a));
    for (const std::string& a : subject.forceActuators) forceActuators.push_back(m.actuatorId(a));
    const Plan plan = decompose(m, actuators);
    const bool sameForces = forceActuators.empty();
    const Plan forcePlan = sameForces ? plan : decompose(m, forceActuators);
    for (const Plan* p : {&plan, &forcePlan})
        for (const Group& group : p->groups)
            if (group.solver != SolverKind::closedForm) return false;
    const Program program = compile(m, plan);
    const Program forceProgram = compile(m, forcePlan);
    ProgramState forceState(forceProgram);
    for (std::size_t g = 0; g < forcePlan.groups.size(); ++g)
        CHECK(std::string(toString(forceProgram.kernel(g))) == std::string(toString(forcePlan.closedForms[g]->kind)));
    // The pattern's kernel, never the fallback, in every closed-form group.
    for (std::size_t g = 0; g < plan.groups.size(); ++g) {
        CAPTURE(plan.groups[g].label(m));
        REQUIRE(plan.closedForms[g].has_value());
        CHECK(std::string(toString(program.kernel(g))) == std::string(toString(plan.closedForms[g]->kind)));
    }
    ProgramState state(program);
    auto data = std::make_unique<Data>(m, plan);
    // The forces' reference: the same actuators with every group's equilibrium solved by the
    // numeric method (J_kkᵀλ = W), independent of the closed-form kernels.
    const Program referenceProgram = compile(m, decompose(m, forcePlan.actuators, Method::numeric));
    ProgramState numericForces(referenceProgram);
    const double L = m.lengthScale();
    for (int k = 0; k < steps; ++k) {
        const double t = -1.0 + 2.0 * k / (steps - 1);
        std::vector<double> x, xd, xdd;
        for (std::size_t d = 0; d < actuators.size(); ++d) {
            const Actuator& a = m.actuator(actuators[d]);
            const double x0 = d == 0 && subject.centre ? *subject.centre : drawnCoordinate(m, actuators[d]);
            const bool angular = a.type == ActuatorType::angle || a.type == ActuatorType::orientation;
            x.push_back(x0 + (angular ? 1.5 * std::numbers::pi : 0.6 * L) * t * (d % 2 ? -1.0 : 1.0));
            xd.push_back(1.3 - 0.4 * static_cast<double>(d));
            xdd.push_back(-0.7 + 0.2 * static_cast<double>(d));
        }
        CAPTURE(subject.name);
        CAPTURE(k);
        ++tally.steps;
        const Outcome reference = solveKinematics(m, plan, *data, x, xd, xdd);
        const Outcome compiled = evaluate(program, state, x, xd, xdd);
        if (!reference.ok()) {
            REQUIRE(toString(compiled.status) == toString(reference.status));
            CHECK(compiled.group == reference.group);
            CHECK(compiled.stage == reference.stage);
            ++tally.failures;
            data = std::make_unique<Data>(m, plan);
            state.reset();
            continue;
        }
        const Outcome referenceForces = solveForces(referenceProgram, numericForces, data->bodies);
        const Outcome compiledForces = sameForces ? compiled : solveForces(forceProgram, forceState, state.bodies());
        REQUIRE(toString(compiledForces.status) == toString(referenceForces.status));
        CHECK(compiledForces.group == referenceForces.group);
        const std::span<const JointReaction> reactions = sameForces ? state.reactions() : forceState.reactions();
        const std::span<const double> efforts = sameForces ? state.efforts() : forceState.efforts();
        double rate = 1.0, acceleration = 1.0;
        for (const BodyState& b : data->bodies) {
            rate = std::max({rate, b.v.norm() / L, std::abs(b.omega)});
            acceleration = std::max({acceleration, b.a.norm() / L, std::abs(b.alpha)});
        }
        for (std::size_t l = 1; l < data->bodies.size(); ++l) {
            CAPTURE(m.links()[l].name);
            const BodyState& r = data->bodies[l];
            const BodyState& c = state.bodies()[l];
            CHECK(near(c.r.x(), r.r.x(), L, 1e-12));
            CHECK(near(c.r.y(), r.r.y(), L, 1e-12));
            CHECK(near(c.c, r.c, 1.0, 1e-12));
            CHECK(near(c.s, r.s, 1.0, 1e-12));
            CHECK(near(c.phi, r.phi, 1.0, 1e-12));
            CHECK(near(c.v.x(), r.v.x(), rate * L, 1e-12));
            CHECK(near(c.v.y(), r.v.y(), rate * L, 1e-12));
            CHECK(near(c.omega, r.omega, rate, 1e-12));
            CHECK(near(c.a.x(), r.a.x(), acceleration * L, 1e-11));
            CHECK(near(c.a.y(), r.a.y(), acceleration * L, 1e-11));
            CHECK(near(c.alpha, r.alpha, acceleration, 1e-11));
        }
        if (!referenceForces.ok()) {
            ++tally.forceFailures;
            continue;
        }
        double force = 1e-300;
        for (const JointReaction& r : numericForces.reactions())
            force = std::max({force, r.force.norm(), std::abs(r.normal)});
        for (double e : numericForces.efforts()) force = std::max(force, std::abs(e) / L);
        for (std::size_t j = 0; j < numericForces.reactions().size(); ++j) {
            CAPTURE(m.joints()[j].name);
            const JointReaction& r = numericForces.reactions()[j];
            const JointReaction& c = reactions[j];
            CHECK(near(c.force.x(), r.force.x(), force, 1e-11));
            CHECK(near(c.force.y(), r.force.y(), force, 1e-11));
            CHECK(near(c.normal, r.normal, force, 1e-11));
            CHECK(near(c.moment, r.moment, force * L, 1e-11));
        }
        for (std::size_t a = 0; a < numericForces.efforts().size(); ++a)
            CHECK(near(efforts[a], numericForces.efforts()[a], force * L, 1e-11));
        ++tally.compared;
        for (std::size_t g = 0; g < plan.groups.size(); ++g)
            ++tally.kernelSteps[std::string(toString(program.kernel(g)))];
        if (!sameForces)
            for (std::size_t g = 0; g < forcePlan.groups.size(); ++g)
                ++tally.kernelSteps[std::string(toString(forceProgram.kernel(g)))];
    }
    return true;
}

constexpr std::array<std::string_view, 10> kPatterns{
    "crank", "slider", "revoluteDistance", "revoluteSlot", "prismaticSlot", "RRR", "RRP", "RPR", "PRP", "RPP"};

}  // namespace

TEST_CASE("every closed-form pattern runs its own kernel and agrees with the plan's closed forms")
{
    Tally tally;
    int swept = 0;
    for (const Subject& s : subjects()) swept += sweep(s, Mechanism(s.spec), 61, tally) ? 1 : 0;
    CHECK(swept > 30);
    for (std::string_view pattern : kPatterns) {
        CAPTURE(std::string(pattern));
        CHECK(tally.kernelSteps[std::string(pattern)] > 20);
    }
    for (const auto& [kernel, count] : tally.kernelSteps) MESSAGE(kernel << ": " << count << " group steps");
    MESSAGE(tally.compared << " of " << tally.steps << " steps compared; " << tally.failures << " motion failures, "
                           << tally.forceFailures << " force failures (statuses equal)");
    // The sweeps pass through assembly failures and toggles, and dead points where the
    // kernels hand the equilibrium to the numeric solve.
    CHECK(tally.failures > 50);
    CHECK(tally.forceFailures > 0);
}

TEST_CASE("randomly perturbed geometries: the kernels agree with the plan's closed forms")
{
    std::mt19937 random(20261225);
    Tally tally;
    int mechanisms = 0;
    for (const Subject& s : subjects())
        for (int trial = 0; trial < 3; ++trial) {
            const MechanismSpec spec = perturbed(s.spec, random, 0.03);
            std::optional<Mechanism> m;
            try {
                m.emplace(spec);
                (void)decompose(*m, std::vector<ActuatorId>{});
            }
            catch (const ModelError&) {
            }
            if (!m) continue;
            std::vector<ActuatorId> actuators;
            for (const std::string& a : s.actuators) actuators.push_back(m->actuatorId(a));
            try {
                (void)decompose(*m, actuators);
            }
            catch (const ModelError&) {
                continue;  // e.g. singular at the perturbed drawing
            }
            mechanisms += sweep(s, *m, 25, tally) ? 1 : 0;
        }
    CHECK(mechanisms > 80);
    for (std::string_view pattern : kPatterns) {
        CAPTURE(std::string(pattern));
        CHECK(tally.kernelSteps[std::string(pattern)] > 0);
    }
}
