// Closed-form kinematics of the driver units and class-II dyads (docs/numerics.md) against
// the row equations of dyad/assur/equations.hpp: for every kind, random geometries (pin
// offsets, guide offsets, either link carrying a prismatic axis, known bodies that move),
// checked by the rows' residuals, a Newton solve of the group's rows, J q̇ = ẋ, J q̈ + c = ẍ
// and central finite differences; plus toggles, too-short dyads and a crank sweep.
//
// The random cases (namespace closed_form_test) are in support/closed_form_cases.hpp.
#include <doctest/doctest.h>

#include <array>
#include <utility>

#include "dyad/assur/kinematics.hpp"
#include "support/closed_form_cases.hpp"
#include "support/mechanisms.hpp"

using namespace closed_form_test;

namespace {

struct Tally {
    int checked = 0;
    int failedAssembly = 0;
    int newtonCompared = 0;
    int negativeBranch = 0;  ///< checked cases with σ = −1
    double worstPosition = 0.0;
    double worstNewton = 0.0;
    double worstVelocity = 0.0;
    double worstAcceleration = 0.0;
    double worstFiniteVelocity = 0.0;
    double worstFiniteAcceleration = 0.0;
};

Tally runKinematics(const Kind& kind, std::uint32_t seed, int trials)
{
    Rng rng{std::mt19937(seed)};
    Tally tally;
    for (int attempt = 0; attempt < 6 * trials && tally.checked < trials; ++attempt) {
        const Case cs = kind.factory(rng);
        const Mechanism& m = cs.mechanism;
        const Plan& plan = cs.plan;
        const Group& g = cs.group();
        const States drawn = drawnStates(m);
        if (cs.sine(m, drawn) < 0.2) continue;  // near-degenerate drawing
        REQUIRE(hasClosedForm(m, plan, g));
        const double sigma = cs.branch(m, drawn);
        CHECK(closedFormBranch(m, plan, g) == static_cast<int>(sigma));
        const std::vector<double> x0 = drawnCoordinates(m, plan);

        // The drawn configuration is reproduced exactly: the branch is the drawn one.
        States q = drawn;
        REQUIRE(solveClosedFormPositions(m, plan, g, q, x0).ok());
        for (LinkId l : g.links) {
            CHECK((q[l.index()].r - m.link(l).origin).norm() <= 1e-12);
            CHECK(std::abs(q[l.index()].phi) <= 1e-12);
        }

        // Known bodies and the driver moved.
        std::vector<double> x = x0;
        perturb(cs, rng, q, x, rng.uniform(0.02, 0.3));
        const Outcome outcome = solveClosedFormPositions(m, plan, g, q, x);
        CHECK(allFinite(q));
        if (!outcome.ok()) {
            CHECK((outcome.status == StepStatus::cannotAssemble || outcome.status == StepStatus::singular));
            CHECK(std::isfinite(outcome.measure));
            CHECK(outcome.group == g.label(m));
            ++tally.failedAssembly;
            continue;
        }
        const double residual = positionResidual(cs, q, x);
        tally.worstPosition = std::max(tally.worstPosition, residual);
        CHECK(residual <= 1e-12 * m.lengthScale());
        CHECK(cs.branch(m, q) == sigma);
        if (cs.sine(m, q) < 0.2) continue;  // near a toggle: the checks below would measure conditioning

        // The numeric reference: Newton on the group's rows from the drawing.
        States reference = q;
        for (LinkId l : g.links) reference[l.index()] = drawn[l.index()];
        if (newtonSolve(cs, reference, x) && cs.branch(m, reference) == sigma) {
            ++tally.newtonCompared;
            double difference = 0.0;
            for (LinkId l : g.links) {
                // Newton may land a whole turn away: compare the rotation, not the unwrapped angle
                const double turn = reference[l.index()].phi - q[l.index()].phi;
                difference = std::max({difference, (reference[l.index()].r - q[l.index()].r).norm(),
                                       std::abs(std::remainder(turn, 2.0 * std::numbers::pi))});
            }
            tally.worstNewton = std::max(tally.worstNewton, difference);
            CHECK(difference <= 1e-10);
        }

        const auto [xd, xdd] = randomRates(cs, rng, q);
        REQUIRE(solveClosedFormVelocities(m, plan, g, q, xd).ok());
        const auto [velocity, vScale] = rateResidual(cs, q, xd, false);
        tally.worstVelocity = std::max(tally.worstVelocity, velocity / vScale);
        CHECK(velocity <= 1e-11 * vScale);
        REQUIRE(solveClosedFormAccelerations(m, plan, g, q, xdd).ok());
        const auto [acceleration, aScale] = rateResidual(cs, q, xdd, true);
        tally.worstAcceleration = std::max(tally.worstAcceleration, acceleration / aScale);
        CHECK(acceleration <= 1e-11 * aScale);
        CHECK(allFinite(q));

        const FiniteDifferenceError fd = finiteDifferences(cs, q, x, xd, xdd);
        tally.worstFiniteVelocity = std::max(tally.worstFiniteVelocity, fd.velocity);
        tally.worstFiniteAcceleration = std::max(tally.worstFiniteAcceleration, fd.acceleration);
        CHECK(fd.velocity <= 1e-7);
        CHECK(fd.acceleration <= 1e-6);
        ++tally.checked;
        if (sigma < 0) ++tally.negativeBranch;
    }
    return tally;
}

/// Builds a one-group case by hand (deterministic geometry).
Case handCase(const MechanismBuilder& builder, GroupKind kind, std::vector<std::string> links,
              std::vector<std::string> actuators = {})
{
    return makeCase(builder, kind, std::move(links), std::move(actuators), one, one);
}

}  // namespace

