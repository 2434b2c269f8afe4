// Closed-form equilibrium of the driver units and class-II dyads (docs/numerics.md): the
// multipliers must satisfy J_kkᵀ λ = W with J_kk built from evaluateRow (the definitive
// check), agree with an LU solve, match hand calculations, give the global multipliers
// when chained through a four-bar, and report toggles and dead points.
//
// The random cases come from support/closed_form_cases.hpp (shared with test_closed_form.cpp).
#include <doctest/doctest.h>

#include <limits>

#include "support/closed_form_cases.hpp"

#include "dyad/dynamics/closed_form_reactions.hpp"

using namespace closed_form_test;

namespace {

struct MultiplierTally {
    int checked = 0;
    double worstEquilibrium = 0.0;  ///< max |J_kkᵀλ − W| / (|W| + |λ|·L)
    double worstVsLu = 0.0;         ///< max |λ − λ_LU| / (1 + |λ_LU|)
};

Eigen::VectorXd stack(const Group& g, const std::vector<Wrench>& wrenches)
{
    Eigen::VectorXd w(static_cast<Eigen::Index>(3 * g.links.size()));
    for (std::size_t k = 0; k < g.links.size(); ++k) {
        const Wrench& e = wrenches[g.links[k].index()];
        w.segment<3>(static_cast<Eigen::Index>(3 * k)) << e.force.x(), e.force.y(), e.moment;
    }
    return w;
}

Eigen::VectorXd groupPart(const Group& g, const Eigen::VectorXd& multipliers)
{
    Eigen::VectorXd out(static_cast<Eigen::Index>(g.rows.size()));
    for (std::size_t k = 0; k < g.rows.size(); ++k) out[static_cast<Eigen::Index>(k)] = multipliers[g.rows[k]];
    return out;
}

MultiplierTally runMultipliers(const Kind& kind, std::uint32_t seed, int trials)
{
    Rng rng{std::mt19937(seed)};
    MultiplierTally tally;
    for (int attempt = 0; attempt < 6 * trials && tally.checked < trials; ++attempt) {
        const Case cs = kind.factory(rng);
        const Mechanism& m = cs.mechanism;
        const Group& g = cs.group();
        const States drawn = drawnStates(m);
        if (cs.sine(m, drawn) < 0.2) continue;
        States q = drawn;
        std::vector<double> x = drawnCoordinates(m, cs.plan);
        perturb(cs, rng, q, x, rng.uniform(0.02, 0.3));
        if (!solveClosedFormPositions(m, cs.plan, g, q, x).ok() || cs.sine(m, q) < 0.2) continue;

        std::vector<Wrench> wrenches(m.links().size());
        for (LinkId l : g.links) wrenches[l.index()] = Wrench{10.0 * rng.point(), 10.0 * rng.uniform(-1.0, 1.0)};
        Eigen::VectorXd multipliers = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(cs.plan.rows.size()),
                                                                std::numeric_limits<double>::quiet_NaN());
        const Outcome outcome = solveClosedFormMultipliers(m, cs.plan, g, q, wrenches, multipliers);
        REQUIRE(outcome.ok());
        const Eigen::VectorXd lambda = groupPart(g, multipliers);
        REQUIRE(lambda.allFinite());  // every row of the group written

        const Eigen::MatrixXd J = groupJacobian(cs, q, x);
        const Eigen::VectorXd W = stack(g, wrenches);
        const double scale = W.lpNorm<Eigen::Infinity>() + lambda.lpNorm<Eigen::Infinity>() * m.lengthScale();
        const double equilibrium = (J.transpose() * lambda - W).lpNorm<Eigen::Infinity>() / scale;
        tally.worstEquilibrium = std::max(tally.worstEquilibrium, equilibrium);
        CHECK(equilibrium <= 1e-13);

        const Eigen::VectorXd reference = J.transpose().fullPivLu().solve(W);
        const double vsLu =
            (lambda - reference).lpNorm<Eigen::Infinity>() / (1.0 + reference.lpNorm<Eigen::Infinity>());
        tally.worstVsLu = std::max(tally.worstVsLu, vsLu);
        CHECK(vsLu <= 1e-10);
        ++tally.checked;
    }
    return tally;
}

