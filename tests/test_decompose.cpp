// Decomposition into Assur groups (docs/theory.md): groups, order, classification,
// joints, error messages, a brute-force cross-check and joint-order independence.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <numeric>
#include <random>
#include <set>
#include <utility>

#include "dyad/assur/closed_form.hpp"
#include "dyad/assur/data.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/assur/plan.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;
namespace mech = dyad::test::mechanisms;

namespace {

std::vector<ActuatorId> ids(const Mechanism& m, const std::vector<std::string>& names)
{
    std::vector<ActuatorId> out;
    for (const auto& n : names) out.push_back(m.actuatorId(n));
    return out;
}

Plan planFor(const Mechanism& m, const std::vector<std::string>& actuators, Method method = Method::plan)
{
    return decompose(m, ids(m, actuators), method);
}

std::vector<std::string> labels(const Mechanism& m, const Plan& plan)
{
    std::vector<std::string> out;
    for (const Group& g : plan.groups) out.push_back(g.label(m));
    return out;
}

std::vector<std::string> jointNames(const Mechanism& m, const std::vector<JointId>& joints, bool sorted = false)
{
    std::vector<std::string> out;
    for (JointId j : joints) out.push_back(m.joint(j).name);
    if (sorted) std::sort(out.begin(), out.end());
    return out;
}

std::vector<std::string> actuatorNames(const Mechanism& m, const std::vector<ActuatorId>& actuators)
{
    std::vector<std::string> out;
    for (ActuatorId a : actuators) out.push_back(m.actuator(a).name);
    return out;
}

/// The message decompose() throws, checked to be the failure tryDecompose() returns.
std::string errorOf(const Mechanism& m, const std::vector<std::string>& actuators)
{
    const Decomposition tried = tryDecompose(m, ids(m, actuators));
    std::string thrown = "no error";
    try {
        (void)planFor(m, actuators);
    }
    catch (const ModelError& e) {
        thrown = e.what();
    }
    CHECK(tried.ok() == (thrown == "no error"));
    CHECK(tried.plan.has_value() != tried.failure.has_value());
    if (tried.failure) CHECK(std::string(tried.failure->what()) == thrown);
    return thrown;
}

/// The scaled Jacobian at the drawn configuration of `rows` with respect to the bodies in
/// `links` (other bodies held fixed), as decompose's rank check builds it.
Eigen::MatrixXd drawnJacobian(const Mechanism& m, const std::vector<Row>& rows, const std::vector<std::uint32_t>& which,
                              const std::vector<std::uint32_t>& links)
{
    std::vector<BodyState> bodies(m.links().size());
    for (std::uint32_t v = 0; v < bodies.size(); ++v) bodies[v].r = m.link(LinkId{v}).origin;
    std::vector<int> column(m.links().size(), -1);
    for (std::size_t k = 0; k < links.size(); ++k) column[links[k]] = static_cast<int>(3 * k);
    const double L = m.lengthScale();
    Eigen::MatrixXd J =
        Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(which.size()), static_cast<Eigen::Index>(3 * links.size()));
    for (std::size_t i = 0; i < which.size(); ++i) {
        const Row& row = rows[which[i]];
        const double x =
            row.actuator && m.actuator(*row.actuator).hasCoordinate() ? drawnCoordinate(m, *row.actuator) : 0.0;
        const RowTerms t = evaluateRow(m, row, bodies, x);
        const double s = row.angleType() ? L : 1.0;
        for (int end = 0; end < 2; ++end) {
            const int c = column[row.links[end].index()];
            if (c < 0) continue;
            const auto& d = end == 0 ? t.d0 : t.d1;
            const auto r = static_cast<Eigen::Index>(i);
            J(r, c) += s * d[0];
            J(r, c + 1) += s * d[1];
            J(r, c + 2) += s * d[2] / L;
        }
    }
    return J;
}

int rankOf(const Eigen::MatrixXd& J)
{
    if (J.size() == 0) return 0;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
    const auto& sv = svd.singularValues();
    int rank = 0;
    for (Eigen::Index k = 0; k < sv.size(); ++k)
        if (sv(k) > 1e-9 * sv(0)) ++rank;
    return rank;
}