TEST_CASE("closed forms: every kind on random geometries satisfies its rows and matches Newton")
{
    std::uint32_t seed = 20240611;
    for (const Kind& kind : allKinds()) {
        CAPTURE(kind.name);
        const Tally t = runKinematics(kind, seed++, 150);
        MESSAGE(kind.name << ": checked " << t.checked << " (σ = −1: " << t.negativeBranch << "), cannot assemble "
                          << t.failedAssembly << ", Newton " << t.newtonCompared << " | worst position "
                          << t.worstPosition << ", vs Newton " << t.worstNewton << ", J q̇ " << t.worstVelocity
                          << ", J q̈ " << t.worstAcceleration << ", FD v " << t.worstFiniteVelocity << ", FD a "
                          << t.worstFiniteAcceleration);
        CHECK(t.checked == 150);
        CHECK(t.newtonCompared >= 100);
        if (kind.name == "RRR" || kind.name == "RRP" || kind.name == "PRR" || kind.name == "RPR" ||
            kind.name == "revolute + distance" || kind.name == "revolute + slot")
            CHECK(t.negativeBranch >= 30);  // both assembly modes are exercised
    }
}

TEST_CASE("closed-form primitives on hand-computed values")
{
    const double r3 = std::sqrt(3.0);
    const CircleCircle up = rrrPosition(Vec2(0, 0), 1.0, Vec2(1, 0), 1.0, 1);
    CHECK(up.point.x() == doctest::Approx(0.5));
    CHECK(up.point.y() == doctest::Approx(r3 / 2));
    CHECK(up.discriminant == doctest::Approx(0.75));
    CHECK(rrrPosition(Vec2(0, 0), 1.0, Vec2(1, 0), 1.0, -1).point.y() == doctest::Approx(-r3 / 2));
    CHECK(rrrPosition(Vec2(0, 0), 1.0, Vec2(3, 0), 1.0, 1).discriminant < 0.0);
    CHECK(rrrPosition(Vec2(1, 1), 1.0, Vec2(1, 1), 1.0, 1).degenerate);

    const CircleLine line = rrpPosition(Vec2(0, 0), 2.0, Vec2(0, 1), Vec2(1, 0), 1);
    CHECK(line.along == doctest::Approx(r3));
    CHECK(line.point.y() == doctest::Approx(1.0));
    CHECK(rrpPosition(Vec2(0, 0), 2.0, Vec2(0, 1), Vec2(1, 0), -1).along == doctest::Approx(-r3));

    const LineThroughPoint lever = rprDirection(Vec2(1, 1), 1.0, 1);  // (1,1) = 1·(1,0) + 1·(0,1)
    CHECK(lever.axis.x() == doctest::Approx(1.0));
    CHECK(lever.axis.y() == doctest::Approx(0.0).epsilon(1e-12));
    CHECK(lever.rho == doctest::Approx(1.0));
    CHECK(rprDirection(Vec2(0, 0.5), 1.0, 1).discriminant < 0.0);

    const TwoSlides slides = twoSlides(Vec2(1, 2), Vec2(1, 0), Vec2(0, 1));
    CHECK(slides.s1 == doctest::Approx(1.0));
    CHECK(slides.s2 == doctest::Approx(2.0));
    CHECK(twoSlides(Vec2(1, 2), Vec2(1, 0), Vec2(-1, 0)).sine == 0.0);
}

