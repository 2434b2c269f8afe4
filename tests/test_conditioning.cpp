// Conditioning and non-conditioning joints (the paper §2.2, docs/theory.md): the worked
// examples, the pair rule, and a check of the DAG rule against the paper's definition
// ("constraints which may be removed without affecting the kinematics of the links
// directly acted by the actuators") evaluated on the Jacobian at the drawn configuration.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <map>
#include <set>

#include "dyad/assur/conditioning.hpp"
#include "dyad/assur/data.hpp"
#include "dyad/assur/equations.hpp"
#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "support/mechanisms.hpp"

using namespace dyad;
namespace mech = dyad::test::mechanisms;

namespace {

Plan planFor(const Mechanism& m, const std::vector<std::string>& actuators)
{
    std::vector<ActuatorId> ids;
    for (const auto& n : actuators) ids.push_back(m.actuatorId(n));
    return decompose(m, ids);
}

std::vector<std::string> names(const Mechanism& m, const std::vector<JointId>& joints)
{
    std::vector<std::string> out;
    for (JointId j : joints) out.push_back(m.joint(j).name);
    return out;
}

std::vector<std::string> linkNames(const Mechanism& m, const std::vector<LinkId>& links)
{
    std::vector<std::string> out;
    for (LinkId l : links) out.push_back(m.link(l).name);
    return out;
}

using Names = std::vector<std::string>;

/// {conditioning, non-conditioning} joint names for `acted` actuators in the plan of `planned`.
std::pair<Names, Names> sets(const Mechanism& m, const std::vector<std::string>& planned,
                             const std::vector<std::string>& acted)
{
    const Plan plan = planFor(m, planned);
    std::vector<ActuatorId> ids;
    for (const auto& n : acted) ids.push_back(m.actuatorId(n));
    const ConditioningSet set = conditioning(m, plan, ids);
    return {names(m, set.conditioning), names(m, set.nonConditioning)};
}

std::pair<Names, Names> sets(const Mechanism& m, const std::string& actuator)
{
    return sets(m, {actuator}, {actuator});
}

/// The paper's definition, numerically: joint J conditions the acted bodies if, with J's
/// rows removed (and the plan's actuators still locked), some velocity compatible with the
/// remaining rows moves an acted body. Null space of the scaled Jacobian at the drawn
/// configuration.
std::set<std::string> conditioningByRemoval(const Mechanism& m, const Plan& plan, const std::vector<LinkId>& acted)
{
    const std::size_t n = m.links().size();
    std::vector<BodyState> bodies(n);
    for (std::uint32_t v = 0; v < n; ++v) bodies[v].r = m.link(LinkId{v}).origin;
    const double L = m.lengthScale();
    std::set<std::string> result;
    for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
        std::vector<const Row*> kept;
        for (const Row& row : plan.rows)
            if (!row.joint || row.joint->index() != j) kept.push_back(&row);
        Eigen::MatrixXd J =
            Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(kept.size()), static_cast<Eigen::Index>(3 * (n - 1)));
        for (std::size_t i = 0; i < kept.size(); ++i) {
            const Row& row = *kept[i];
            const double x =
                row.actuator && m.actuator(*row.actuator).hasCoordinate() ? drawnCoordinate(m, *row.actuator) : 0.0;
            const RowTerms t = evaluateRow(m, row, bodies, x);
            const double s = row.angleType() ? L : 1.0;
            for (int end = 0; end < 2; ++end) {
                if (row.links[end] == kGround) continue;
                const auto c = static_cast<Eigen::Index>(3 * (row.links[end].index() - 1));
                const auto& d = end == 0 ? t.d0 : t.d1;
                const auto r = static_cast<Eigen::Index>(i);
                J(r, c) += s * d[0];
                J(r, c + 1) += s * d[1];
                J(r, c + 2) += s * d[2] / L;
            }
        }
        Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
        const auto& sv = svd.singularValues();
        Eigen::Index rank = 0;
        for (Eigen::Index k = 0; k < sv.size(); ++k)
            if (sv(k) > 1e-9 * sv(0)) ++rank;
        const Eigen::MatrixXd null = svd.matrixV().rightCols(J.cols() - rank);
        double moved = 0.0;
        for (LinkId l : acted)
            moved = std::max(moved, null.middleRows(static_cast<Eigen::Index>(3 * (l.index() - 1)), 3).norm());
        if (moved > 1e-8) result.insert(m.joint(JointId{j}).name);
    }
    return result;
}