/// Brute force (independent of the pebble game): repeatedly find the minimal subsets S of
/// the unknown bodies with exactly 3|S| rows among S ∪ known touching S, of full rank.
std::set<std::set<std::uint32_t>> bruteForceGroups(const Mechanism& m, const std::vector<Row>& rows)
{
    const auto n = static_cast<std::uint32_t>(m.links().size());
    REQUIRE(n - 1 <= 10);
    std::uint32_t known = 1;  // bit 0: ground
    const std::uint32_t all = (1u << n) - 1;
    std::set<std::set<std::uint32_t>> groups;
    while (known != all) {
        const std::uint32_t unknown = all & ~known;
        std::vector<std::uint32_t> subsets;
        for (std::uint32_t s = unknown; s; s = (s - 1) & unknown) subsets.push_back(s);
        std::sort(subsets.begin(), subsets.end(),
                  [](std::uint32_t a, std::uint32_t b) { return std::popcount(a) < std::popcount(b); });
        std::vector<std::uint32_t> found;
        for (std::uint32_t s : subsets) {
            if (std::any_of(found.begin(), found.end(), [&](std::uint32_t f) { return (f & s) == f; })) continue;
            std::vector<std::uint32_t> touching;
            for (std::uint32_t r = 0; r < rows.size(); ++r) {
                const std::uint32_t a = 1u << rows[r].links[0].index(), b = 1u << rows[r].links[1].index();
                if (((a | b) & ~(s | known)) == 0 && ((a | b) & s) != 0) touching.push_back(r);
            }
            const auto size = static_cast<std::size_t>(3 * std::popcount(s));
            if (touching.size() != size) continue;
            std::vector<std::uint32_t> links;
            for (std::uint32_t v = 0; v < n; ++v)
                if (s & (1u << v)) links.push_back(v);
            if (rankOf(drawnJacobian(m, rows, touching, links)) != static_cast<int>(size)) continue;
            found.push_back(s);
        }
        REQUIRE_MESSAGE(!found.empty(), "brute force found no rigid subset");
        for (std::uint32_t s : found) {
            known |= s;
            std::set<std::uint32_t> g;
            for (std::uint32_t v = 0; v < n; ++v)
                if (s & (1u << v)) g.insert(v);
            groups.insert(g);
        }
    }
    return groups;
}

void checkInvariants(const Mechanism& m, const Plan& plan)
{
    std::vector<int> seenRow(plan.rows.size(), 0);
    std::size_t bodies = 0;
    for (std::size_t k = 0; k < plan.groups.size(); ++k) {
        const Group& g = plan.groups[k];
        CHECK(g.rows.size() == 3 * g.links.size());
        bodies += g.links.size();
        for (LinkId l : g.links) CHECK(plan.groupOfLink[l.index()] == static_cast<int>(k));
        std::set<std::uint32_t> uses;
        for (std::uint32_t r : g.rows) {
            ++seenRow[r];
            for (LinkId l : plan.rows[r].links) {
                CHECK(plan.groupOfLink[l.index()] <= static_cast<int>(k));  // only earlier groups or itself
                if (l != kGround && plan.groupOfLink[l.index()] != static_cast<int>(k))
                    uses.insert(static_cast<std::uint32_t>(plan.groupOfLink[l.index()]));
            }
        }
        CHECK(std::vector<std::uint32_t>(uses.begin(), uses.end()) == g.dependsOn);
    }
    CHECK(bodies == m.movingLinkCount());
    CHECK(plan.groupOfLink[0] == -1);
    for (int count : seenRow) CHECK(count == 1);
}

}  // namespace

TEST_CASE("four-bar: groups for a crank motor, a cylinder ram and a passive cylinder")
{
    const Mechanism m = mech::fourBar().build();
    SUBCASE("motor at O: crank then RRR")
    {
        const Plan plan = planFor(m, {"motor"});
        CHECK(labels(m, plan) == std::vector<std::string>{"crank{crank}", "RRR{coupler, rocker}"});
        const Group& crank = plan.groups[0];
        CHECK(crank.assurClass == 1);
        CHECK(jointNames(m, crank.externalJoints) == std::vector<std::string>{"O"});
        CHECK(crank.internalJoints.empty());
        CHECK(actuatorNames(m, crank.drivers) == std::vector<std::string>{"motor"});
        CHECK(crank.dependsOn.empty());
        const Group& dyad = plan.groups[1];
        CHECK(dyad.assurClass == 2);
        CHECK(jointNames(m, dyad.externalJoints) == std::vector<std::string>{"P", "R"});  // on coupler, on rocker
        CHECK(jointNames(m, dyad.internalJoints) == std::vector<std::string>{"Q"});
        CHECK(dyad.drivers.empty());
        CHECK(dyad.dependsOn == std::vector<std::uint32_t>{0});
        CHECK(plan.groupOfLink == std::vector<int>{-1, 0, 1, 1});
        CHECK(plan.rows.size() == 9);
        checkInvariants(m, plan);
    }
    SUBCASE("cylinder on the crank: a one-body revoluteDistance, then RRR")
    {
        const Plan plan = planFor(m, {"cylinder"});
        CHECK(labels(m, plan) == std::vector<std::string>{"revoluteDistance{crank}", "RRR{coupler, rocker}"});
        CHECK(plan.groups[0].assurClass == 1);
        CHECK((plan.groups[0].solver == SolverKind::closedForm));
        CHECK(actuatorNames(m, plan.groups[0].drivers) == std::vector<std::string>{"cylinder"});
    }
    SUBCASE("torque on the crank: a unit (no closed-form pattern)")
    {
        const Plan plan = planFor(m, {"shaft"});
        CHECK(labels(m, plan) == std::vector<std::string>{"unit{crank}", "RRR{coupler, rocker}"});
        CHECK(plan.groups[0].assurClass == 1);
        CHECK((plan.groups[0].solver == SolverKind::numeric));
    }
    SUBCASE("actuators on the coupler: one group")
    {
        for (const std::string a : {"tilt", "hand", "relative", "push"}) {
            CAPTURE(a);
            const Plan plan = planFor(m, {a});
            CHECK(labels(m, plan) == std::vector<std::string>{"generic{crank, coupler, rocker}"});
            CHECK(plan.groups[0].assurClass == 0);
            CHECK(jointNames(m, plan.groups[0].internalJoints) == std::vector<std::string>{"P", "Q"});
            CHECK(jointNames(m, plan.groups[0].externalJoints) == std::vector<std::string>{"O", "R"});
            CHECK(actuatorNames(m, plan.groups[0].drivers) == std::vector<std::string>{a});
        }
    }
}

