// A library of test mechanisms built with the MechanismBuilder, reusable by every test.
//
// Each function returns a MechanismBuilder holding the whole mechanism with several
// alternative actuators (so `.build()` gives a Mechanism, `.spec()` a MechanismSpec to
// modify) and a motion on its first actuator. Link, joint and actuator names are listed
// above each function; the expected decomposition (groups in solving order) is given for
// the main actuators, with links named as in the function. Coordinates are generic (no
// special geometry) unless the name says otherwise.
//
// `cases()` lists the mechanisms with the actuator sets that make them determinate, for
// tests that run over all of them (brute force, shuffles, global cross-checks, ...).
// `permuteJoints()` rebuilds a spec with its joints in another order.
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "builder.hpp"
#include "dyad/assur/constraints.hpp"
#include "dyad/assur/plan.hpp"

namespace dyad::test::mechanisms {

inline constexpr double kTurn = 2.0 * std::numbers::pi;

/// Intersection of circle(a, ra) and circle(c, rc) on the left of a→c (sigma = +1) or on
/// its right (sigma = −1). The circles must meet.
inline Vec2 circleIntersection(const Vec2& a, double ra, const Vec2& c, double rc, int sigma)
{
    const Vec2 d = c - a;
    const double D = d.norm();
    const double p = (ra * ra - rc * rc + D * D) / (2 * D);
    const double h = std::sqrt(ra * ra - p * p);
    return a + (p / D) * d + sigma * (h / D) * Vec2(-d.y(), d.x());
}

/// Grashof crank-rocker: ground O–R of 1, crank 0.3 drawn at 60°, coupler 0.9, rocker 0.7
/// (Q below the line P→R). Links crank {O, P} (1 kg), coupler {P, Q} (2 kg), rocker
/// {R, Q} (1.5 kg); joints O, P, Q, R; ground {O, R}; actuator motor (angle at O), no motion.
/// Tests add points (`.point(...).ground({...})`), actuators and the motion they need.
inline MechanismBuilder grashofCrankRocker()
{
    const double start = std::numbers::pi / 3.0;
    const Vec2 P = 0.3 * Vec2(std::cos(start), std::sin(start));
    const Vec2 Q = circleIntersection(P, 0.9, Vec2(1, 0), 0.7, -1);
    MechanismBuilder b("four-bar");
    b.point("O", 0, 0).point("P", P.x(), P.y()).point("Q", Q.x(), Q.y()).point("R", 1, 0).ground({"O", "R"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O");
    return b;
}

/// A massless four-bar O (0, 0), P, Q, R (1, 0): links crank {O, P}, coupler {P, Q},
/// rocker {R, Q}; revolutes O, P, Q, R; ground {O, R}; actuator motor (angle at O), no motion.
inline MechanismBuilder fourBarThrough(const std::string& name, const Vec2& P, const Vec2& Q)
{
    MechanismBuilder b(name);
    b.point("O", 0, 0).point("P", P.x(), P.y()).point("Q", Q.x(), Q.y()).point("R", 1, 0).ground({"O", "R"});
    b.link("crank", {"O", "P"}).link("coupler", {"P", "Q"}).link("rocker", {"R", "Q"});
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O");
    return b;
}

/// The paper's non-Grashof four-bar (fourBar()'s joints and masses without its extra
/// points and actuators): O, P (0.2, 0.3), Q (0.9, 0.55), R (1, 0); actuator motor, no motion.
/// The crank stops at ±nonGrashofToggle() from the x axis.
inline MechanismBuilder nonGrashofFourBar()
{
    MechanismBuilder b("non-Grashof");
    b.point("O", 0, 0).point("P", 0.2, 0.3).point("Q", 0.9, 0.55).point("R", 1, 0).ground({"O", "R"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O");
    return b;
}

/// The crank angle of nonGrashofFourBar()'s toggle (coupler and rocker in line).
inline double nonGrashofToggle()
{
    const double crank = std::hypot(0.2, 0.3), reach = std::hypot(0.7, 0.25) + std::hypot(0.1, 0.55);
    return std::acos((crank * crank + 1.0 - reach * reach) / (2 * crank));
}

/// A plan by hand (method numeric): `groups` lists each group's links in solving order;
/// each row goes to the latest group among its links (block lower-triangular order).
/// Throws std::logic_error for a row on ground only or a group that is not square.
inline Plan handPlan(const Mechanism& m, const std::vector<std::string>& actuators,
                     const std::vector<std::vector<std::string>>& groups)
{
    Plan plan;
    plan.method = Method::numeric;
    for (const auto& name : actuators) plan.actuators.push_back(m.actuatorId(name));
    plan.rows = constraintRows(m, plan.actuators);
    plan.groupOfLink.assign(m.links().size(), -1);
    plan.groups.resize(groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g)
        for (const auto& name : groups[g]) {
            plan.groups[g].links.push_back(m.linkId(name));
            plan.groupOfLink[m.linkId(name).index()] = static_cast<int>(g);
        }
    for (std::uint32_t r = 0; r < plan.rows.size(); ++r) {
        const Row& row = plan.rows[r];
        const int g = std::max(plan.groupOfLink[row.links[0].index()], plan.groupOfLink[row.links[1].index()]);
        if (g < 0) throw std::logic_error("hand plan: row on ground only");
        plan.groups[static_cast<std::size_t>(g)].rows.push_back(r);
        if (row.actuator) plan.groups[static_cast<std::size_t>(g)].drivers.push_back(*row.actuator);
    }
    for (std::uint32_t j = 0; j < m.joints().size(); ++j) {
        const Joint& joint = m.joints()[j];
        const int g0 = plan.groupOfLink[joint.links[0].index()], g1 = plan.groupOfLink[joint.links[1].index()];
        (g0 == g1 ? plan.groups[static_cast<std::size_t>(g0)].internalJoints
                  : plan.groups[static_cast<std::size_t>(std::max(g0, g1))].externalJoints)
            .push_back(JointId{j});
    }
    for (const Group& group : plan.groups)
        if (group.rows.size() != 3 * group.links.size()) throw std::logic_error("hand plan: group not square");
    return plan;
}

/// Four-bar of the paper's Fig. 2 (and samples/fourbar.yaml).
/// Links: crank {O, P}, coupler {P, Q, E}, rocker {R, Q}. Joints: O, P, Q, R (revolute).
/// Ground points O, R, A, G. Actuators:
///   motor    angle at O              → crank{crank}; RRR{coupler, rocker}
///   cylinder distance A(ground)–P(crank) → revoluteDistance{crank}; RRR{coupler, rocker}
///   tilt     orientation of coupler  → generic{crank, coupler, rocker}
///   hand     force on coupler at E, direction (0, 1) → generic{crank, coupler, rocker}
///   shaft    torque on crank         → unit{crank}; RRR{coupler, rocker}
///   relative angle at P (crank–coupler) → generic{crank, coupler, rocker}
///   push     distance G(ground)–E(coupler) → generic{crank, coupler, rocker}
inline MechanismBuilder fourBar()
{
    MechanismBuilder b("four-bar");
    b.point("O", 0, 0).point("P", 0.2, 0.3).point("Q", 0.9, 0.55).point("R", 1, 0).point("A", 0.5, -0.2);
    b.point("E", 0.6, 0.8).point("G", 0.1, 1.0);
    b.ground({"O", "R", "A", "G"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q", "E"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O").distance("cylinder", "A", "ground", "P", "crank").orientation("tilt", "coupler");
    b.force("hand", "coupler", "E", 0, 1).torque("shaft", "crank").angle("relative", "P");
    b.distance("push", "G", "ground", "E", "coupler");
    const double start = std::atan2(0.3, 0.2);
    b.drive("motor", start, start + kTurn, 37, 10.0);
    return b;
}

/// The four-bar with a two-body hydraulic cylinder on the crank.
/// Links: crank {O, P, K}, coupler {P, Q, E}, rocker {R, Q}, barrel {A}, rod {K, M}.
/// Joints: O, P, Q, R, A (ground–barrel), K (crank–rod) revolute; cyl prismatic barrel–rod
/// at M along A→K. Actuators:
///   ram   slide of cyl → generic{crank, barrel, rod}; RRR{coupler, rocker}
///   motor angle at O   → crank{crank}; RRR{coupler, rocker}; RPR{barrel, rod}
inline MechanismBuilder fourBarTwoBodyCylinder()
{
    MechanismBuilder b("four-bar with a two-body cylinder");
    const double ax = 0.5, ay = -0.2, kx = 0.1, ky = 0.15;
    b.point("O", 0, 0).point("P", 0.2, 0.3).point("Q", 0.9, 0.55).point("R", 1, 0).point("A", ax, ay);
    b.point("E", 0.6, 0.8).point("K", kx, ky).point("M", ax + 0.5 * (kx - ax), ay + 0.5 * (ky - ay));
    b.ground({"O", "R", "A"});
    b.link("crank", {"O", "P", "K"}, 1.0).link("coupler", {"P", "Q", "E"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.link("barrel", {"A"}).link("rod", {"K", "M"});
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.revolute("A", "ground", "barrel").revolute("K", "crank", "rod");
    b.prismatic("cyl", "barrel", "rod", "M", kx - ax, ky - ay);
    b.slide("ram", "cyl").angle("motor", "O");
    b.drive("ram", 0.0, 0.05, 11, 0.1);
    return b;
}

/// Slider-crank. Links: crank {O, A}, rod {A, B}, slider {B}. Joints: O, A, B revolute;
/// guide prismatic ground–slider at B along x. Actuators:
///   motor  angle at O     → crank{crank}; RRP{rod, slider}
///   piston slide of guide → slider{slider}; RRR{crank, rod}
inline MechanismBuilder sliderCrank()
{
    MechanismBuilder b("slider-crank");
    b.point("O", 0, 0).point("A", 0.1, 0.17).point("B", 0.45, 0);
    b.ground({"O"});
    b.link("crank", {"O", "A"}, 0.5).link("rod", {"A", "B"}, 1.0).link("slider", {"B"}, 2.0);
    b.revolute("O", "ground", "crank").revolute("A", "crank", "rod").revolute("B", "rod", "slider");
    b.prismatic("guide", "ground", "slider", "B", 1, 0);
    b.angle("motor", "O").slide("piston", "guide");
    const double start = std::atan2(0.17, 0.1);
    b.drive("motor", start, start + kTurn, 37, 20.0);
    return b;
}

/// A slider-crank whose crank–rod group is at top dead centre as drawn (crank angle 0 of
/// the motion `by`, "motor" or "piston"): under the piston the crank–rod group is singular
/// while the motion by the crank is regular (the piston's dead point).
inline MechanismBuilder deadCentreSliderCrank(const char* by)
{
    MechanismBuilder b("slider-crank");
    b.point("O", 0, 0).point("A", 0.1, 0.15).point("B", 0.1 + std::sqrt(0.16 - 0.0225), 0);
    b.ground({"O"});
    b.link("crank", {"O", "A"}, 1.0).link("rod", {"A", "B"}, 1.0).link("slider", {"B"}, 1.0);
    b.revolute("O", "ground", "crank").revolute("A", "crank", "rod").revolute("B", "rod", "slider");
    b.prismatic("guide", "ground", "slider", "B", 1, 0);
    b.angle("motor", "O").slide("piston", "guide");
    b.drive(by, 0, 1, 2);
    return b;
}

/// Stephenson III: four-bar O2-A-B-O4 (crank, coupler ternary with C, rocker) and the dyad
/// link5 (C–D), link6 (O6–D, with point E) on the coupler and ground.
/// Joints: O2, A, B, O4, C, D, O6 (revolute). Ground points O2, O4, O6, G. Actuators:
///   motor angle at O2           → crank{crank}; RRR{coupler, rocker}; RRR{link5, link6}
///   tilt3 orientation of coupler → generic{crank, coupler, rocker}; RRR{link5, link6}
///   tilt5 orientation of link5   → generic{crank, coupler, rocker, link5, link6}
///   ram   distance G(ground)–E(link6), a linear actuator on link6
///                                → revoluteDistance{link6}; triad{coupler, crank, rocker, link5}
///   thrust force on link6 at D, fixed direction (−1, 0.2) (a linear actuator pushing at D)
///                                → unit{link6}; triad{coupler, crank, rocker, link5}
inline MechanismBuilder stephensonIII()
{
    MechanismBuilder b("Stephenson III");
    b.point("O2", 0, 0).point("A", 0.25, 0.45).point("B", 1.0, 0.7).point("C", 0.7, 1.2).point("O4", 1.2, 0);
    b.point("D", 1.5, 1.5).point("O6", 1.9, 0.6).point("E", 1.7, 1.05).point("G", 2.4, 1.4);
    b.ground({"O2", "O4", "O6", "G"});
    b.link("crank", {"O2", "A"}, 1.0).link("coupler", {"A", "B", "C"}, 2.0).link("rocker", {"O4", "B"}, 1.5);
    b.link("link5", {"C", "D"}, 1.0).link("link6", {"O6", "D", "E"}, 1.2);
    b.revolute("O2", "ground", "crank").revolute("A", "crank", "coupler").revolute("B", "coupler", "rocker");
    b.revolute("O4", "ground", "rocker").revolute("C", "coupler", "link5").revolute("D", "link5", "link6");
    b.revolute("O6", "ground", "link6");
    b.angle("motor", "O2").orientation("tilt3", "coupler").orientation("tilt5", "link5");
    b.distance("ram", "G", "ground", "E", "link6").force("thrust", "link6", "D", -1, 0.2);
    const double start = std::atan2(0.45, 0.25);
    b.drive("motor", start, start + 0.5, 11, 2.0);
    return b;
}

/// The paper's ping-pong table wing (Fig. 4), a Stephenson III with a pin-in-slot guide.
/// Links: bar {O', R}, wing {Q, P, R, S} (line Q→P), legST {S, T}, legTO {O, T}.
/// Joints: O', R, S, T, O revolute; Q slot: pin Q of the wing in a guide of ground.
/// Actuators:
///   tilt orientation of the wing              → generic{bar, wing}; RRR{legST, legTO}
///   hand force on the wing at P normal to QP  → generic{bar, wing}; RRR{legST, legTO}
/// Conditioning for both: O', R, Q; non-conditioning S, T, O (the paper §3).
inline MechanismBuilder pingPongTable()
{
    MechanismBuilder b("ping-pong table");
    b.point("O'", 0, 0).point("R", 0.3, 0.5).point("Q", 0.9, 0.3).point("P", 1.4, 0.9).point("S", 0.6, 0.7);
    b.point("T", 0.45, 1.25).point("O", -0.3, 0.9);
    b.ground({"O'", "O"});
    b.link("bar", {"O'", "R"}, 1.0).link("wing", {"Q", "P", "R", "S"}, 5.0);
    b.link("legST", {"S", "T"}, 0.5).link("legTO", {"O", "T"}, 0.5);
    b.revolute("O'", "ground", "bar").revolute("R", "bar", "wing").slot("Q", "ground", "wing", "Q", 1, 0.2);
    b.revolute("S", "wing", "legST").revolute("T", "legST", "legTO").revolute("O", "ground", "legTO");
    b.orientation("tilt", "wing").forceAlong("hand", "wing", "P", "Q", "P", true);
    const double start = std::atan2(0.6, 0.5);
    b.drive("tilt", start, start + 0.3, 11, 0.5);
    return b;
}

/// Watt II: two four-bars in series through the ternary rocker4 {O4, B, C}.
/// Links: crank {O2, A}, coupler3 {A, B}, rocker4 {O4, B, C}, coupler5 {C, D}, rocker6 {O6, D}.
/// Joints O2, A, B, O4, C, D, O6. Actuators:
///   motor  angle at O2 → crank{crank}; RRR{coupler3, rocker4}; RRR{coupler5, rocker6}
///   motor6 angle at O6 → crank{rocker6}; RRR{rocker4, coupler5}; RRR{crank, coupler3}
inline MechanismBuilder wattII()
{
    MechanismBuilder b("Watt II");
    b.point("O2", 0, 0).point("A", 0.3, 0.4).point("B", 1.0, 0.6).point("O4", 1.1, 0).point("C", 1.5, 0.5);
    b.point("D", 2.0, 1.0).point("O6", 2.4, 0.2);
    b.ground({"O2", "O4", "O6"});
    b.link("crank", {"O2", "A"}, 1.0).link("coupler3", {"A", "B"}, 1.0).link("rocker4", {"O4", "B", "C"}, 1.0);
    b.link("coupler5", {"C", "D"}, 1.0).link("rocker6", {"O6", "D"}, 1.0);
    b.revolute("O2", "ground", "crank").revolute("A", "crank", "coupler3").revolute("B", "coupler3", "rocker4");
    b.revolute("O4", "ground", "rocker4").revolute("C", "rocker4", "coupler5").revolute("D", "coupler5", "rocker6");
    b.revolute("O6", "ground", "rocker6");
    b.angle("motor", "O2").angle("motor6", "O6");
    const double start = std::atan2(0.4, 0.3);
    b.drive("motor", start, start + 0.6, 11, 3.0);
    return b;
}

/// A crank feeding three RRR dyads in a tree (like Andrew's squeezer).
/// Links: crank {O, A, E}; dyad 1: l1a {A, B}, l1b {G1, B, C}; dyad 2 (on dyad 1):
/// l2a {C, D}, l2b {G2, D}; dyad 3 (on the crank): l3a {E, F}, l3b {G3, F}.
/// Joints O, A, B, G1, C, D, G2, E, F, G3. Actuators:
///   motor  angle at O  → crank{crank}; RRR{l1a, l1b}; RRR{l2a, l2b}; RRR{l3a, l3b}
///   motor2 angle at G2 → crank{l2b}; RRR{l1b, l2a}; RRR{crank, l1a}; RRR{l3a, l3b}
inline MechanismBuilder crankTree()
{
    MechanismBuilder b("crank with three dyads in a tree");
    b.point("O", 0, 0).point("A", 0.2, 0.3).point("E", 0.25, -0.1).point("B", 0.8, 0.6).point("G1", 1.0, 0);
    b.point("C", 1.1, 0.7).point("D", 1.6, 1.2).point("G2", 1.9, 0.5).point("F", 0.4, -0.7).point("G3", -0.3, -0.6);
    b.ground({"O", "G1", "G2", "G3"});
    b.link("crank", {"O", "A", "E"}, 1.0).link("l1a", {"A", "B"}, 1.0).link("l1b", {"G1", "B", "C"}, 1.0);
    b.link("l2a", {"C", "D"}, 1.0).link("l2b", {"G2", "D"}, 1.0).link("l3a", {"E", "F"}, 1.0);
    b.link("l3b", {"G3", "F"}, 1.0);
    b.revolute("O", "ground", "crank").revolute("A", "crank", "l1a").revolute("B", "l1a", "l1b");
    b.revolute("G1", "ground", "l1b").revolute("C", "l1b", "l2a").revolute("D", "l2a", "l2b");
    b.revolute("G2", "ground", "l2b").revolute("E", "crank", "l3a").revolute("F", "l3a", "l3b");
    b.revolute("G3", "ground", "l3b");
    b.angle("motor", "O").angle("motor2", "G2");
    const double start = std::atan2(0.3, 0.2);
    b.drive("motor", start, start + 0.5, 11, 1.0);
    return b;
}

/// Quick-return (crank-shaper): the crank pin A runs in a slot of the lever, the lever
/// drives a rod and a ram. Links: crank {O2, A}, lever {O4, C}, rod {C, D}, ram {D}.
/// Joints: O2, O4, C, D revolute; slot: pin A (crank) in the lever's slot along O4→A;
/// guide prismatic ground–ram along x. Actuators:
///   motor      angle at O2 → crank{crank}; revoluteSlot{lever}; RRP{rod, ram}
///   leverMotor angle at O4 → crank{lever}; revoluteSlot{crank}; RRP{rod, ram}
/// Conditioning: motor {O2}, leverMotor {O4}; the pair {O2, O4, slot} (docs/theory.md).
inline MechanismBuilder quickReturn()
{
    MechanismBuilder b("quick-return");
    b.point("O4", 0, 0).point("O2", 0, 0.3).point("A", 0.15, 0.4).point("C", 0.33, 0.88).point("D", 0.8, 0.9);
    b.ground({"O2", "O4"});
    b.link("crank", {"O2", "A"}, 0.5).link("lever", {"O4", "C"}, 1.0).link("rod", {"C", "D"}, 0.5);
    b.link("ram", {"D"}, 3.0);
    b.revolute("O2", "ground", "crank")
        .revolute("O4", "ground", "lever")
        .slot("slot", "lever", "crank", "A", 0.15, 0.4);
    b.revolute("C", "lever", "rod").revolute("D", "rod", "ram").prismatic("guide", "ground", "ram", "D", 1, 0);
    b.angle("motor", "O2").angle("leverMotor", "O4");
    const double start = std::atan2(0.1, 0.15);
    b.drive("motor", start, start + kTurn, 37, 5.0);
    return b;
}

/// A class-III triad driven by a crank: ternary {B1, B2, B3} with binaries l1 {A1, B1},
/// l2 {A2, B2} (to ground) and l3 {A3, B3} (to the crank {O, A3}).
/// Joints O, A1, A2, A3, B1, B2, B3. Actuators:
///   motor angle at O                  → crank{crank}; triad{ternary, l1, l2, l3}
///   tilt  orientation of the ternary  → generic{ternary, l1, l2}; RRR{crank, l3}
/// Drawn well inside its range: the drawn assembly follows the crank without a lock-up at
/// least from start − 1.5 rad to start + 2.5 rad (sweeps), and at the drawn crank angle the
/// triad has six real assemblies (tests/test_assembly.cpp); samples/triad.yaml is the same.
inline MechanismBuilder triadMechanism()
{
    MechanismBuilder b("class-III triad");
    b.point("O", 1.55, 0.6).point("A3", 0.25, 1.25).point("A1", 0.45, 0.95).point("A2", 1.95, 0.2);
    b.point("B1", 1.75, 1.0).point("B2", 0.85, 1.7).point("B3", 1.55, 0.15);
    b.ground({"O", "A1", "A2"});
    b.link("crank", {"O", "A3"}, 1.0).link("ternary", {"B1", "B2", "B3"}, 2.0);
    b.link("l1", {"A1", "B1"}, 1.0).link("l2", {"A2", "B2"}, 1.0).link("l3", {"A3", "B3"}, 1.0);
    b.revolute("O", "ground", "crank").revolute("A1", "ground", "l1").revolute("A2", "ground", "l2");
    b.revolute("A3", "crank", "l3").revolute("B1", "ternary", "l1").revolute("B2", "l2", "ternary");
    b.revolute("B3", "ternary", "l3");
    b.angle("motor", "O").orientation("tilt", "ternary");
    const double start = std::atan2(0.65, -1.3);
    b.drive("motor", start, start + 0.2, 11, 1.0);
    return b;
}

/// Two-DOF five-bar. Links: crank1 {O1, A}, link2 {A, B}, link3 {C, B}, crank4 {O5, C}.
/// Joints O1, A, B, C, O5. Actuators m1 angle at O1, m4 angle at O5.
///   {m1, m4} → crank{crank1}; crank{crank4}; RRR{link2, link3}
inline MechanismBuilder fiveBar()
{
    MechanismBuilder b("five-bar");
    b.point("O1", 0, 0).point("O5", 1, 0).point("A", 0.1, 0.4).point("B", 0.5, 0.8).point("C", 0.9, 0.45);
    b.ground({"O1", "O5"});
    b.link("crank1", {"O1", "A"}, 1.0).link("link2", {"A", "B"}, 1.0).link("link3", {"C", "B"}, 1.0);
    b.link("crank4", {"O5", "C"}, 1.0);
    b.revolute("O1", "ground", "crank1").revolute("A", "crank1", "link2").revolute("B", "link2", "link3");
    b.revolute("C", "link3", "crank4").revolute("O5", "ground", "crank4");
    b.angle("m1", "O1").angle("m4", "O5");
    const double a1 = std::atan2(0.4, 0.1), a4 = std::atan2(0.45, -0.1);
    b.drive("m1", a1, a1 + 0.3, 11, 1.0).drive("m4", a4, a4 - 0.3, 11, -1.0);
    return b;
}

/// Slider-crank with the guide through O: crank {O, A} (1 kg), rod {A, B} (0.5 kg, 0.4 m),
/// slider {B} (0.8 kg); O = (0, 0), A = (0.1, 0.15), B on the x axis. Joints O, A, B
/// revolute; guide prismatic ground–slider at B along x. Actuators motor (angle at O),
/// piston (slide of guide); no motion.
///   motor → crank{crank}; RRP{rod, slider}     piston → slider{slider}; RRR{crank, rod}
inline MechanismBuilder shortSliderCrank()
{
    const double xB = 0.1 + std::sqrt(0.4 * 0.4 - 0.15 * 0.15);
    MechanismBuilder b("slider-crank");
    b.point("O", 0, 0).point("A", 0.1, 0.15).point("B", xB, 0).ground({"O"});
    b.link("crank", {"O", "A"}, 1.0).link("rod", {"A", "B"}, 0.5).link("slider", {"B"}, 0.8);
    b.revolute("O", "ground", "crank").revolute("A", "crank", "rod").revolute("B", "rod", "slider");
    b.prismatic("guide", "ground", "slider", "B", 1, 0);
    b.angle("motor", "O").slide("piston", "guide");
    return b;
}

/// Slotted lever (the core of a quick-return): crank {O, A} (1 kg) whose pin A runs in a
/// slot of the lever {C, D} (2 kg) along C→A; O = (0, 0), A = (0.2, 0.1), C = (0, −0.5),
/// D = C + 0.9·(A − C)/|A − C|. Joints O, C revolute, slot (lever carries the line, pin A
/// on the crank). Actuator motor (angle at O), no motion.
///   motor → crank{crank}; revoluteSlot{lever}
inline MechanismBuilder slottedLever()
{
    const Vec2 C(0.0, -0.5), A(0.2, 0.1);
    const Vec2 axis = (A - C).normalized();
    const Vec2 D = C + 0.9 * axis;
    MechanismBuilder b("quick return");
    b.point("O", 0, 0).point("A", A.x(), A.y()).point("C", C.x(), C.y()).point("D", D.x(), D.y());
    b.ground({"O", "C"});
    b.link("crank", {"O", "A"}, 1.0).link("lever", {"C", "D"}, 2.0);
    b.revolute("O", "ground", "crank").revolute("C", "ground", "lever");
    b.slot("slot", "lever", "crank", "A", axis.x(), axis.y());
    b.angle("motor", "O");
    return b;
}

/// A two-DOF five-bar with both cranks on ground at the same angle (no motion).
/// Links left {O1, A}, right {O2, B}, upperLeft {A, C}, upperRight {B, C} (1 kg each);
/// joints O1, O2, A, B, C; actuators m1 angle at O1, m2 angle at O2.
///   {m1, m2} → crank{left}; crank{right}; RRR{upperLeft, upperRight}
inline MechanismBuilder twoCrankFiveBar()
{
    MechanismBuilder b("five-bar");
    b.point("O1", 0, 0).point("O2", 0.6, 0).point("A", 0.1, 0.3).point("B", 0.7, 0.3).point("C", 0.35, 0.7);
    b.ground({"O1", "O2"});
    b.link("left", {"O1", "A"}, 1.0).link("right", {"O2", "B"}, 1.0);
    b.link("upperLeft", {"A", "C"}, 1.0).link("upperRight", {"B", "C"}, 1.0);
    b.revolute("O1", "ground", "left").revolute("O2", "ground", "right").revolute("A", "left", "upperLeft");
    b.revolute("B", "right", "upperRight").revolute("C", "upperLeft", "upperRight");
    b.angle("m1", "O1").angle("m2", "O2");
    return b;
}

/// SPECIAL GEOMETRY: parallelogram O-P-Q-R with an extra bar E0–E1 parallel to the crank.
/// Links: crank {O, P}, coupler {P, Q, E1}, rocker {R, Q}, extra {E0, E1}.
/// Joints O, P, Q, R, E0, E1. Actuator motor (angle at O). Counted 0 DOF but moves with 1:
/// with motor → redundant (count); without → singular group (rank).
inline MechanismBuilder parallelogramExtraBar()
{
    MechanismBuilder b("parallelogram with an extra bar");
    b.point("O", 0, 0).point("R", 1, 0).point("P", 0.3, 0.5).point("Q", 1.3, 0.5).point("E0", 0.5, 0);
    b.point("E1", 0.8, 0.5);
    b.ground({"O", "R", "E0"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q", "E1"}, 1.0).link("rocker", {"R", "Q"}, 1.0);
    b.link("extra", {"E0", "E1"}, 1.0);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler").revolute("Q", "coupler", "rocker");
    b.revolute("R", "ground", "rocker").revolute("E0", "ground", "extra").revolute("E1", "coupler", "extra");
    b.angle("motor", "O");
    return b;
}

/// PPP: three prismatic joints in a loop (counted 0 DOF, moves with 1: angle cycle).
/// Links slider1 {A}, slider2 {B}. Joints p1 ground–slider1 (x), p2 slider1–slider2 (y),
/// p3 ground–slider2 along (1, 1).
inline MechanismBuilder ppp()
{
    MechanismBuilder b("PPP");
    b.point("A", 0, 0).point("B", 0.5, 0.5);
    b.link("slider1", {"A"}, 1.0).link("slider2", {"B"}, 1.0);
    b.prismatic("p1", "ground", "slider1", "A", 1, 0).prismatic("p2", "slider1", "slider2", "B", 0, 1);
    b.prismatic("p3", "ground", "slider2", "B", 1, 1);
    return b;
}

/// The paper's folding shelf (Fig. 7) with its alias mechanism: four-bar O–Q–R–O' with the
/// shelf {Q, R, P} as coupler, and a massless duplicate (aOQ {O, Qa}, aOR {O', Ra},
/// aShelf {Qa, Ra}) whose shelf carries a guide along Q→P holding the pin P of the shelf.
/// Links: OQ, OR, shelf, aOQ, aOR, aShelf. Joints: O, O', Q, R (original), Oa, O'a, Qa, Ra
/// (alias, revolute), guideP slot (aShelf carries the line, P on shelf). Actuators:
///   aliasMotor angle at Oa → crank{aOQ}; RRR{aOR, aShelf}; generic{OQ, OR, shelf}
///   motor      angle at O  → crank{OQ}; RRR{OR, shelf}; generic{aOQ, aOR, aShelf}
///   hand       force on the shelf at P normal to QP → generic{OQ, OR, shelf}; ...
inline MechanismBuilder foldingShelf()
{
    MechanismBuilder b("folding shelf with alias");
    b.point("O", 0, 0).point("O'", 0.4, 0).point("Q", 0.1, 0.6).point("R", 0.5, 0.45).point("P", 1.1, 0.8);
    b.point("Qa", 0.1, 0.6).point("Ra", 0.5, 0.45);
    b.ground({"O", "O'"});
    b.link("OQ", {"O", "Q"}).link("OR", {"O'", "R"}).link("shelf", {"Q", "P", "R"}, 3.0);
    b.link("aOQ", {"O", "Qa"}).link("aOR", {"O'", "Ra"}).link("aShelf", {"Qa", "Ra"});
    b.revolute("O", "ground", "OQ").revolute("O'", "ground", "OR").revolute("Q", "OQ", "shelf");
    b.revolute("R", "OR", "shelf");
    b.joint("Oa", JointType::revolute, "ground", "aOQ", "O", Vec2(1, 0));
    b.joint("O'a", JointType::revolute, "ground", "aOR", "O'", Vec2(1, 0));
    b.revolute("Qa", "aOQ", "aShelf").revolute("Ra", "aOR", "aShelf");
    b.slot("guideP", "aShelf", "shelf", "P", 1.0, 0.2);
    b.angle("aliasMotor", "Oa").angle("motor", "O").forceAlong("hand", "shelf", "P", "Q", "P", true);
    const double start = std::atan2(0.6, 0.1);
    b.drive("aliasMotor", start, start - 0.8, 11, -0.5);
    return b;
}

/// Inverted slider-crank (RPR dyad). Links: crank {O2, A}, block {A}, arm {O4, K}.
/// Joints: O2, A, O4 revolute; slide prismatic arm–block at A along O4→A. Actuators:
///   motor    angle at O2 → crank{crank}; RPR{block, arm}
///   armMotor angle at O4 → crank{arm}; RRP{crank, block}
inline MechanismBuilder invertedSliderCrank()
{
    MechanismBuilder b("inverted slider-crank");
    b.point("O2", 0, 0).point("A", 0.3, 0.25).point("O4", 1.0, 0).point("K", -0.05, 0.375);
    b.ground({"O2", "O4"});
    b.link("crank", {"O2", "A"}, 0.5).link("block", {"A"}, 0.2).link("arm", {"O4", "K"}, 1.0);
    b.revolute("O2", "ground", "crank").revolute("A", "crank", "block").revolute("O4", "ground", "arm");
    b.prismatic("slide", "arm", "block", "A", -0.7, 0.25);
    b.angle("motor", "O2").angle("armMotor", "O4");
    const double start = std::atan2(0.25, 0.3);
    b.drive("motor", start, start + kTurn, 37, 5.0);
    return b;
}

/// Scotch yoke (RPP dyad). Links: crank {O, A}, block {A}, yoke {Y}. Joints: O, A
/// revolute; vertical prismatic yoke–block at A along y; horizontal prismatic ground–yoke
/// at Y along x. Actuators:
///   motor angle at O            → crank{crank}; RPP{block, yoke}
///   push  slide of horizontal   → slider{yoke}; RRP{crank, block}
inline MechanismBuilder scotchYoke()
{
    MechanismBuilder b("Scotch yoke");
    b.point("O", 0, 0).point("A", 0.3, 0.2).point("Y", 0.3, -0.3);
    b.ground({"O"});
    b.link("crank", {"O", "A"}, 0.5).link("block", {"A"}, 0.1).link("yoke", {"Y"}, 2.0);
    b.revolute("O", "ground", "crank").revolute("A", "crank", "block");
    b.prismatic("vertical", "yoke", "block", "A", 0, 1).prismatic("horizontal", "ground", "yoke", "Y", 1, 0);
    b.angle("motor", "O").slide("push", "horizontal");
    const double start = std::atan2(0.2, 0.3);
    b.drive("motor", start, start + kTurn, 37, 5.0);
    return b;
}

/// PRP dyad on a crank: slider1 runs along a line fixed in the crank, slider2 along
/// ground's x axis, a pin B between them. Links: crank {O, K}, slider1 {B}, slider2 {B}.
/// Joints: O, B revolute; onCrank prismatic crank–slider1 at B along (1, 1); onGround
/// prismatic ground–slider2 at B along x. Actuators:
///   motor angle at O → crank{crank}; PRP{slider1, slider2}
inline MechanismBuilder prpOnCrank()
{
    MechanismBuilder b("PRP on a crank");
    b.point("O", 0, 0).point("K", 0.3, 0.3).point("B", 0.6, 0.6);
    b.ground({"O"});
    b.link("crank", {"O", "K"}, 0.5).link("slider1", {"B"}, 0.2).link("slider2", {"B"}, 0.5);
    b.revolute("O", "ground", "crank").revolute("B", "slider1", "slider2");
    b.prismatic("onCrank", "crank", "slider1", "B", 1, 1).prismatic("onGround", "ground", "slider2", "B", 1, 0);
    b.angle("motor", "O");
    b.drive("motor", std::numbers::pi / 4, std::numbers::pi / 4 + 0.5, 11, 1.0);
    return b;
}

/// One decomposable test case: a mechanism and an actuator set that makes it determinate.
struct Case {
    std::string name;  ///< "four-bar/motor"
    std::function<MechanismBuilder()> make;
    std::vector<std::string> actuators;
};

/// Every mechanism above with every actuator set that decomposes without error.
inline std::vector<Case> cases()
{
    std::vector<Case> all;
    const auto add = [&](const std::string& mechanism, std::function<MechanismBuilder()> make,
                         std::vector<std::vector<std::string>> sets) {
        for (auto& set : sets) {
            std::string name = mechanism + "/";
            for (std::size_t k = 0; k < set.size(); ++k) name += (k ? "+" : "") + set[k];
            all.push_back(Case{name, make, set});
        }
    };
    add("four-bar", fourBar, {{"motor"}, {"cylinder"}, {"tilt"}, {"hand"}, {"shaft"}, {"relative"}, {"push"}});
    add("four-bar-cylinder", fourBarTwoBodyCylinder, {{"ram"}, {"motor"}});
    add("slider-crank", sliderCrank, {{"motor"}, {"piston"}});
    add("stephenson-III", stephensonIII, {{"motor"}, {"tilt3"}, {"tilt5"}, {"ram"}, {"thrust"}});
    add("ping-pong", pingPongTable, {{"tilt"}, {"hand"}});
    add("watt-II", wattII, {{"motor"}, {"motor6"}});
    add("crank-tree", crankTree, {{"motor"}, {"motor2"}});
    add("quick-return", quickReturn, {{"motor"}, {"leverMotor"}});
    add("triad", triadMechanism, {{"motor"}, {"tilt"}});
    add("five-bar", fiveBar, {{"m1", "m4"}});
    add("folding-shelf", foldingShelf, {{"aliasMotor"}, {"motor"}, {"hand"}});
    add("inverted-slider-crank", invertedSliderCrank, {{"motor"}, {"armMotor"}});
    add("scotch-yoke", scotchYoke, {{"motor"}, {"push"}});
    add("prp", prpOnCrank, {{"motor"}});
    return all;
}

/// The spec with its joints reordered: new joint k is old joint order[k]. Actuators that
/// name a joint are remapped, so the mechanism is the same.
inline MechanismSpec permuteJoints(const MechanismSpec& spec, const std::vector<std::uint32_t>& order)
{
    MechanismSpec permuted = spec;
    std::vector<std::uint32_t> newIndex(spec.joints.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) {
        permuted.joints[k] = spec.joints[order[k]];
        newIndex[order[k]] = k;
    }
    for (Actuator& a : permuted.actuators)
        if (a.type == ActuatorType::angle || a.type == ActuatorType::slide)
            a.joint = JointId{newIndex[a.joint.index()]};
    return permuted;
}

}  // namespace dyad::test::mechanisms