std::set<std::string> asSet(const Names& v) { return {v.begin(), v.end()}; }

}  // namespace

TEST_CASE("acted links: both ends of the actuator's row, ground excluded")
{
    const Mechanism m = mech::fourBar().build();
    const auto acted = [&](const char* a) { return linkNames(m, actedLinks(m, m.actuatorId(a))); };
    CHECK(acted("motor") == Names{"crank"});
    CHECK(acted("cylinder") == Names{"crank"});
    CHECK(acted("relative") == Names{"crank", "coupler"});
    CHECK(acted("tilt") == Names{"coupler"});
    CHECK(acted("hand") == Names{"coupler"});
    CHECK(acted("shaft") == Names{"crank"});
    CHECK(acted("push") == Names{"coupler"});
    const Mechanism slider = mech::sliderCrank().build();
    CHECK(linkNames(slider, actedLinks(slider, slider.actuatorId("piston"))) == Names{"slider"});
    const Mechanism cylinder = mech::fourBarTwoBodyCylinder().build();
    CHECK(linkNames(cylinder, actedLinks(cylinder, cylinder.actuatorId("ram"))) == Names{"barrel", "rod"});
    CHECK_THROWS_WITH_AS((void)actedLinks(m, ActuatorId{42}), "actedLinks: no actuator with index 42",
                         std::out_of_range);
}

TEST_CASE("four-bar (the paper's Fig. 2 and 3)")
{
    const Mechanism m = mech::fourBar().build();
    for (const char* a : {"motor", "cylinder", "shaft"}) {
        CAPTURE(std::string(a));
        CHECK(sets(m, a) == std::pair<Names, Names>{{"O"}, {"P", "Q", "R"}});
    }
    for (const char* a : {"tilt", "hand", "relative", "push"}) {
        CAPTURE(std::string(a));
        CHECK(sets(m, a) == std::pair<Names, Names>{{"O", "P", "Q", "R"}, {}});
    }
    const Plan plan = planFor(m, {"motor"});
    const ConditioningSet set = conditioning(m, plan, std::vector<ActuatorId>{m.actuatorId("motor")});
    CHECK(linkNames(m, set.actedLinks) == Names{"crank"});
    CHECK(set.actuators == std::vector<ActuatorId>{m.actuatorId("motor")});
    // Actuators on the crank against each other: only O; crank vs coupler: all.
    const Plan cylinder = planFor(m, {"cylinder"}), tilt = planFor(m, {"tilt"});
    CHECK(names(m, pairConditioning(m, plan, cylinder, m.actuatorId("motor"), m.actuatorId("cylinder"))) == Names{"O"});
    CHECK(names(m, pairConditioning(m, plan, tilt, m.actuatorId("motor"), m.actuatorId("tilt"))) ==
          Names{"O", "P", "Q", "R"});
}

TEST_CASE("two-body cylinder, slider-crank")
{
    const Mechanism cylinder = mech::fourBarTwoBodyCylinder().build();
    CHECK(sets(cylinder, "ram") == std::pair<Names, Names>{{"O", "A", "K", "cyl"}, {"P", "Q", "R"}});
    CHECK(sets(cylinder, "motor") == std::pair<Names, Names>{{"O"}, {"P", "Q", "R", "A", "K", "cyl"}});
    const Mechanism slider = mech::sliderCrank().build();
    CHECK(sets(slider, "motor") == std::pair<Names, Names>{{"O"}, {"A", "B", "guide"}});
    CHECK(sets(slider, "piston") == std::pair<Names, Names>{{"guide"}, {"O", "A", "B"}});
    const Plan motor = planFor(slider, {"motor"}), piston = planFor(slider, {"piston"});
    CHECK(names(slider, pairConditioning(slider, motor, piston, slider.actuatorId("motor"),
                                         slider.actuatorId("piston"))) == Names{"O", "A", "B", "guide"});
}