TEST_CASE("four-bar with a two-body cylinder: the driven cylinder joins the crank")
{
    const Mechanism m = mech::fourBarTwoBodyCylinder().build();
    CHECK(labels(m, planFor(m, {"ram"})) ==
          std::vector<std::string>{"generic{crank, barrel, rod}", "RRR{coupler, rocker}"});
    // A passive cylinder (barrel and rod, not driven) is an RPR dyad.
    const Plan motor = planFor(m, {"motor"});
    CHECK(labels(m, motor) == std::vector<std::string>{"crank{crank}", "RRR{coupler, rocker}", "RPR{barrel, rod}"});
    CHECK(jointNames(m, motor.groups[2].externalJoints) == std::vector<std::string>{"A", "K"});
    CHECK(jointNames(m, motor.groups[2].internalJoints) == std::vector<std::string>{"cyl"});
}

TEST_CASE("slider-crank: crank drive and piston drive")
{
    const Mechanism m = mech::sliderCrank().build();
    const Plan motor = planFor(m, {"motor"});
    CHECK(labels(m, motor) == std::vector<std::string>{"crank{crank}", "RRP{rod, slider}"});
    CHECK(jointNames(m, motor.groups[1].externalJoints) == std::vector<std::string>{"A", "guide"});
    CHECK(jointNames(m, motor.groups[1].internalJoints) == std::vector<std::string>{"B"});
    const Plan piston = planFor(m, {"piston"});
    CHECK(labels(m, piston) == std::vector<std::string>{"slider{slider}", "RRR{crank, rod}"});
    CHECK(jointNames(m, piston.groups[0].externalJoints) == std::vector<std::string>{"guide"});
    CHECK(jointNames(m, piston.groups[1].externalJoints) == std::vector<std::string>{"O", "B"});
    CHECK(jointNames(m, piston.groups[1].internalJoints) == std::vector<std::string>{"A"});
}

TEST_CASE("Stephenson III: coupler angle, link-5 angle, crank, linear actuators on link 6")
{
    const Mechanism m = mech::stephensonIII().build();
    CHECK(labels(m, planFor(m, {"motor"})) ==
          std::vector<std::string>{"crank{crank}", "RRR{coupler, rocker}", "RRR{link5, link6}"});
    const Plan tilt3 = planFor(m, {"tilt3"});
    CHECK(labels(m, tilt3) == std::vector<std::string>{"generic{crank, coupler, rocker}", "RRR{link5, link6}"});
    CHECK(jointNames(m, tilt3.groups[1].externalJoints) == std::vector<std::string>{"C", "O6"});
    CHECK(labels(m, planFor(m, {"tilt5"})) ==
          std::vector<std::string>{"generic{crank, coupler, rocker, link5, link6}"});
    for (const auto& [a, unit] : {std::pair{"ram", "revoluteDistance{link6}"}, std::pair{"thrust", "unit{link6}"}}) {
        CAPTURE(a);
        const Plan plan = planFor(m, {a});
        CHECK(labels(m, plan) == std::vector<std::string>{unit, "triad{coupler, crank, rocker, link5}"});
        const Group& triad = plan.groups[1];
        CHECK(triad.assurClass == 3);
        CHECK(jointNames(m, triad.internalJoints) == std::vector<std::string>{"A", "B", "C"});
        CHECK(jointNames(m, triad.externalJoints) == std::vector<std::string>{"O2", "O4", "D"});
        CHECK(triad.dependsOn == std::vector<std::uint32_t>{0});
    }
}

