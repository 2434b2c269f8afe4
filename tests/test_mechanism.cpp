// The Mechanism model: Grübler–Kutzbach mobility on classic linkages (counted by hand
// from n, j1, j2 in each comment), strong ids that do not mix, and the structural checks
// of the constructor with their exact messages.
#include <doctest/doctest.h>

#include <cstdint>
#include <limits>
#include <type_traits>

#include "dyad/core/load.hpp"
#include "support/builder.hpp"

using namespace dyad;
using dyad::test::MechanismBuilder;

// ---- strong ids -------------------------------------------------------------------------

template <class A, class B>
constexpr bool mixes = std::is_convertible_v<A, B> || std::is_constructible_v<B, A> || std::is_assignable_v<B&, A>;

static_assert(!mixes<PointId, LinkId> && !mixes<LinkId, PointId>);
static_assert(!mixes<PointId, JointId> && !mixes<JointId, PointId>);
static_assert(!mixes<PointId, ActuatorId> && !mixes<ActuatorId, PointId>);
static_assert(!mixes<LinkId, JointId> && !mixes<JointId, LinkId>);
static_assert(!mixes<LinkId, ActuatorId> && !mixes<ActuatorId, LinkId>);
static_assert(!mixes<JointId, ActuatorId> && !mixes<ActuatorId, JointId>);
// No implicit conversion from or to integers (construction from an index is explicit).
static_assert(!std::is_convertible_v<std::uint32_t, PointId> && !std::is_convertible_v<int, LinkId>);
static_assert(!std::is_convertible_v<PointId, std::uint32_t> && !std::is_convertible_v<LinkId, int>);
static_assert(!std::is_convertible_v<JointId, std::size_t> && !std::is_convertible_v<ActuatorId, bool>);
static_assert(!std::is_assignable_v<JointId&, int> && !std::is_assignable_v<int&, JointId>);
static_assert(std::is_constructible_v<PointId, std::uint32_t>);  // explicit
static_assert(!std::equality_comparable_with<PointId, LinkId>);
static_assert(!std::equality_comparable_with<JointId, std::uint32_t>);
static_assert(std::equality_comparable<ActuatorId> && std::totally_ordered<LinkId>);

TEST_CASE("ids compare and hash by index within their kind")
{
    CHECK(PointId{3} == PointId{3});
    CHECK(LinkId{1} < LinkId{2});
    CHECK(kGround == LinkId{0});
    CHECK(std::hash<JointId>{}(JointId{7}) == std::hash<std::uint32_t>{}(7));
}

// ---- mobility ---------------------------------------------------------------------------

namespace {

Mechanism yaml(const std::string& text) { return loadMechanismFromString(text, "m.yaml"); }

}  // namespace