TEST_CASE("closed forms: toggles are singular, short dyads cannot assemble, nothing is NaN")
{
    const auto expectPosition = [](const Case& cs, States q, std::span<const double> x, StepStatus status) {
        const BodyState before = q[cs.group().links[0].index()];
        const Outcome o = solveClosedFormPositions(cs.mechanism, cs.plan, cs.group(), q, x);
        CHECK((o.status == status));
        CHECK(std::isfinite(o.measure));
        CHECK(o.group == cs.group().label(cs.mechanism));
        CHECK(o.stage == "position");
        CHECK(allFinite(q));
        if (status == StepStatus::cannotAssemble) CHECK(q[cs.group().links[0].index()].r == before.r);
        if (status == StepStatus::singular) {
            // clamped to the toggle, which satisfies the rows; the velocity matrix is singular
            CHECK(positionResidual(cs, q, x) <= 1e-6);
            const Outcome v = solveClosedFormVelocities(cs.mechanism, cs.plan, cs.group(), q, x);
            CHECK((v.status == StepStatus::singular));
            CHECK(allFinite(q));
        }
        return o;
    };

    SUBCASE("RRR stretched straight, then too short")
    {
        // A(0,0)–B(1,0)–C(3,0): L1 + L2 = |AC|
        const Case cs = handCase(MechanismBuilder("toggle")
                                     .point("A", 0, 0)
                                     .point("B", 1, 0)
                                     .point("C", 3, 0)
                                     .point("Oc", 3, 1)
                                     .ground({"A"})
                                     .link("i", {"A", "B"})
                                     .link("j", {"B", "C"})
                                     .link("c", {"Oc", "C"})
                                     .revolute("A", "ground", "i")
                                     .revolute("B", "i", "j")
                                     .revolute("C", "j", "c"),
                                 GroupKind::RRR, {"i", "j"});
        States q = drawnStates(cs.mechanism);
        const Outcome o = expectPosition(cs, q, {}, StepStatus::singular);
        CHECK(std::abs(o.measure) <= 1e-6);
        q[cs.mechanism.linkId("c").index()].r.x() += 0.5;
        expectPosition(cs, q, {}, StepStatus::cannotAssemble);
    }
    SUBCASE("RRP crank perpendicular to the guide, then out of reach")
    {
        const Case cs = handCase(MechanismBuilder("toggle")
                                     .point("A", 0, 1)
                                     .point("B", 0, 0)
                                     .point("Oa", 1, 1)
                                     .link("a", {"Oa", "A"})
                                     .link("i", {"A", "B"})
                                     .link("j", {"B"})
                                     .revolute("A", "a", "i")
                                     .revolute("B", "i", "j")
                                     .prismatic("P", "ground", "j", "B", 1, 0),
                                 GroupKind::RRP, {"i", "j"});
        States q = drawnStates(cs.mechanism);
        expectPosition(cs, q, {}, StepStatus::singular);
        q[cs.mechanism.linkId("a").index()].r.y() += 0.5;
        expectPosition(cs, q, {}, StepStatus::cannotAssemble);
    }
    SUBCASE("RPR with the guide through the pin's foot, then |d| < e")
    {
        const Case cs = handCase(MechanismBuilder("toggle")
                                     .point("A", 0, 0)
                                     .point("C", 0, 1)
                                     .point("Pi", 1, 0)
                                     .point("Pj", 1, 1)
                                     .point("Oc", -1, 1)
                                     .ground({"A"})
                                     .link("i", {"A", "Pi"})
                                     .link("j", {"C", "Pj"})
                                     .link("c", {"Oc", "C"})
                                     .revolute("A", "ground", "i")
                                     .revolute("C", "j", "c")
                                     .prismatic("P", "i", "j", "Pj", 1, 0),
                                 GroupKind::RPR, {"i", "j"});
        States q = drawnStates(cs.mechanism);
        expectPosition(cs, q, {}, StepStatus::singular);
        q[cs.mechanism.linkId("c").index()].r.y() -= 0.5;
        expectPosition(cs, q, {}, StepStatus::cannotAssemble);
    }
    SUBCASE("PRP and RPP with parallel guides")
    {
        const Case prp = handCase(MechanismBuilder("parallel")
                                      .point("B", 0, 0)
                                      .point("Pi", 1, 0)
                                      .point("Pj", 0, 1)
                                      .link("i", {"B", "Pi"})
                                      .link("j", {"B", "Pj"})
                                      .prismatic("P1", "ground", "i", "B", 1, 0)
                                      .revolute("B", "i", "j")
                                      .prismatic("P3", "ground", "j", "Pj", -1, 0),
                                  GroupKind::PRP, {"i", "j"});
        expectPosition(prp, drawnStates(prp.mechanism), {}, StepStatus::singular);
        const Case rpp = handCase(MechanismBuilder("parallel")
                                      .point("A", 0, 0)
                                      .point("Pi", 1, 0)
                                      .point("Pj", 0, 1)
                                      .point("Qj", 1, 1)
                                      .ground({"A"})
                                      .link("i", {"A", "Pi"})
                                      .link("j", {"Pj", "Qj"})
                                      .revolute("A", "ground", "i")
                                      .prismatic("P2", "i", "j", "Pj", 1, 1)
                                      .prismatic("P3", "ground", "j", "Qj", 1, 1),
                                  GroupKind::RPP, {"i", "j"});
        expectPosition(rpp, drawnStates(rpp.mechanism), {}, StepStatus::singular);
    }
    SUBCASE("revolute + distance driver at full stretch, then too short")
    {
        const Case cs = handCase(MechanismBuilder("toggle")
                                     .point("O", 0, 0)
                                     .point("E", 1, 0)
                                     .point("F", 3, 0)
                                     .ground({"O", "F"})
                                     .link("b", {"O", "E"})
                                     .revolute("O", "ground", "b")
                                     .distance("cylinder", "F", "ground", "E", "b"),
                                 GroupKind::revoluteDistance, {"b"}, {"cylinder"});
        const States q = drawnStates(cs.mechanism);
        const std::vector<double> stretched{2.0};
        expectPosition(cs, q, stretched, StepStatus::singular);
        const std::vector<double> tooShort{1.5};
        expectPosition(cs, q, tooShort, StepStatus::cannotAssemble);
        const std::vector<double> negative{-1.0};
        expectPosition(cs, q, negative, StepStatus::cannotAssemble);
    }
    SUBCASE("revolute + slot, pin on the body and slot in the body")
    {
        const Case pin = handCase(MechanismBuilder("toggle")
                                      .point("O", 0, 1)
                                      .point("P", 0, 0)
                                      .point("Q", 5, 0)
                                      .ground({"O", "Q"})
                                      .link("b", {"O", "P"})
                                      .revolute("O", "ground", "b")
                                      .slot("S", "ground", "b", "P", 1, 0),
                                  GroupKind::revoluteSlot, {"b"});
        expectPosition(pin, drawnStates(pin.mechanism), {}, StepStatus::singular);
        const Case lever = handCase(MechanismBuilder("toggle")
                                        .point("O", 0, 0)
                                        .point("E", 1, 0)
                                        .point("Q", 0, 1)
                                        .point("Oc", 1, 1)
                                        .ground({"O"})
                                        .link("b", {"O", "E"})
                                        .link("c", {"Oc", "Q"})
                                        .revolute("O", "ground", "b")
                                        .slot("S", "b", "c", "Q", 1, 0),
                                    GroupKind::revoluteSlot, {"b"});
        States q = drawnStates(lever.mechanism);
        expectPosition(lever, q, {}, StepStatus::singular);
        q[lever.mechanism.linkId("c").index()].r.y() -= 0.5;
        expectPosition(lever, q, {}, StepStatus::cannotAssemble);
    }
}