TEST_CASE("ping-pong table, Watt II, a crank with three dyads in a tree")
{
    const Mechanism table = mech::pingPongTable().build();
    for (const std::string a : {"tilt", "hand"})
        CHECK(labels(table, planFor(table, {a})) ==
              std::vector<std::string>{"generic{bar, wing}", "RRR{legST, legTO}"});

    const Mechanism watt = mech::wattII().build();
    CHECK(labels(watt, planFor(watt, {"motor"})) ==
          std::vector<std::string>{"crank{crank}", "RRR{coupler3, rocker4}", "RRR{coupler5, rocker6}"});
    CHECK(labels(watt, planFor(watt, {"motor6"})) ==
          std::vector<std::string>{"crank{rocker6}", "RRR{rocker4, coupler5}", "RRR{crank, coupler3}"});

    const Mechanism tree = mech::crankTree().build();
    const Plan motor = planFor(tree, {"motor"});
    CHECK(labels(tree, motor) ==
          std::vector<std::string>{"crank{crank}", "RRR{l1a, l1b}", "RRR{l2a, l2b}", "RRR{l3a, l3b}"});
    CHECK(motor.groups[1].dependsOn == std::vector<std::uint32_t>{0});
    CHECK(motor.groups[2].dependsOn == std::vector<std::uint32_t>{1});
    CHECK(motor.groups[3].dependsOn == std::vector<std::uint32_t>{0});
    const Plan motor2 = planFor(tree, {"motor2"});
    CHECK(labels(tree, motor2) ==
          std::vector<std::string>{"crank{l2b}", "RRR{l1b, l2a}", "RRR{crank, l1a}", "RRR{l3a, l3b}"});
    CHECK(motor2.groups[2].dependsOn == std::vector<std::uint32_t>{1});
    CHECK(motor2.groups[3].dependsOn == std::vector<std::uint32_t>{2});
}

TEST_CASE("quick-return with a slot, triad, five-bar, folding shelf, RPR, RPP, PRP")
{
    const Mechanism qr = mech::quickReturn().build();
    const Plan motor = planFor(qr, {"motor"});
    CHECK(labels(qr, motor) == std::vector<std::string>{"crank{crank}", "revoluteSlot{lever}", "RRP{rod, ram}"});
    CHECK(jointNames(qr, motor.groups[1].externalJoints) == std::vector<std::string>{"O4", "slot"});
    CHECK(labels(qr, planFor(qr, {"leverMotor"})) ==
          std::vector<std::string>{"crank{lever}", "revoluteSlot{crank}", "RRP{rod, ram}"});

    const Mechanism triad = mech::triadMechanism().build();
    const Plan t = planFor(triad, {"motor"});
    CHECK(labels(triad, t) == std::vector<std::string>{"crank{crank}", "triad{ternary, l1, l2, l3}"});
    CHECK(jointNames(triad, t.groups[1].internalJoints) == std::vector<std::string>{"B1", "B2", "B3"});
    CHECK(jointNames(triad, t.groups[1].externalJoints) == std::vector<std::string>{"A1", "A2", "A3"});
    CHECK(labels(triad, planFor(triad, {"tilt"})) ==
          std::vector<std::string>{"generic{ternary, l1, l2}", "RRR{crank, l3}"});

    const Mechanism five = mech::fiveBar().build();
    const Plan both = planFor(five, {"m1", "m4"});
    CHECK(labels(five, both) == std::vector<std::string>{"crank{crank1}", "crank{crank4}", "RRR{link2, link3}"});
    CHECK(both.groups[2].dependsOn == std::vector<std::uint32_t>{0, 1});
    CHECK(actuatorNames(five, both.actuators) == std::vector<std::string>{"m1", "m4"});

    const Mechanism shelf = mech::foldingShelf().build();
    CHECK(labels(shelf, planFor(shelf, {"aliasMotor"})) ==
          std::vector<std::string>{"crank{aOQ}", "RRR{aOR, aShelf}", "generic{OQ, OR, shelf}"});
    CHECK(labels(shelf, planFor(shelf, {"motor"})) ==
          std::vector<std::string>{"crank{OQ}", "RRR{OR, shelf}", "generic{aOQ, aOR, aShelf}"});
    CHECK(labels(shelf, planFor(shelf, {"hand"})) ==
          std::vector<std::string>{"generic{OQ, OR, shelf}", "generic{aOQ, aOR, aShelf}"});

    const Mechanism inverted = mech::invertedSliderCrank().build();
    const Plan rpr = planFor(inverted, {"motor"});
    CHECK(labels(inverted, rpr) == std::vector<std::string>{"crank{crank}", "RPR{block, arm}"});
    CHECK(jointNames(inverted, rpr.groups[1].externalJoints) == std::vector<std::string>{"A", "O4"});
    CHECK(jointNames(inverted, rpr.groups[1].internalJoints) == std::vector<std::string>{"slide"});
    CHECK(labels(inverted, planFor(inverted, {"armMotor"})) ==
          std::vector<std::string>{"crank{arm}", "RRP{crank, block}"});

    const Mechanism yoke = mech::scotchYoke().build();
    const Plan rpp = planFor(yoke, {"motor"});
    CHECK(labels(yoke, rpp) == std::vector<std::string>{"crank{crank}", "RPP{block, yoke}"});
    CHECK(jointNames(yoke, rpp.groups[1].externalJoints) == std::vector<std::string>{"A", "horizontal"});
    CHECK(jointNames(yoke, rpp.groups[1].internalJoints) == std::vector<std::string>{"vertical"});
    CHECK(labels(yoke, planFor(yoke, {"push"})) == std::vector<std::string>{"slider{yoke}", "RRP{crank, block}"});

    const Mechanism prp = mech::prpOnCrank().build();
    const Plan p = planFor(prp, {"motor"});
    CHECK(labels(prp, p) == std::vector<std::string>{"crank{crank}", "PRP{slider1, slider2}"});
    CHECK(jointNames(prp, p.groups[1].externalJoints) == std::vector<std::string>{"onCrank", "onGround"});
}