Case handCase(const MechanismBuilder& builder, GroupKind kind, std::vector<std::string> links,
              std::vector<std::string> actuators = {})
{
    return makeCase(builder, kind, std::move(links), std::move(actuators), one, one);
}

double rowMultiplier(const Case& cs, const Eigen::VectorXd& multipliers, const std::string& joint, RowKind kind)
{
    for (std::uint32_t r = 0; r < cs.plan.rows.size(); ++r) {
        const Row& row = cs.plan.rows[r];
        if (row.joint && *row.joint == cs.mechanism.jointId(joint) && row.kind == kind) return multipliers[r];
    }
    FAIL("no such row");
    return 0.0;
}

double driverMultiplier(const Case& cs, const Eigen::VectorXd& multipliers)
{
    for (std::uint32_t r = 0; r < cs.plan.rows.size(); ++r)
        if (cs.plan.rows[r].actuator) return multipliers[r];
    FAIL("no driver row");
    return 0.0;
}

}  // namespace

TEST_CASE("closed-form multipliers satisfy J_kkᵀ λ = W for every kind on random geometries")
{
    std::uint32_t seed = 977;
    for (const Kind& kind : allKinds()) {
        CAPTURE(kind.name);
        const MultiplierTally t = runMultipliers(kind, seed++, 150);
        MESSAGE(kind.name << ": checked " << t.checked << " | worst |J_kkᵀλ − W|/(|W| + |λ|L) " << t.worstEquilibrium
                          << ", vs LU " << t.worstVsLu);
        CHECK(t.checked == 150);
    }
}