TEST_CASE("closed forms: which groups have one")
{
    Rng rng{std::mt19937(7)};
    Case cs = rrrCase(rng);
    CHECK(hasClosedForm(cs.mechanism, cs.plan, cs.group()));
    Group wrong = cs.group();
    wrong.kind = GroupKind::RRP;  // the rows say RRR
    CHECK_FALSE(hasClosedForm(cs.mechanism, cs.plan, wrong));
    wrong.kind = GroupKind::generic;
    CHECK_FALSE(hasClosedForm(cs.mechanism, cs.plan, wrong));
    States drawn = drawnStates(cs.mechanism);
    const Outcome o = solveClosedFormPositions(cs.mechanism, cs.plan, wrong, drawn, {});
    CHECK((o.status == StepStatus::noConvergence));
    CHECK(o.measureName == "no closed form");
    Group missing = cs.group();
    missing.rows.pop_back();
    CHECK_FALSE(hasClosedForm(cs.mechanism, cs.plan, missing));

    // A one-body group's kind is read off its rows; a unit kind its rows do not fit has none.
    CHECK_FALSE(closedFormUnitKind(cs.mechanism, cs.plan, cs.group()).has_value());  // a dyad
    const std::array<std::pair<Case, GroupKind>, 5> units{{{crankCase(rng), GroupKind::crank},
                                                           {sliderCase(rng), GroupKind::slider},
                                                           {revoluteDistanceCase(rng), GroupKind::revoluteDistance},
                                                           {revoluteSlotCase(rng), GroupKind::revoluteSlot},
                                                           {prismaticSlotCase(rng), GroupKind::prismaticSlot}}};
    for (const auto& [unit, kind] : units) {
        CAPTURE(toString(kind));
        CHECK((closedFormUnitKind(unit.mechanism, unit.plan, unit.group()) == kind));
        CHECK(hasClosedForm(unit.mechanism, unit.plan, unit.group()));
        for (const auto& [other, otherKind] : units) {
            (void)other;
            if (otherKind == kind) continue;
            Group renamed = unit.group();
            renamed.kind = otherKind;
            CHECK_FALSE(hasClosedForm(unit.mechanism, unit.plan, renamed));
        }
        Group unknown = unit.group();
        unknown.kind = GroupKind::unit;
        CHECK_FALSE(hasClosedForm(unit.mechanism, unit.plan, unknown));
    }

    // A dyad with a driver inside (7 rows) and PPP have no closed form.
    const Case ppp = handCase(MechanismBuilder("PPP")
                                  .point("A", 0, 0)
                                  .point("B", 1, 0)
                                  .point("C", 0, 1)
                                  .point("D", 1, 1)
                                  .link("i", {"A", "B"})
                                  .link("j", {"C", "D"})
                                  .prismatic("P1", "ground", "i", "A", 1, 0)
                                  .prismatic("P2", "i", "j", "C", 0, 1)
                                  .prismatic("P3", "ground", "j", "D", 1, 1),
                              GroupKind::generic, {"i", "j"});
    Group pppGroup = ppp.group();
    CHECK_FALSE(hasClosedForm(ppp.mechanism, ppp.plan, pppGroup));
    const Case driven = handCase(MechanismBuilder("driven RRR")
                                     .point("A", 0, 0)
                                     .point("B", 1, 0.5)
                                     .point("C", 2, 0)
                                     .ground({"A", "C"})
                                     .link("i", {"A", "B"})
                                     .link("j", {"B", "C"})
                                     .revolute("A", "ground", "i")
                                     .revolute("B", "i", "j")
                                     .revolute("C", "j", "ground")
                                     .angle("motor", "B"),
                                 GroupKind::RRR, {"i", "j"}, {"motor"});
    CHECK_FALSE(hasClosedForm(driven.mechanism, driven.plan, driven.group()));
}