TEST_CASE("structural errors name the elements, with exact messages")
{
    SUBCASE("a second driver on a one-DOF four-bar is redundant")
    {
        const Mechanism m = mech::fourBar().build();
        CHECK(errorOf(m, {"motor", "cylinder"}) ==
              "<model>: actuators.cylinder: redundant constraint: by the constraint count, links 'ground' and "
              "'crank' are already rigid relative to each other through joint 'O', actuator 'motor' (the mechanism "
              "is over-constrained by 1)");
        CHECK(errorOf(m, {"motor", "cylinder", "tilt"}) ==
              "<model>: actuators.cylinder: redundant constraint: by the constraint count, links 'ground' and "
              "'crank' are already rigid relative to each other through joint 'O', actuator 'motor' (the mechanism "
              "is over-constrained by 2)");
    }
    SUBCASE("a doubly pinned crank: the joint is named, with the file location")
    {
        MechanismSpec spec = mech::fourBar().point("O2", 0.1, 0.15).spec();
        spec.links[1].points.push_back(PointId{static_cast<std::uint32_t>(spec.points.size() - 1)});
        spec.links[0].points.push_back(PointId{static_cast<std::uint32_t>(spec.points.size() - 1)});
        Joint pin = spec.joints[0];
        pin.name = "O2";
        pin.at = PointId{static_cast<std::uint32_t>(spec.points.size() - 1)};
        pin.where = SourceLocation{"m.yaml", 14, 3};
        spec.joints.push_back(pin);
        const Mechanism m(spec);
        CHECK(errorOf(m, {"motor"}) ==
              "m.yaml:14:3: joints.O2: redundant constraint: joint 'O2' closes a loop through joint 'O', which "
              "already holds links 'ground' and 'crank' rigid relative to each other by the constraint count (the "
              "mechanism is over-constrained by 2)");
    }
    SUBCASE("parallelogram with an extra bar: by the count with a motor, by the rank without")
    {
        const Mechanism m = mech::parallelogramExtraBar().build();
        // The joints alone close the loop: the error is at its last joint, not at the motor.
        CHECK(errorOf(m, {"motor"}) ==
              "<model>: joints.E1: redundant constraint: joint 'E1' closes a loop of joint 'O', joint 'P', joint "
              "'Q', joint 'R', joint 'E0', joint 'E1' that holds links crank, coupler, rocker, extra rigid by the "
              "constraint count, so actuator 'motor' has nothing to drive there (the mechanism is over-constrained "
              "by 1; if the loop moves, its geometry is special, e.g. parallel bars: remove a joint of the loop or "
              "make one a slot)");
        CHECK(errorOf(m, {}) ==
              "<model>: links.crank: the group of links crank, coupler, rocker, extra (with joint 'O', joint 'P', "
              "joint 'Q', joint 'R', joint 'E0', joint 'E1') is singular at the drawn configuration: its 12 "
              "constraint rows have rank 11 (special geometry: a redundant constraint, e.g. a parallelogram with "
              "an extra bar, or a toggle position)");
    }
    SUBCASE("under-driven: the missing drivers and the loose links")
    {
        const Mechanism four = mech::fourBar().build();
        CHECK(errorOf(four, {}) ==
              "<model>: actuators: 1 driver missing: the mechanism has 1 DOF but 0 actuators lock coordinates "
              "(links not positioned: crank, coupler, rocker)");
        const Mechanism five = mech::fiveBar().build();
        CHECK(errorOf(five, {"m1"}) ==
              "<model>: actuators: 1 driver missing: the mechanism has 2 DOF but 1 actuator locks a coordinate "
              "(links not positioned: link2, link3, crank4)");
        CHECK(errorOf(five, {}) ==
              "<model>: actuators: 2 drivers missing: the mechanism has 2 DOF but 0 actuators lock coordinates "
              "(links not positioned: crank1, link2, link3, crank4)");
        MechanismSpec spec = mech::crankTree().spec();
        REQUIRE(spec.joints.back().name == "G3");
        spec.joints.pop_back();  // dyad 3 hangs loose from the crank
        const Mechanism loose(spec);
        CHECK(errorOf(loose, {"motor"}) ==
              "<model>: actuators: 2 drivers missing: the mechanism has 3 DOF but 1 actuator locks a coordinate "
              "(links not positioned: l3a, l3b)");
    }
    SUBCASE("PPP: the angle rows close a loop")
    {
        const Mechanism m = mech::ppp().build();
        CHECK(errorOf(m, {}) ==
              "<model>: joints.p3: redundant rotation constraint: with joint 'p1', joint 'p2' it closes a loop of "
              "angle constraints through links ground, slider1, slider2, which fixes a relative rotation twice and "
              "leaves a motion free (e.g. three prismatic joints in a loop, PPP)");
    }
    SUBCASE("a torque actuator on a slider already kept parallel")
    {
        const Mechanism m = mech::sliderCrank().torque("hold", "slider").build();
        CHECK(errorOf(m, {"hold"}) ==
              "<model>: actuators.hold: redundant rotation constraint: with joint 'guide' it closes a loop of angle "
              "constraints through links ground, slider, which fixes a relative rotation twice and leaves a motion "
              "free (e.g. three prismatic joints in a loop, PPP)");
    }
    SUBCASE("an unknown actuator id is API misuse")
    {
        const Mechanism m = mech::fourBar().build();
        const std::vector<ActuatorId> bad{ActuatorId{99}};
        CHECK_THROWS_AS((void)decompose(m, bad), std::invalid_argument);
    }
}