TEST_CASE("Stephenson III and the ping-pong table (the paper §3)")
{
    const Mechanism m = mech::stephensonIII().build();
    CHECK(sets(m, "tilt3") == std::pair<Names, Names>{{"O2", "A", "B", "O4"}, {"C", "D", "O6"}});
    CHECK(sets(m, "tilt5") == std::pair<Names, Names>{{"O2", "A", "B", "O4", "C", "D", "O6"}, {}});
    CHECK(sets(m, "motor") == std::pair<Names, Names>{{"O2"}, {"A", "B", "O4", "C", "D", "O6"}});
    CHECK(sets(m, "ram") == std::pair<Names, Names>{{"O6"}, {"O2", "A", "B", "O4", "C", "D"}});
    CHECK(sets(m, "thrust") == std::pair<Names, Names>{{"O6"}, {"O2", "A", "B", "O4", "C", "D"}});

    const Mechanism table = mech::pingPongTable().build();
    const std::pair<Names, Names> wing{{"O'", "R", "Q"}, {"S", "T", "O"}};
    CHECK(sets(table, "tilt") == wing);
    CHECK(sets(table, "hand") == wing);
    // The angular actuator used in the simulation and the real hand act on the same link:
    // the pair rule predicts the same set.
    const Plan tilt = planFor(table, {"tilt"}), hand = planFor(table, {"hand"});
    CHECK(names(table, pairConditioning(table, tilt, hand, table.actuatorId("tilt"), table.actuatorId("hand"))) ==
          wing.first);
    // The hand's conditioning set computed in the plan of the angular actuator.
    CHECK(sets(table, {"tilt"}, {"hand"}) == wing);
}

TEST_CASE("Watt II, crank tree, triad, five-bar")
{
    const Mechanism watt = mech::wattII().build();
    CHECK(sets(watt, "motor").first == Names{"O2"});
    CHECK(sets(watt, "motor6").first == Names{"O6"});

    const Mechanism tree = mech::crankTree().build();
    CHECK(sets(tree, "motor").first == Names{"O"});
    CHECK(sets(tree, "motor2").first == Names{"G2"});
    const Plan motor = planFor(tree, {"motor"}), motor2 = planFor(tree, {"motor2"});
    // Pair: the crank's group and dyad 2's group with everything they use, in both plans.
    CHECK(names(tree, pairConditioning(tree, motor, motor2, tree.actuatorId("motor"), tree.actuatorId("motor2"))) ==
          Names{"O", "A", "B", "G1", "C", "D", "G2"});

    const Mechanism triad = mech::triadMechanism().build();
    CHECK(sets(triad, "motor").first == Names{"O"});
    CHECK(sets(triad, "tilt") == std::pair<Names, Names>{{"A1", "A2", "B1", "B2"}, {"O", "A3", "B3"}});

    const Mechanism five = mech::fiveBar().build();
    CHECK(sets(five, {"m1", "m4"}, {"m1"}).first == Names{"O1"});
    CHECK(sets(five, {"m1", "m4"}, {"m4"}).first == Names{"O5"});
    CHECK(sets(five, {"m1", "m4"}, {"m1", "m4"}) == std::pair<Names, Names>{{"O1", "O5"}, {"A", "B", "C"}});
}

TEST_CASE("quick-return: the slot conditions the pair, not each actuator alone (docs/theory.md)")
{
    const Mechanism m = mech::quickReturn().build();
    CHECK(sets(m, "motor") == std::pair<Names, Names>{{"O2"}, {"O4", "slot", "C", "D", "guide"}});
    CHECK(sets(m, "leverMotor") == std::pair<Names, Names>{{"O4"}, {"O2", "slot", "C", "D", "guide"}});
    const Plan motor = planFor(m, {"motor"}), lever = planFor(m, {"leverMotor"});
    const auto pair = names(m, pairConditioning(m, motor, lever, m.actuatorId("motor"), m.actuatorId("leverMotor")));
    CHECK(pair == Names{"O2", "O4", "slot"});
    // Symmetric in its arguments.
    CHECK(names(m, pairConditioning(m, lever, motor, m.actuatorId("leverMotor"), m.actuatorId("motor"))) == pair);
}