TEST_CASE("Grübler mobility of classic mechanisms")
{
    SUBCASE("four-bar: n = 4, j1 = 4 → M = 9 − 8 = 1")
    {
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
                                .drive("motor", 0, 1, 3)
                                .build();
        CHECK(m.movingLinkCount() == 3);
        CHECK(m.mobility() == 1);
    }
    SUBCASE("slider-crank (the sample): n = 4, j1 = 4 (3 R + 1 P) → M = 1")
    {
        CHECK(loadMechanism(DYAD_SAMPLES_DIR "/slider-crank.yaml").mobility() == 1);
    }
    SUBCASE("Stephenson III six-bar: n = 6, j1 = 7 → M = 15 − 14 = 1")
    {
        // Ternary links T1 (O, A, C) and T2 (D, E, F) are not adjacent; they are joined by
        // the binaries b1 (A–D), b2 (C–E) and by the path b4 (F–S) + ground (S–O): the
        // fixed link is a binary joined to only one ternary (Stephenson III).
        const Mechanism m = yaml(R"(points:
  O: [0, 0]
  A: [0.3, 0.3]
  C: [0.4, -0.1]
  D: [1.0, 0.6]
  E: [1.1, 0.1]
  F: [1.5, 0.4]
  S: [1.8, 0]
links:
  ground: {points: [O, S]}
  T1: {points: [O, A, C]}
  b1: {points: [A, D]}
  b2: {points: [C, E]}
  T2: {points: [D, E, F]}
  b4: {points: [F, S]}
joints:
  O: {type: revolute, links: [ground, T1]}
  A: {type: revolute, links: [T1, b1]}
  C: {type: revolute, links: [T1, b2]}
  D: {type: revolute, links: [b1, T2]}
  E: {type: revolute, links: [b2, T2]}
  F: {type: revolute, links: [T2, b4]}
  S: {type: revolute, links: [ground, b4]}
actuators: {motor: {type: angle, joint: S}}
motion: {by: motor, from: 100 deg}
)");
        CHECK(m.movingLinkCount() == 5);
        CHECK(m.joints().size() == 7);
        CHECK(m.mobility() == 1);
    }
    SUBCASE("Watt II six-bar: two four-bars in series, n = 6, j1 = 7 → M = 1")
    {
        // Ground (O, R, S) and the rocker (R, Q, T) are the two ternaries, adjacent at R.
        const Mechanism m = yaml(R"(points:
  O: [0, 0]
  P: [0.2, 0.3]
  Q: [0.9, 0.55]
  R: [1.0, 0]
  T: [1.3, 0.6]
  U: [1.9, 0.7]
  S: [2.0, 0]
links:
  ground: {points: [O, R, S]}
  crank: {points: [O, P]}
  coupler: {points: [P, Q]}
  rocker: {points: [R, Q, T]}
  coupler2: {points: [T, U]}
  rocker2: {points: [S, U]}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
  T: {type: revolute, links: [rocker, coupler2]}
  U: {type: revolute, links: [coupler2, rocker2]}
  S: {type: revolute, links: [ground, rocker2]}
actuators: {motor: {type: angle, joint: O}}
motion: {by: motor, from: 56 deg}
)");
        CHECK(m.mobility() == 1);
    }
    SUBCASE("five-bar: n = 5, j1 = 5 → M = 12 − 10 = 2, driven by two motors")
    {
        const Mechanism m = yaml(R"(points: {O: [0, 0], A: [0, 0.3], B: [0.5, 0.6], C: [1, 0.3], S: [1, 0]}
links:
  ground: {points: [O, S]}
  left: {points: [O, A]}
  upperLeft: {points: [A, B]}
  upperRight: {points: [B, C]}
  right: {points: [S, C]}
joints:
  O: {type: revolute, links: [ground, left]}
  A: {type: revolute, links: [left, upperLeft]}
  B: {type: revolute, links: [upperLeft, upperRight]}
  C: {type: revolute, links: [upperRight, right]}
  S: {type: revolute, links: [ground, right]}
actuators:
  m1: {type: angle, joint: O}
  m2: {type: angle, joint: S}
motion:
  steps: 3
  drivers:
    - {by: m1, from: 90 deg, to: 100 deg}
    - {by: m2, from: 90 deg, to: 80 deg}
)");
        CHECK(m.mobility() == 2);
        CHECK(m.motion().drivers.size() == 2);
    }
    SUBCASE("parallelogram with an extra parallel bar: n = 5, j1 = 6 → M = 0 by count (it moves)")
    {
        const Mechanism m = MechanismBuilder("parallelogram")
                                .point("O", 0, 0)
                                .point("A", 0, 1)
                                .point("S", 1, 0)
                                .point("C", 1, 1)
                                .point("R", 2, 0)
                                .point("B", 2, 1)
                                .ground({"O", "S", "R"})
                                .link("crank", {"O", "A"})
                                .link("coupler", {"A", "C", "B"})
                                .link("rocker", {"R", "B"})
                                .link("extra", {"S", "C"})
                                .revolute("O", "ground", "crank")
                                .revolute("A", "crank", "coupler")
                                .revolute("B", "coupler", "rocker")
                                .revolute("R", "ground", "rocker")
                                .revolute("S", "ground", "extra")
                                .revolute("C", "extra", "coupler")
                                .angle("motor", "O")
                                .drive("motor", 1.5, 1.6, 2)
                                .build();
        CHECK(m.mobility() == 0);
    }
    SUBCASE("quick-return with a pin in a slot: n = 3, j1 = 2, j2 = 1 → M = 6 − 4 − 1 = 1")
    {
        // The crank's pin P slides in a slot along the rocker R→T (P drawn on that line).
        const Mechanism m = yaml(R"(points: {R: [0, 0], O: [0, 0.3], P: [0.1, 0.3], T: [0.2, 0.6]}
links:
  ground: {points: [O, R]}
  crank: {points: [O, P]}
  rocker: {points: [R, T]}
joints:
  O: {type: revolute, links: [ground, crank]}
  R: {type: revolute, links: [ground, rocker]}
  pin: {type: slot, links: [rocker, crank], at: P, axis: [1, 3]}
actuators: {motor: {type: angle, joint: O}}
motion: {by: motor, from: 0, to: 360 deg, steps: 37}
)");
        CHECK(m.mobility() == 1);
    }
    SUBCASE("four-bar with a two-body hydraulic cylinder: n = 6, j1 = 7 → M = 15 − 14 = 1")
    {
        // Barrel pinned to ground at A, rod pinned to the crank at P,
        // barrel and rod joined by a prismatic joint along A→P.
        const Mechanism m = yaml(R"(points:
  O: [0, 0]
  P: [0.2, 0.3]
  Q: [0.9, 0.55]
  R: [1.0, 0]
  A: [0.5, -0.2]
  C: [0.38, -0.0]
  D: [0.32, 0.1]
links:
  ground: {points: [O, R, A]}
  crank: {points: [O, P]}
  coupler: {points: [P, Q]}
  rocker: {points: [R, Q]}
  barrel: {points: [A, C]}
  rod: {points: [D, P]}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
  A: {type: revolute, links: [ground, barrel]}
  rodEnd: {type: revolute, links: [crank, rod], at: P}
  piston: {type: prismatic, links: [barrel, rod], at: D, axis: [-0.3, 0.5]}
actuators:
  cylinder: {type: slide, joint: piston}
  motor: {type: angle, joint: O}
motion: {by: cylinder, from: 0, to: 50 mm, steps: 6}
)");
        CHECK(m.movingLinkCount() == 5);
        CHECK(m.mobility() == 1);
    }
    SUBCASE("a crank driving a triad (class III group): n = 6, j1 = 7 → M = 1")
    {
        // The triad: ternary T (E, F, H) with binaries b1 (E–G1) and b2 (F–G2) to ground and
        // b3 (H–K) to the crank.
        const Mechanism m = MechanismBuilder("triad")
                                .point("O", 0, 0)
                                .point("K", 0.2, 0.2)
                                .point("H", 0.6, 0.5)
                                .point("E", 0.9, 0.9)
                                .point("F", 1.1, 0.5)
                                .point("G1", 1.0, 1.4)
                                .point("G2", 1.6, 0.2)
                                .ground({"O", "G1", "G2"})
                                .link("crank", {"O", "K"})
                                .link("b3", {"K", "H"})
                                .link("T", {"E", "F", "H"})
                                .link("b1", {"E", "G1"})
                                .link("b2", {"F", "G2"})
                                .revolute("O", "ground", "crank")
                                .revolute("K", "crank", "b3")
                                .revolute("H", "b3", "T")
                                .revolute("E", "T", "b1")
                                .revolute("F", "T", "b2")
                                .revolute("G1", "ground", "b1")
                                .revolute("G2", "ground", "b2")
                                .angle("motor", "O")
                                .drive("motor", 0.7, 0.8, 2)
                                .build();
        CHECK(m.mobility() == 1);
    }
    SUBCASE("a slider on a rotating guide and a prismatic pair: n = 4, j1 = 4 → M = 1")
    {
        // Inverted slider-crank: the block B slides on the rocker's line (prismatic).
        const Mechanism m = MechanismBuilder("inverted slider-crank")
                                .point("O", 0, 0)
                                .point("P", 0.2, 0.2)
                                .point("R", 1, 0)
                                .point("T", 0.4, 0.6)
                                .ground({"O", "R"})
                                .link("crank", {"O", "P"})
                                .link("block", {"P"})
                                .link("guide", {"R", "T"})
                                .revolute("O", "ground", "crank")
                                .revolute("P", "crank", "block")
                                .revolute("R", "ground", "guide")
                                .prismatic("slide", "guide", "block", "P", -0.6, 0.6)
                                .angle("motor", "O")
                                .drive("motor", 0, 1, 2)
                                .build();
        CHECK(m.mobility() == 1);
    }
}