TEST_CASE("methods: numeric and global")
{
    const Mechanism m = mech::stephensonIII().build();
    const std::vector<ActuatorId> motor{m.actuatorId("motor")};
    const Plan numeric = decompose(m, motor, Method::numeric);
    CHECK((numeric.method == Method::numeric));
    CHECK(labels(m, numeric) == labels(m, decompose(m, motor)));
    for (const Group& g : numeric.groups) CHECK((g.solver == SolverKind::numeric));

    const Plan plan = decompose(m, motor, Method::plan);
    for (const Group& g : plan.groups) CHECK((g.solver == SolverKind::closedForm) == hasClosedForm(m, plan, g));

    const Plan global = decompose(m, motor, Method::global);
    REQUIRE(global.groups.size() == 1);
    const Group& all = global.groups[0];
    CHECK(all.label(m) == "generic{crank, coupler, rocker, link5, link6}");
    CHECK(all.rows.size() == global.rows.size());
    CHECK(all.rows.size() == 15);
    CHECK(jointNames(m, all.externalJoints) == std::vector<std::string>{"O2", "O4", "O6"});
    CHECK(jointNames(m, all.internalJoints) == std::vector<std::string>{"A", "B", "C", "D"});
    CHECK(actuatorNames(m, all.drivers) == std::vector<std::string>{"motor"});
    CHECK((all.solver == SolverKind::numeric));
    CHECK(all.dependsOn.empty());
    CHECK(global.groupOfLink == std::vector<int>{-1, 0, 0, 0, 0, 0});
    // The structural checks still run first.
    const Mechanism four = mech::fourBar().build();
    CHECK_THROWS_AS((void)decompose(four, std::vector<ActuatorId>{}, Method::global), ModelError);
}

TEST_CASE("the pebble-game groups equal the brute-force minimal rigid subsets on every test mechanism")
{
    for (const auto& c : mech::cases()) {
        CAPTURE(c.name);
        const Mechanism m = c.make().build();
        const Plan plan = planFor(m, c.actuators);
        checkInvariants(m, plan);
        std::set<std::set<std::uint32_t>> groups;
        for (const Group& g : plan.groups) {
            std::set<std::uint32_t> s;
            for (LinkId l : g.links) s.insert(l.index());
            groups.insert(s);
        }
        CHECK(groups == bruteForceGroups(m, plan.rows));
    }
}

TEST_CASE("the decomposition does not depend on the order of the joints in the file")
{
    std::mt19937 random(20240611);
    for (const auto& c : mech::cases()) {
        CAPTURE(c.name);
        const MechanismSpec spec = c.make().spec();
        const Mechanism reference(spec);
        const Plan expected = planFor(reference, c.actuators);
        for (int trial = 0; trial < 6; ++trial) {
            std::vector<std::uint32_t> order(spec.joints.size());
            std::iota(order.begin(), order.end(), 0u);
            std::shuffle(order.begin(), order.end(), random);
            const Mechanism m(mech::permuteJoints(spec, order));
            const Plan plan = planFor(m, c.actuators);
            REQUIRE(plan.groups.size() == expected.groups.size());
            CHECK(labels(m, plan) == labels(reference, expected));
            for (std::size_t k = 0; k < plan.groups.size(); ++k) {
                const Group& g = plan.groups[k];
                const Group& e = expected.groups[k];
                CHECK(g.dependsOn == e.dependsOn);
                CHECK(actuatorNames(m, g.drivers) == actuatorNames(reference, e.drivers));
                CHECK(jointNames(m, g.internalJoints, true) == jointNames(reference, e.internalJoints, true));
                CHECK(jointNames(m, g.externalJoints, true) == jointNames(reference, e.externalJoints, true));
                // The closed-form contract fixes the order of dyads and triads (not of other groups).
                if (g.kind != GroupKind::generic && (g.assurClass == 2 || g.assurClass == 3)) {
                    CHECK(jointNames(m, g.internalJoints) == jointNames(reference, e.internalJoints));
                    CHECK(jointNames(m, g.externalJoints) == jointNames(reference, e.externalJoints));
                }
                CHECK(g.rows.size() == e.rows.size());
            }
        }
    }
}