TEST_CASE("folding shelf with its alias")
{
    const Mechanism m = mech::foldingShelf().build();
    CHECK(sets(m, "aliasMotor").first == Names{"Oa"});
    CHECK(sets(m, "motor").first == Names{"O"});
    // The hand on the shelf, in the alias motor's plan: the shelf's group uses the alias.
    CHECK(sets(m, {"aliasMotor"}, {"hand"}).second.empty());
    CHECK(sets(m, "hand") == std::pair<Names, Names>{{"O", "O'", "Q", "R"}, {"Oa", "O'a", "Qa", "Ra", "guideP"}});
}

TEST_CASE("the DAG rule equals the paper's definition (joint removal frees an acted body) on every mechanism")
{
    for (const auto& c : mech::cases()) {
        CAPTURE(c.name);
        const Mechanism m = c.make().build();
        const Plan plan = planFor(m, c.actuators);
        std::vector<ActuatorId> ids;
        for (const auto& a : c.actuators) ids.push_back(m.actuatorId(a));
        const ConditioningSet set = conditioning(m, plan, ids);
        CHECK(asSet(names(m, set.conditioning)) == conditioningByRemoval(m, plan, set.actedLinks));
        CHECK(set.conditioning.size() + set.nonConditioning.size() == m.joints().size());
        // Each actuator alone, in the same plan (the five-bar's two motors).
        for (ActuatorId a : ids) {
            const ConditioningSet one = conditioning(m, plan, std::vector<ActuatorId>{a});
            CHECK(asSet(names(m, one.conditioning)) == conditioningByRemoval(m, plan, actedLinks(m, a)));
        }
    }
}

TEST_CASE("the pair rule equals removal in both plans, for every pair of single actuators of a mechanism")
{
    std::map<std::string, std::vector<mech::Case>> byMechanism;
    for (const auto& c : mech::cases())
        if (c.actuators.size() == 1) byMechanism[c.name.substr(0, c.name.find('/'))].push_back(c);
    int pairs = 0;
    for (const auto& [name, group] : byMechanism) {
        const Mechanism m = group.front().make().build();
        for (std::size_t i = 0; i < group.size(); ++i)
            for (std::size_t k = i + 1; k < group.size(); ++k) {
                const ActuatorId a = m.actuatorId(group[i].actuators[0]), b = m.actuatorId(group[k].actuators[0]);
                CAPTURE(name);
                CAPTURE(m.actuator(a).name);
                CAPTURE(m.actuator(b).name);
                const Plan planA = decompose(m, std::vector<ActuatorId>{a});
                const Plan planB = decompose(m, std::vector<ActuatorId>{b});
                std::vector<LinkId> acted = actedLinks(m, a);
                for (LinkId l : actedLinks(m, b)) acted.push_back(l);
                std::set<std::string> expected = conditioningByRemoval(m, planA, acted);
                for (const auto& j : conditioningByRemoval(m, planB, acted)) expected.insert(j);
                CHECK(asSet(names(m, pairConditioning(m, planA, planB, a, b))) == expected);
                ++pairs;
            }
    }
    CHECK(pairs >= 40);
}

TEST_CASE("a rotation passed on through prismatic joints: the DAG rule's joints are confirmed by removal")
{
    // The models of tests/reference/cases: an acted body whose rotation is tied to
    // ground by a chain of prismatic joints sits in one generic group with bodies it does
    // not need; the DAG rule alone calls every joint of that group conditioning.
    for (const char* file :
         {"conditioning-prismatic-rotation-chain.yaml", "conditioning-orientation-torque-rotation-chain.yaml",
          "pair-rule-prismatic-rotation-chain.yaml"}) {
        CAPTURE(file);
        const Mechanism m = loadMechanism(std::string(DYAD_TESTS_DIR) + "/reference/cases/" + file);
        for (std::uint32_t a = 0; a < m.actuators().size(); ++a) {
            const ActuatorId id{a};
            CAPTURE(m.actuator(id).name);
            const Plan plan = decompose(m, std::vector<ActuatorId>{id});
            const ConditioningSet set = conditioning(m, plan, std::vector<ActuatorId>{id});
            CHECK(asSet(names(m, set.conditioning)) == conditioningByRemoval(m, plan, set.actedLinks));
        }
    }
    // The first file, by hand (its header): cyl acts on arm23 only.
    const Mechanism m =
        loadMechanism(std::string(DYAD_TESTS_DIR) + "/reference/cases/" + "conditioning-prismatic-rotation-chain.yaml");
    const ActuatorId cyl = m.actuatorId("cyl");
    const ConditioningSet set =
        conditioning(m, decompose(m, std::vector<ActuatorId>{cyl}), std::vector<ActuatorId>{cyl});
    CHECK(asSet(names(m, set.conditioning)) == std::set<std::string>{"A20", "S17", "S26", "S27", "S9"});
}