TEST_CASE("closed-form multipliers by hand: crank torque, slider force, RRR truss")
{
    SUBCASE("crank holding a tip load: the driver's λ is minus the motor torque")
    {
        const Case cs = handCase(MechanismBuilder("crank")
                                     .point("O", 0, 0)
                                     .point("E", 1, 0)
                                     .ground({"O"})
                                     .link("b", {"O", "E"})
                                     .revolute("O", "ground", "b")
                                     .angle("motor", "O"),
                                 GroupKind::crank, {"b"}, {"motor"});
        const States q = drawnStates(cs.mechanism);
        std::vector<Wrench> w(cs.mechanism.links().size());
        w[1] = Wrench{Vec2(0, -10), -10.0};  // 10 N down at E = (1, 0), about the origin O
        Eigen::VectorXd lambda = Eigen::VectorXd::Zero(3);
        REQUIRE(solveClosedFormMultipliers(cs.mechanism, cs.plan, cs.group(), q, w, lambda).ok());
        CHECK(driverMultiplier(cs, lambda) == doctest::Approx(-10.0));  // motor torque +10 N·m (CCW)
        CHECK(rowMultiplier(cs, lambda, "O", RowKind::pinX) == doctest::Approx(0.0));
        CHECK(rowMultiplier(cs, lambda, "O", RowKind::pinY) == doctest::Approx(10.0));  // ground pushes b up
    }
    SUBCASE("slider pushed along and across its guide")
    {
        const Case cs = handCase(MechanismBuilder("slider")
                                     .point("P", 0, 0)
                                     .point("E", 1, 0)
                                     .link("b", {"P", "E"})
                                     .prismatic("J", "ground", "b", "P", 1, 0)
                                     .slide("ram", "J"),
                                 GroupKind::slider, {"b"}, {"ram"});
        const States q = drawnStates(cs.mechanism);
        std::vector<Wrench> w(cs.mechanism.links().size());
        w[1] = Wrench{Vec2(5, -3), 2.0};
        Eigen::VectorXd lambda = Eigen::VectorXd::Zero(3);
        REQUIRE(solveClosedFormMultipliers(cs.mechanism, cs.plan, cs.group(), q, w, lambda).ok());
        CHECK(driverMultiplier(cs, lambda) == doctest::Approx(5.0));                       // the ram pulls with 5 N
        CHECK(rowMultiplier(cs, lambda, "J", RowKind::onLine) == doctest::Approx(-3.0));   // guide pushes up 3 N
        CHECK(rowMultiplier(cs, lambda, "J", RowKind::parallel) == doctest::Approx(2.0));  // couple −2 N·m on b
    }
    SUBCASE("symmetric RRR truss under a load at the apex")
    {
        // A(0,0)–B(1,1)–C(2,0), 2 N down at B on i: both bars in compression, √2 N each.
        const Case cs = handCase(MechanismBuilder("truss")
                                     .point("A", 0, 0)
                                     .point("B", 1, 1)
                                     .point("C", 2, 0)
                                     .ground({"A", "C"})
                                     .link("i", {"A", "B"})
                                     .link("j", {"B", "C"})
                                     .revolute("A", "ground", "i")
                                     .revolute("B", "i", "j")
                                     .revolute("C", "ground", "j"),
                                 GroupKind::RRR, {"i", "j"});
        const States q = drawnStates(cs.mechanism);
        std::vector<Wrench> w(cs.mechanism.links().size());
        w[cs.mechanism.linkId("i").index()] = Wrench{Vec2(0, -2), cross(Vec2(1, 1), Vec2(0, -2))};
        Eigen::VectorXd lambda = Eigen::VectorXd::Zero(6);
        REQUIRE(solveClosedFormMultipliers(cs.mechanism, cs.plan, cs.group(), q, w, lambda).ok());
        CHECK(rowMultiplier(cs, lambda, "A", RowKind::pinX) == doctest::Approx(1.0));  // ground on i
        CHECK(rowMultiplier(cs, lambda, "A", RowKind::pinY) == doctest::Approx(1.0));
        CHECK(rowMultiplier(cs, lambda, "B", RowKind::pinX) == doctest::Approx(1.0));  // i on j
        CHECK(rowMultiplier(cs, lambda, "B", RowKind::pinY) == doctest::Approx(-1.0));
        CHECK(rowMultiplier(cs, lambda, "C", RowKind::pinX) == doctest::Approx(-1.0));  // ground on j
        CHECK(rowMultiplier(cs, lambda, "C", RowKind::pinY) == doctest::Approx(1.0));
    }
}