TEST_CASE("closed forms: a crank–rocker sweep keeps angles unwrapped and closes after a turn")
{
    // Grashof crank–rocker: ground OR = 1, crank OP = 0.3, coupler PQ = 0.9, rocker RQ = 0.8.
    const double t = 1.0;
    const Vec2 P(0.3 * std::cos(t), 0.3 * std::sin(t));
    const Vec2 R(1.0, 0.0);
    // Q: circle(P, 0.9) ∩ circle(R, 0.8), upper solution (computed here independently)
    const Vec2 d = R - P;
    const double D = d.norm();
    const double a = (0.81 - 0.64 + D * D) / (2 * D);
    const Vec2 Q = P + (a / D) * d + (std::sqrt(0.81 - a * a) / D) * perp(d);
    const Mechanism m = dyad::test::mechanisms::fourBarThrough("four-bar", P, Q).build();
    Plan plan;
    plan.actuators = {m.actuatorId("motor")};
    plan.rows = constraintRows(m, plan.actuators);
    Group crank;
    crank.kind = GroupKind::crank;
    crank.links = {m.linkId("crank")};
    crank.rows = {0, 1, 8};
    Group dyad;
    dyad.kind = GroupKind::RRR;
    dyad.links = {m.linkId("coupler"), m.linkId("rocker")};
    dyad.rows = {2, 3, 4, 5, 6, 7};
    REQUIRE(hasClosedForm(m, plan, crank));
    REQUIRE(hasClosedForm(m, plan, dyad));
    dyad.branch = closedFormBranch(m, plan, dyad);
    CHECK(dyad.branch == 1);  // Q above the line P→R

    States q = drawnStates(m);
    const double x0 = drawnCoordinate(m, plan.actuators[0]);
    CHECK(x0 == doctest::Approx(t));
    const int steps = 360;
    std::vector<double> previous(m.links().size(), 0.0);
    double biggestStep = 0.0;
    for (int k = 0; k <= steps; ++k) {
        const std::vector<double> x{x0 + 2.0 * std::numbers::pi * k / steps};
        REQUIRE(solveClosedFormPositions(m, plan, crank, q, x).ok());
        REQUIRE(solveClosedFormPositions(m, plan, dyad, q, x).ok());
        for (std::size_t l = 1; l < q.size(); ++l) {
            biggestStep = std::max(biggestStep, std::abs(q[l].phi - previous[l]));
            previous[l] = q[l].phi;
        }
    }
    CHECK(biggestStep < 0.1);
    CHECK(q[m.linkId("crank").index()].phi == doctest::Approx(2.0 * std::numbers::pi));
    CHECK(std::abs(q[m.linkId("coupler").index()].phi) <= 1e-9);  // back, not one turn off
    CHECK(std::abs(q[m.linkId("rocker").index()].phi) <= 1e-9);
    CHECK((q[m.linkId("coupler").index()].r - P).norm() <= 1e-9);
}