TEST_CASE("the conditioning does not depend on the solving method")
{
    // The global method solves one group holding every body; the conditioning is still read
    // off the Assur decomposition (the paper §2.2: a property of mechanism and actuator).
    const Mechanism m = loadMechanism(std::string(DYAD_SAMPLES_DIR) + "/fourbar.yaml");
    std::map<Method, std::vector<std::vector<std::string>>> found;
    for (const Method method : {Method::plan, Method::numeric, Method::global}) {
        AnalysisOptions options;
        options.method = method;
        const Analysis analysis = analyze(m, options);
        for (const ConditioningSet& set : analysis.conditioning) found[method].push_back(names(m, set.conditioning));
        for (const PairComparison& pair : analysis.pairs) found[method].push_back(names(m, pair.predictedConditioning));
    }
    CHECK(found[Method::plan] == found[Method::numeric]);
    CHECK(found[Method::plan] == found[Method::global]);
    REQUIRE(!found[Method::plan].empty());
    CHECK(found[Method::plan][0] == std::vector<std::string>{"O"});  // the motor: the paper's Fig. 2
}

TEST_CASE("API misuse: a plan of another mechanism")
{
    const Mechanism four = mech::fourBar().build();
    const Mechanism six = mech::stephensonIII().build();
    const Plan plan = planFor(six, {"motor"});
    CHECK_THROWS_WITH_AS((void)conditioning(four, plan, std::vector<ActuatorId>{four.actuatorId("motor")}),
                         "conditioning: the plan was not made for this mechanism (link count differs)",
                         std::invalid_argument);
}

namespace {

/// The five-bar (motors m1 at O1, m4 at O5) with a cylinder from ground point G to C on
/// crank4, an elbow motor (relative angle at A), and a dyad D–E–F hanging off crank1 with a
/// rocker motor mF at F.
Mechanism fiveBarWithHangingDyad()
{
    test::MechanismBuilder b("five-bar with a hanging dyad");
    b.point("O1", 0, 0).point("O5", 1, 0).point("A", 0.1, 0.4).point("B", 0.5, 0.8).point("C", 0.9, 0.45);
    b.point("G", 1.3, 0.9).point("D", 0.05, 0.2).point("E", -0.4, 0.4).point("F", -0.5, 0.0);
    b.ground({"O1", "O5", "G", "F"});
    b.link("crank1", {"O1", "A", "D"}, 1.0).link("link2", {"A", "B"}, 1.0).link("link3", {"C", "B"}, 1.0);
    b.link("crank4", {"O5", "C"}, 1.0).link("link5", {"D", "E"}, 1.0).link("link6", {"F", "E"}, 1.0);
    b.revolute("O1", "ground", "crank1").revolute("A", "crank1", "link2").revolute("B", "link2", "link3");
    b.revolute("C", "link3", "crank4").revolute("O5", "ground", "crank4");
    b.revolute("D", "crank1", "link5").revolute("E", "link5", "link6").revolute("F", "ground", "link6");
    b.angle("m1", "O1").angle("m4", "O5").distance("cyl", "G", "ground", "C", "crank4").angle("mF", "F");
    b.angle("elbow", "A");
    const double a1 = std::atan2(0.4, 0.1), a4 = std::atan2(0.45, -0.1);
    b.drive("m1", a1, a1 + 0.3, 5, 1.0).drive("m4", a4, a4 - 0.3, 5, -1.0);
    return b.build();
}

std::vector<ActuatorId> ids(const Mechanism& m, const std::vector<std::string>& actuators)
{
    std::vector<ActuatorId> out;
    for (const auto& n : actuators) out.push_back(m.actuatorId(n));
    return out;
}

}  // namespace