TEST_CASE("a long chain of dyads decomposes into one group per dyad")
{
    // Crank + N RRR dyads, each hanging from the previous one and ground (a chain of four-bars).
    constexpr int kDyads = 300;
    test::MechanismBuilder b("chain");
    b.point("O", 0, 0).point("A0", 0.1, 0.3).ground({"O"});
    b.link("crank", {"O", "A0"}).revolute("O", "ground", "crank");
    for (int k = 0; k < kDyads; ++k) {
        const double x = k;
        const std::string a = "A" + std::to_string(k), bb = "B" + std::to_string(k), g = "G" + std::to_string(k);
        const std::string next = "A" + std::to_string(k + 1);
        b.point(bb, x + 0.6, 0.5).point(g, x + 1.0, 0.0).point(next, x + 1.1, 0.3);
        b.ground({g});
        b.link("u" + std::to_string(k), {a, bb}).link("w" + std::to_string(k), {g, bb, next});
        b.revolute(a, k == 0 ? "crank" : "w" + std::to_string(k - 1), "u" + std::to_string(k));
        b.revolute(bb, "u" + std::to_string(k), "w" + std::to_string(k)).revolute(g, "ground", "w" + std::to_string(k));
    }
    b.angle("motor", "O");
    const Mechanism m = b.build();
    const Plan plan = planFor(m, {"motor"});
    REQUIRE(plan.groups.size() == kDyads + 1);
    CHECK(plan.groups[0].label(m) == "crank{crank}");
    for (int k = 0; k < kDyads; ++k) {
        const Group& g = plan.groups[static_cast<std::size_t>(k + 1)];
        CHECK((g.kind == GroupKind::RRR));
        CHECK(g.dependsOn == std::vector<std::uint32_t>{static_cast<std::uint32_t>(k)});
    }
}

namespace {

/// A single loop ground–b1–…–bn–ground of revolutes with the orientations of b2…b(n−1)
/// driven: one group of n bodies. `parallelEnds` makes bn parallel to b1 (singular).
Mechanism drivenLoop(int n, bool parallelEnds)
{
    test::MechanismBuilder b("loop");
    std::vector<Vec2> p(static_cast<std::size_t>(n + 1));
    for (int k = 0; k <= n; ++k) {
        const double angle = -std::numbers::pi / 4 + 1.5 * std::numbers::pi * k / n;
        const double radius = 1.0 + 0.05 * std::sin(3.0 * k);
        p[static_cast<std::size_t>(k)] = radius * Vec2(std::cos(angle), std::sin(angle));
    }
    if (parallelEnds) p[static_cast<std::size_t>(n - 1)] = p[static_cast<std::size_t>(n)] - 0.7 * (p[1] - p[0]);
    for (int k = 0; k <= n; ++k)
        b.point("P" + std::to_string(k), p[static_cast<std::size_t>(k)].x(), p[static_cast<std::size_t>(k)].y());
    b.ground({"P0", "P" + std::to_string(n)});
    for (int k = 1; k <= n; ++k)
        b.link("b" + std::to_string(k), {"P" + std::to_string(k - 1), "P" + std::to_string(k)});
    b.revolute("P0", "ground", "b1");
    for (int k = 1; k < n; ++k)
        b.revolute("P" + std::to_string(k), "b" + std::to_string(k), "b" + std::to_string(k + 1));
    b.revolute("P" + std::to_string(n), "b" + std::to_string(n), "ground");
    for (int k = 2; k < n; ++k) b.orientation("t" + std::to_string(k), "b" + std::to_string(k));
    return b.build();
}

}  // namespace

TEST_CASE("a large group: one loop of 60 bodies, rank-checked by the sparse QR")
{
    const Mechanism loop = drivenLoop(60, false);
    std::vector<ActuatorId> all;
    for (std::uint32_t a = 0; a < loop.actuators().size(); ++a) all.push_back(ActuatorId{a});
    const Plan plan = decompose(loop, all);
    REQUIRE(plan.groups.size() == 1);
    CHECK(plan.groups[0].links.size() == 60);
    CHECK(plan.groups[0].drivers.size() == 58);
    CHECK((plan.groups[0].kind == GroupKind::generic));

    const Mechanism singular = drivenLoop(60, true);
    try {
        (void)decompose(singular, all);
        FAIL("expected a singular group");
    }
    catch (const ModelError& e) {
        const std::string what = e.what();
        CHECK(what.find("<model>: links.b1: the group of links b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12 and "
                        "48 more (with joint 'P0', joint 'P1', ") == 0);
        CHECK(what.find("and 107 more) is singular at the drawn configuration: its 180 constraint rows have rank "
                        "179 (special geometry") != std::string::npos);
    }
    // The same loop, small enough for the dense SVD, agrees.
    const Mechanism small = drivenLoop(12, true);
    std::vector<ActuatorId> smallAll;
    for (std::uint32_t a = 0; a < small.actuators().size(); ++a) smallAll.push_back(ActuatorId{a});
    CHECK_THROWS_WITH_AS((void)decompose(small, smallAll), doctest::Contains("its 36 constraint rows have rank 35"),
                         ModelError);
    CHECK(decompose(drivenLoop(12, false), smallAll).groups.size() == 1);
}