namespace {

/// max over the plan's rows of the scaled residual |Φs| (angle rows × L).
double worstScaledResidual(const Mechanism& m, const Plan& plan, const Data& data, std::span<const double> x)
{
    double worst = 0.0;
    for (const Row& row : plan.rows) {
        if (!row.holonomic()) continue;
        const double value = rowValue(plan, row, x);
        const double residual = evaluateRow(m, row, data.bodies, value).residual;
        worst = std::max(worst, std::abs(residual) * (row.angleType() ? m.lengthScale() : 1.0));
    }
    return worst;
}

}  // namespace

TEST_CASE("SolveOptions::tolerance: a looser Newton tolerance leaves a larger but bounded residual")
{
    const Mechanism m = dyad::test::mechanisms::fourBar().build();
    const ActuatorId motor = m.actuatorId("motor");
    const Plan numeric = decompose(m, std::span<const ActuatorId>(&motor, 1), Method::numeric);
    const Plan plan = decompose(m, std::span<const ActuatorId>(&motor, 1), Method::plan);
    // The position scale S of SolveOptions (extent or distance from the origin).
    double scale = m.lengthScale();
    for (const Point& p : m.points()) scale = std::max(scale, p.position.cwiseAbs().maxCoeff());

    const double drawn = drawnCoordinate(m, motor);
    for (const double tolerance : {1e-2, 1e-4, 1e-6}) {
        INFO("tolerance ", tolerance);
        Data byDefault(m, numeric), explicitDefault(m, numeric), loose(m, numeric);
        double worstLoose = 0.0, worstDefault = 0.0, worstDifference = 0.0;
        for (int k = 1; k <= 10; ++k) {  // this four-bar assembles up to ≈ drawn + 1.4 rad
            const std::vector<double> x{drawn + 0.12 * k}, xd{2.0}, xdd{-1.0};
            const Outcome reference = solveKinematics(m, numeric, byDefault, x, xd, xdd);
            REQUIRE_MESSAGE(reference.ok(), describe(reference), " at step ", k);
            REQUIRE(solveKinematics(m, numeric, explicitDefault, x, xd, xdd, SolveOptions{}).ok());
            const Outcome outcome = solveKinematics(m, numeric, loose, x, xd, xdd, SolveOptions{tolerance});
            REQUIRE_MESSAGE(outcome.ok(), describe(outcome));
            for (std::size_t l = 0; l < m.links().size(); ++l) {
                // SolveOptions{} is the default rule, bit for bit.
                CHECK(explicitDefault.bodies[l].r == byDefault.bodies[l].r);
                CHECK(explicitDefault.bodies[l].phi == byDefault.bodies[l].phi);
                const Vec2 dr = loose.bodies[l].r - byDefault.bodies[l].r;
                worstDifference = std::max({worstDifference, dr.norm() / m.lengthScale(),
                                            std::abs(loose.bodies[l].phi - byDefault.bodies[l].phi)});
            }
            const double looseResidual = worstScaledResidual(m, numeric, loose, x);
            CHECK(looseResidual <= tolerance * scale);  // bounded by the option
            worstLoose = std::max(worstLoose, looseResidual);
            worstDefault = std::max(worstDefault, worstScaledResidual(m, numeric, byDefault, x));
        }
        CHECK(worstDefault <= 1e-13 * scale);
        CHECK(worstLoose > worstDefault);  // the loose solve really stopped earlier
        // Newton's error is of the order of its last residual (a regular configuration).
        CHECK(worstDifference <= 100.0 * tolerance);
    }

    // Closed-form groups are exact: the option changes nothing.
    Data exact(m, plan), withOption(m, plan);
    const std::vector<double> x{drawn + 1.0}, xd{2.0}, xdd{-1.0};
    REQUIRE(solveKinematics(m, plan, exact, x, xd, xdd).ok());
    REQUIRE(solveKinematics(m, plan, withOption, x, xd, xdd, SolveOptions{1e-2}).ok());
    for (std::size_t l = 0; l < m.links().size(); ++l) CHECK(withOption.bodies[l].r == exact.bodies[l].r);
}