// ---- constructor checks -----------------------------------------------------------------

namespace {

/// A four-bar builder to damage one piece at a time.
MechanismBuilder fourBarPoints()
{
    return std::move(MechanismBuilder("four-bar")
                         .point("O", 0, 0)
                         .point("P", 0.2, 0.3)
                         .point("Q", 0.9, 0.55)
                         .point("R", 1, 0)
                         .ground({"O", "R"}));
}

}  // namespace

TEST_CASE("structural errors of the Mechanism constructor")
{
    SUBCASE("a joint tying a link to itself")
    {
        const auto b = fourBarPoints().link("crank", {"O", "P"}).revolute("P", "crank", "crank");
        CHECK_THROWS_WITH_AS((void)b.build(), "<model>: joints.P.links: ties link 'crank' to itself", ModelError);
    }
    SUBCASE("coincident points on a link")
    {
        const auto b = fourBarPoints().point("P2", 0.2, 0.3).link("crank", {"O", "P", "P2"});
        CHECK_THROWS_WITH_AS((void)b.build(),
                             "<model>: links.crank.points[2]: points 'P' and 'P2' coincide: a link's points must be "
                             "distinct",
                             ModelError);
    }
    SUBCASE("a point listed twice")
    {
        const auto b = fourBarPoints().link("crank", {"O", "P", "O"});
        CHECK_THROWS_WITH_AS((void)b.build(), "<model>: links.crank.points[2]: point 'O' is listed twice", ModelError);
    }
    SUBCASE("a zero axis")
    {
        const auto b = fourBarPoints().link("slider", {"P"}).prismatic("guide", "ground", "slider", "P", 0, 0);
        CHECK_THROWS_WITH_AS((void)b.build(), "<model>: joints.guide.axis: must be a non-zero finite vector",
                             ModelError);
    }
    SUBCASE("bad masses")
    {
        CHECK_THROWS_WITH_AS((void)fourBarPoints().link("crank", {"O", "P"}).mass(0.0, 0.1, 0.1, 0.0).build(),
                             "<model>: links.crank.mass: must be positive and finite, got 0", ModelError);
        CHECK_THROWS_WITH_AS((void)fourBarPoints().link("crank", {"O", "P"}).mass(-2.0, 0.1, 0.1, 0.0).build(),
                             "<model>: links.crank.mass: must be positive and finite, got -2", ModelError);
        CHECK_THROWS_WITH_AS((void)fourBarPoints().link("crank", {"O", "P"}).mass(1.0, 0.1, 0.1, -0.5).build(),
                             "<model>: links.crank.inertia: must be non-negative and finite, got -0.5", ModelError);
        CHECK_THROWS_WITH_AS((void)fourBarPoints()
                                 .link("crank", {"O", "P"})
                                 .mass(1.0, std::numeric_limits<double>::infinity(), 0.1, 0)
                                 .build(),
                             "<model>: links.crank.com: must be finite", ModelError);
        MechanismSpec spec = fourBarPoints().spec();
        spec.links[0].mass = MassProperties{1.0, Vec2(0, 0), 0.0};
        CHECK_THROWS_WITH_AS((void)Mechanism{spec}, "<model>: links.ground: ground cannot have a mass", ModelError);
    }
    SUBCASE("a revolute pin that is not on both links")
    {
        const auto b =
            fourBarPoints().link("crank", {"O", "P"}).link("coupler", {"Q", "R"}).revolute("P", "crank", "coupler");
        CHECK_THROWS_WITH_AS((void)b.build(), "<model>: joints.P: point 'P' is not a point of link 'coupler'",
                             ModelError);
    }
    SUBCASE("a prismatic point on the first link would weld the links")
    {
        const auto b = fourBarPoints().link("slider", {"P", "Q"}).prismatic("guide", "ground", "slider", "O", 1, 0);
        CHECK_THROWS_WITH_AS((void)b.build(),
                             "<model>: joints.guide.at: point 'O' must be a point of the second link 'slider'",
                             ModelError);
        const auto c = fourBarPoints().link("slider", {"O", "Q"}).prismatic("guide", "ground", "slider", "O", 1, 0);
        CHECK_THROWS_WITH_AS((void)c.build(),
                             "<model>: joints.guide.at: point 'O' is also a point of the first link 'ground': that "
                             "would weld the links (the first link carries the line, not the point)",
                             ModelError);
    }
    SUBCASE("actuators on the wrong kind of joint, without a line, or prescribed when they cannot be")
    {
        const auto crank = fourBarPoints().link("crank", {"O", "P"}).revolute("O", "ground", "crank");
        CHECK_THROWS_WITH_AS(
            (void)MechanismBuilder(crank).slide("ram", "O").build(),
            "<model>: actuators.ram.joint: 'O' is a revolute joint; a slide actuator needs a prismatic "
            "joint",
            ModelError);
        const auto slider = fourBarPoints().link("block", {"P"}).prismatic("guide", "ground", "block", "P", 1, 0);
        CHECK_THROWS_WITH_AS((void)MechanismBuilder(slider).angle("motor", "guide").build(),
                             "<model>: actuators.motor.joint: 'guide' is a prismatic joint; an angle actuator needs a "
                             "revolute joint",
                             ModelError);
        const auto wheel = fourBarPoints().link("wheel", {"O"}).revolute("O", "ground", "wheel");
        CHECK_THROWS_WITH_AS(
            (void)MechanismBuilder(wheel).angle("motor", "O").build(),
            "<model>: actuators.motor.joint: link 'wheel' has no line to measure the angle at joint 'O' "
            "(needs a point other than 'O', or `line:`)",
            ModelError);
        CHECK_THROWS_WITH_AS((void)MechanismBuilder(wheel).orientation("tilt", "wheel").build(),
                             "<model>: actuators.tilt.link: link 'wheel' has no line (needs two points or `line:`)",
                             ModelError);
        CHECK_THROWS_WITH_AS((void)MechanismBuilder(crank).torque("shaft", "crank").drive("shaft", 0, 1, 2).build(),
                             "<model>: motion.by: actuator 'shaft' is a torque actuator and has no coordinate to "
                             "prescribe; prescribe an angle, orientation, distance or slide",
                             ModelError);
        CHECK_THROWS_WITH_AS(
            (void)MechanismBuilder(crank).angle("motor", "O").drive("motor", 0, 1, 2).drive("motor", 0, 1, 2).build(),
            "<model>: motion.drivers[1].by: actuator 'motor' is prescribed twice", ModelError);
        CHECK_THROWS_WITH_AS((void)MechanismBuilder(crank).angle("motor", "O").drive("motor", 0, 1, 0).build(),
                             "<model>: motion.steps: must be at least 1", ModelError);
        CHECK_THROWS_WITH_AS((void)MechanismBuilder(crank).angle("motor", "O").drive("motor", 0, 1, 2'000'000).build(),
                             "<model>: motion.steps: must be at most 1000000, got 2000000", ModelError);
        CHECK_THROWS_WITH_AS((void)MechanismBuilder(crank).distance("cyl", "O", "ground", "R", "ground").build(),
                             "<model>: actuators.cyl: both points are on the same link: the distance cannot change",
                             ModelError);
    }
    SUBCASE("duplicate names and a missing ground")
    {
        CHECK_THROWS_WITH_AS((void)fourBarPoints().link("crank", {"O", "P"}).link("crank", {"P", "Q"}).build(),
                             "<model>: links.crank: duplicate name", ModelError);
        MechanismSpec spec = fourBarPoints().spec();
        spec.links[0].name = "frame";
        CHECK_THROWS_WITH_AS((void)Mechanism{spec}, "<model>: links: links[0] must be the ground link named 'ground'",
                             ModelError);
    }
    SUBCASE("a force actuator's direction is normalised")
    {
        const Mechanism m = fourBarPoints()
                                .link("crank", {"O", "P"})
                                .revolute("O", "ground", "crank")
                                .force("hand", "crank", "P", 3, 4)
                                .angle("motor", "O")
                                .build();
        CHECK(m.actuator(m.actuatorId("hand")).direction.norm() == doctest::Approx(1.0));
        MechanismSpec spec = fourBarPoints().link("crank", {"O", "P"}).spec();
        Actuator raw;
        raw.name = "push";
        raw.type = ActuatorType::force;
        raw.link = LinkId{1};
        raw.at = PointId{1};
        raw.direction = Vec2(0, -5);
        spec.actuators.push_back(raw);
        const Mechanism n(spec);
        CHECK(n.actuator(n.actuatorId("push")).direction.y() == doctest::Approx(-1.0));
    }
}

TEST_CASE("look-ups by name")
{
    const Mechanism m = fourBarPoints().link("crank", {"O", "P"}).revolute("O", "ground", "crank").build();
    CHECK(m.linkId("crank") == LinkId{1});
    CHECK(m.pointId("Q") == PointId{2});
    CHECK_THROWS_WITH_AS((void)m.linkId("crank2"), "no link named 'crank2'", std::out_of_range);
    CHECK_THROWS_WITH_AS((void)m.jointId("X"), "no joint named 'X'", std::out_of_range);
    CHECK(m.lengthScale() == doctest::Approx(1.0));
}