TEST_CASE("pair rule for actuator sets (n DOF): S12 holds the acted bodies of both sets, in both plans")
{
    const Mechanism m = fiveBarWithHangingDyad();
    const std::vector<std::vector<std::string>> sets{
        {"m1", "m4"}, {"m1", "cyl"}, {"mF", "m4"}, {"elbow", "m4"}, {"m1", "elbow"}};
    const auto pair = [&](const std::vector<std::string>& a, const std::vector<std::string>& b) {
        return names(m, pairConditioning(m, planFor(m, a), planFor(m, b), ids(m, a), ids(m, b)));
    };
    // By hand (joints in file order O1 A B C O5 D E F): the cylinder replaces the motor on the
    // same crank; the rocker motor's link6 and crank1 share the hanging dyad's groups.
    CHECK(pair({"m1", "m4"}, {"m1", "cyl"}) == Names{"O1", "O5"});
    CHECK(pair({"m1", "m4"}, {"mF", "m4"}) == Names{"O1", "O5", "D", "E", "F"});
    CHECK(pair({"m1", "cyl"}, {"mF", "m4"}) == Names{"O1", "O5", "D", "E", "F"});
    // The elbow acts on link2: the five-bar's dyad and everything it uses.
    CHECK(pair({"m1", "m4"}, {"m1", "elbow"}) == Names{"O1", "A", "B", "C", "O5"});
    // Each set alone is not enough (the union of the single-set rules misses D and E).
    const auto alone = [&](const std::vector<std::string>& s) {
        return asSet(names(m, conditioning(m, planFor(m, s), ids(m, s)).conditioning));
    };
    std::set<std::string> unionOfSingles = alone({"m1", "m4"});
    for (const auto& j : alone({"mF", "m4"})) unionOfSingles.insert(j);
    CHECK(unionOfSingles == std::set<std::string>{"O1", "O5", "F"});

    // Against the paper's definition: removing a joint frees a motion of a body acted by
    // either set, in one of the plans.
    int checked = 0;
    for (std::size_t i = 0; i < sets.size(); ++i)
        for (std::size_t k = i + 1; k < sets.size(); ++k) {
            CAPTURE(i);
            CAPTURE(k);
            const Plan planA = planFor(m, sets[i]), planB = planFor(m, sets[k]);
            std::vector<LinkId> acted;
            for (const auto* s : {&sets[i], &sets[k]})
                for (ActuatorId a : ids(m, *s))
                    for (LinkId l : actedLinks(m, a)) acted.push_back(l);
            std::set<std::string> expected = conditioningByRemoval(m, planA, acted);
            for (const auto& j : conditioningByRemoval(m, planB, acted)) expected.insert(j);
            CHECK(asSet(pair(sets[i], sets[k])) == expected);
            // Symmetric in its arguments.
            CHECK(pair(sets[k], sets[i]) == pair(sets[i], sets[k]));
            ++checked;
        }
    CHECK(checked == 10);
}

TEST_CASE("pair rule: the set overload with one actuator per set is the single-actuator rule")
{
    using Make = test::MechanismBuilder (*)();
    for (Make make : {Make{&mech::quickReturn}, Make{&mech::fourBar}, Make{&mech::pingPongTable}}) {
        const Mechanism m = make().build();
        for (std::uint32_t a = 0; a < m.actuators().size(); ++a)
            for (std::uint32_t b = a + 1; b < m.actuators().size(); ++b) {
                const ActuatorId x{a}, y{b};
                Plan planX, planY;
                try {
                    planX = decompose(m, std::vector<ActuatorId>{x});
                    planY = decompose(m, std::vector<ActuatorId>{y});
                }
                catch (const ModelError&) {
                    continue;  // e.g. a force actuator that cannot drive alone
                }
                CHECK(pairConditioning(m, planX, planY, std::vector<ActuatorId>{x}, std::vector<ActuatorId>{y}) ==
                      pairConditioning(m, planX, planY, x, y));
            }
    }
}
