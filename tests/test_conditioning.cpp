// Conditioning and non-conditioning joints (the paper §2.2, algorithms.md §4): the worked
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

std::set<std::string> asSet(const Names& v)
{
    return {v.begin(), v.end()};
}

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

TEST_CASE("quick-return: the slot conditions the pair, not each actuator alone (algorithms.md §4)")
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

TEST_CASE("API misuse: a plan of another mechanism")
{
    const Mechanism four = mech::fourBar().build();
    const Mechanism six = mech::stephensonIII().build();
    const Plan plan = planFor(six, {"motor"});
    CHECK_THROWS_WITH_AS((void)conditioning(four, plan, std::vector<ActuatorId>{four.actuatorId("motor")}),
                         "conditioning: the plan was not made for this mechanism (link count differs)",
                         std::invalid_argument);
}