TEST_CASE("tryDecompose returns the plan of decompose(), or its ModelError as a value")
{
    const Mechanism m = mech::stephensonIII().build();
    const std::vector<ActuatorId> motor{m.actuatorId("motor")};
    for (Method method : {Method::plan, Method::numeric, Method::global}) {
        const Decomposition tried = tryDecompose(m, motor, method);
        REQUIRE(tried.ok());
        CHECK_FALSE(tried.failure.has_value());
        const Plan thrown = decompose(m, motor, method);
        CHECK(labels(m, *tried.plan) == labels(m, thrown));
        CHECK(tried.plan->rows.size() == thrown.rows.size());
        CHECK(tried.plan->groupOfLink == thrown.groupOfLink);
        CHECK(tried.plan->closedForms.size() == thrown.closedForms.size());
    }
    // Missing drivers: a value, for every method (the structural checks run first).
    const Mechanism four = mech::fourBar().build();
    for (Method method : {Method::plan, Method::global}) {
        const Decomposition none = tryDecompose(four, std::vector<ActuatorId>{}, method);
        CHECK_FALSE(none.ok());
        REQUIRE(none.failure.has_value());
        CHECK(std::string(none.failure->what()).find("1 driver missing") != std::string::npos);
    }
    // A group singular at the drawn configuration (the rank check after the game).
    const Mechanism singular = drivenLoop(12, true);
    std::vector<ActuatorId> all;
    for (std::uint32_t a = 0; a < singular.actuators().size(); ++a) all.push_back(ActuatorId{a});
    const Decomposition rank = tryDecompose(singular, all);
    REQUIRE(rank.failure.has_value());
    CHECK(std::string(rank.failure->what()).find("its 36 constraint rows have rank 35") != std::string::npos);
    CHECK(rank.failure->element() == "links.b1");
    // Misuse still throws.
    const std::vector<ActuatorId> bad{ActuatorId{99}};
    CHECK_THROWS_AS((void)tryDecompose(four, bad), std::invalid_argument);
}

TEST_CASE("groups are named by Assur class: class-III triad, class-IV group, a driven group has no class")
{
    // A crank drives a closed four-link contour a–b–c–d (a on the crank's tip, c pinned to
    // ground): 4 links, 4 internal and 2 external revolutes, the contour of 4 pairs: class IV.
    dyad::test::MechanismBuilder b("class IV");
    b.point("O", 0, 0).point("A", 0.2, 0).point("G", 1.2, 0);
    b.point("P", 0.5, 0.3).point("Q", 0.9, 0.3).point("R", 0.95, -0.25).point("S", 0.45, -0.35);
    b.ground({"O", "G"});
    b.link("crank", {"O", "A"}, 1.0);
    b.link("a", {"A", "P", "S"}, 1.0)
        .link("b", {"P", "Q"}, 1.0)
        .link("c", {"Q", "G", "R"}, 1.0)
        .link("d", {"R", "S"}, 1.0);
    b.revolute("O", "ground", "crank").revolute("A", "crank", "a").revolute("P", "a", "b").revolute("Q", "b", "c");
    b.revolute("R", "c", "d").revolute("S", "d", "a").revolute("G", "ground", "c");
    b.angle("motor", "O");
    b.drive("motor", 0.0, 0.2, 3);
    const Mechanism m = b.build();
    const Plan plan = planFor(m, {"motor"});
    REQUIRE(plan.groups.size() == 2);
    CHECK((plan.groups[1].kind == GroupKind::generic));
    CHECK(plan.groups[1].assurClass == 4);
    CHECK(groupName(plan.groups[1]) == "class-IV group");
    CHECK(groupName(plan.groups[0]) == "crank");

    // The triad of Stephenson III, a dyad, a group holding its driver (class 0), the global group.
    const Mechanism s = mech::stephensonIII().build();
    CHECK(groupName(planFor(s, {"ram"}).groups[1]) == "class-III triad");
    CHECK(groupName(planFor(s, {"motor"}).groups[1]) == "RRR dyad");
    const Plan tilt = planFor(s, {"tilt3"});
    CHECK(tilt.groups[0].assurClass == 0);
    CHECK(groupName(tilt.groups[0]) == "driven group");
    CHECK(groupName(planFor(s, {"motor"}, Method::global).groups[0]) == "driven group");
    // A triad solved by the numeric method keeps its kind and class.
    CHECK(groupName(planFor(s, {"ram"}, Method::numeric).groups[1]) == "class-III triad");
}

TEST_CASE("groupLabel: the class name for triads and higher groups, the kind for dyads and units")
{
    const Mechanism s = mech::stephensonIII().build();
    const Plan ram = planFor(s, {"ram"});
    CHECK(groupLabel(s, ram.groups[0]) == "revoluteDistance{link6}");
    CHECK(groupLabel(s, planFor(s, {"thrust"}).groups[0]) == "unit{link6}");
    CHECK(groupLabel(s, ram.groups[1]) == "class-III triad{coupler, crank, rocker, link5}");
    const Plan tilt = planFor(s, {"tilt3"});
    CHECK(groupLabel(s, tilt.groups[0]) == "driven group{crank, coupler, rocker}");
    CHECK(groupLabel(s, tilt.groups[1]) == "RRR{link5, link6}");
}