TEST_CASE("closed-form multipliers chained through a four-bar equal the global multipliers")
{
    // Group recursion (docs/numerics.md): J_kkᵀλ_k = W_k − Σ_{l>k} J_lkᵀλ_l, here RRR then crank.
    const Mechanism m = MechanismBuilder("four-bar")
                            .point("O", 0, 0)
                            .point("P", 0.2, 0.3)
                            .point("Q", 0.9, 0.55)
                            .point("R", 1, 0)
                            .ground({"O", "R"})
                            .link("crank", {"O", "P"})
                            .link("coupler", {"P", "Q"})
                            .link("rocker", {"R", "Q"})
                            .revolute("O", "ground", "crank")
                            .revolute("P", "crank", "coupler")
                            .revolute("Q", "coupler", "rocker")
                            .revolute("R", "ground", "rocker")
                            .angle("motor", "O")
                            .build();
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
    dyad.branch = closedFormBranch(m, plan, dyad);

    States q = drawnStates(m);
    const std::vector<double> x{drawnCoordinate(m, plan.actuators[0]) + 0.7};
    REQUIRE(solveClosedFormPositions(m, plan, crank, q, x).ok());
    REQUIRE(solveClosedFormPositions(m, plan, dyad, q, x).ok());

    Rng rng{std::mt19937(5)};
    std::vector<Wrench> wrenches(m.links().size());
    for (std::size_t l = 1; l < wrenches.size(); ++l) wrenches[l] = Wrench{10.0 * rng.point(), rng.uniform(-5, 5)};

    // global: Φ_qᵀ λ = W over all 9 rows and 9 coordinates
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(9, 9);
    for (Eigen::Index r = 0; r < 9; ++r) {
        const Row& row = plan.rows[static_cast<std::size_t>(r)];
        const RowTerms t = evaluateRow(m, row, q, row.actuator ? x[0] : 0.0);
        for (int side = 0; side < 2; ++side) {
            const LinkId l = row.links[side];
            if (l == kGround) continue;
            const auto& d = side == 0 ? t.d0 : t.d1;
            for (int c = 0; c < 3; ++c) J(r, 3 * (l.index() - 1) + c) += d[c];
        }
    }
    Eigen::VectorXd W(9);
    for (std::size_t l = 1; l < 4; ++l)
        W.segment<3>(static_cast<Eigen::Index>(3 * (l - 1))) << wrenches[l].force.x(), wrenches[l].force.y(),
            wrenches[l].moment;
    const Eigen::VectorXd global = J.transpose().fullPivLu().solve(W);

    Eigen::VectorXd multipliers = Eigen::VectorXd::Zero(9);
    REQUIRE(solveClosedFormMultipliers(m, plan, dyad, q, wrenches, multipliers).ok());
    std::vector<Wrench> effective = wrenches;  // the crank's wrench minus the dyad's rows acting on it
    for (std::uint32_t r : dyad.rows)
        for (int c = 0; c < 3; ++c) {
            const double g = J(r, c) * multipliers[r];  // columns 0..2 are the crank's
            if (c < 2)
                effective[1].force[c] -= g;
            else
                effective[1].moment -= g;
        }
    REQUIRE(solveClosedFormMultipliers(m, plan, crank, q, effective, multipliers).ok());
    CHECK((multipliers - global).lpNorm<Eigen::Infinity>() <= 1e-10 * (1.0 + global.lpNorm<Eigen::Infinity>()));
}

TEST_CASE("closed-form multipliers: a toggle is singular, a driver's dead point is reported as such")
{
    const Case toggle = handCase(MechanismBuilder("toggle")
                                     .point("A", 0, 0)
                                     .point("B", 1, 0)
                                     .point("C", 3, 0)
                                     .ground({"A", "C"})
                                     .link("i", {"A", "B"})
                                     .link("j", {"B", "C"})
                                     .revolute("A", "ground", "i")
                                     .revolute("B", "i", "j")
                                     .revolute("C", "j", "ground"),
                                 GroupKind::RRR, {"i", "j"});
    std::vector<Wrench> w(toggle.mechanism.links().size(), Wrench{Vec2(1, 1), 1.0});
    Eigen::VectorXd lambda = Eigen::VectorXd::Constant(6, 3.0);
    const Outcome o = solveClosedFormMultipliers(toggle.mechanism, toggle.plan, toggle.group(),
                                                 drawnStates(toggle.mechanism), w, lambda);
    CHECK((o.status == StepStatus::singular));
    CHECK(o.stage == "reactions");
    CHECK(lambda.allFinite());

    // distance actuator whose line passes through the pivot
    const Case dead = handCase(MechanismBuilder("dead point")
                                   .point("O", 0, 0)
                                   .point("E", 1, 0)
                                   .point("F", 2, 0)
                                   .ground({"O", "F"})
                                   .link("b", {"O", "E"})
                                   .revolute("O", "ground", "b")
                                   .distance("cylinder", "F", "ground", "E", "b"),
                               GroupKind::unit, {"b"}, {"cylinder"});
    Eigen::VectorXd l3 = Eigen::VectorXd::Zero(3);
    const Outcome d = solveClosedFormMultipliers(dead.mechanism, dead.plan, dead.group(), drawnStates(dead.mechanism),
                                                 std::vector<Wrench>(2, Wrench{Vec2(0, -1), 0.5}), l3);
    CHECK((d.status == StepStatus::deadPoint));
    CHECK(l3.allFinite());
}
