// The model-file loader: every field and unit of docs/model-format.md loads with the
// documented value, defaults apply, the samples load, JSON loads, and every kind of bad
// input gives its exact ModelError "file:line:column: element: problem".
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>

#include <fmt/format.h>
#include <malloc.h>

#include <optional>
#include <sstream>
#include <vector>

#include "dyad/core/load.hpp"
#include "dyad/dynamics/analysis.hpp"

using namespace dyad;
using doctest::Approx;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;

Mechanism load(const std::string& text) { return loadMechanismFromString(text, "m.yaml"); }

// A four-bar in flow style; the line numbers of the messages below refer to it.
const std::string kFourBar = R"(points:
  O: [0, 0]
  P: [0.2, 0.3]
  Q: [0.9, 0.55]
  R: [1.0, 0]
links:
  ground:  {points: [O, R]}
  crank:   {points: [O, P], mass: 1.0}
  coupler: {points: [P, Q], mass: 2.0}
  rocker:  {points: [R, Q], mass: 1.5}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  motor: {type: angle, joint: O}
motion: {by: motor, from: 30 deg, to: 390 deg, steps: 10}
)";

/// kFourBar with one piece of text replaced (which must occur exactly once).
std::string variant(const std::string& from, const std::string& to, const std::string& base = kFourBar)
{
    const std::size_t at = base.find(from);
    REQUIRE_MESSAGE(at != std::string::npos, from);
    REQUIRE_MESSAGE(base.find(from, at + 1) == std::string::npos, from);
    std::string text = base;
    text.replace(at, from.size(), to);
    return text;
}

std::string withExtra(const std::string& extra) { return kFourBar + extra; }

const Link& linkNamed(const Mechanism& m, const char* name) { return m.link(m.linkId(name)); }

// Every key of the format, with units everywhere.
const std::string kEverything = R"(name: Everything
gravity: [0.5 m/s^2, -9810 mm/s^2]
points:
  O: [0, 0]
  P: [200 mm, 30 cm]
  Q: [0.9, 0.55]
  R: [0.001 km, 0]
  A: [0.5, -0.2]
  S: [0.6, 0.1]
  T: [0.7, 0.1]
links:
  ground: {points: [O, R, A]}
  crank: {points: [O, P], mass: 1000 g}
  coupler: {points: [P, Q, S], mass: 2 kg}
  rocker: {points: [R, Q], mass: 1.5, com: [0.95, 0.3], inertia: 300 g·cm^2, line: [Q, R]}
  slider: {points: [T], mass: 0.2}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  pivot: {type: revolute, links: [ground, rocker], at: R}
  guide: {type: prismatic, links: [coupler, slider], at: T, axis: 30 deg}
  groove: {type: slot, links: [rocker, slider], at: T, axis: [0, -2]}
actuators:
  motor: {type: angle, joint: O}
  ram: {type: slide, joint: guide}
  cylinder: {type: distance, points: [A, P]}
  strut: {type: distance, points: [A, P], links: [ground, coupler]}
  tilt: {type: orientation, link: coupler}
  push: {type: force, link: crank, at: P, direction: [0, 2]}
  pull: {type: force, link: coupler, at: S, along: [P, S]}
  hand: {type: force, link: coupler, at: Q, normal_to: [P, Q]}
  angled: {type: force, link: crank, at: P, direction: 120 deg}
  shaft: {type: torque, link: crank}
motion:
  steps: 5
  drivers:
    - {by: motor, from: 30 deg, to: 90 deg, speed: 60 rpm, acceleration: 90 deg/s^2}
    - {by: ram, from: 10 mm, to: 5 cm, speed: 100 mm/s, acceleration: 1 mm/s^2}
analysis: static
loads:
  - {type: force, link: rocker, at: Q, value: [1 kN, -50 N], frame: link}
  - {type: force, link: crank, at: P, value: [0, -300 mN]}
  - {type: torque, link: rocker, value: 2 kN·m}
  - {type: torque, link: crank, value: 250 N·mm}
  - {type: spring, links: [ground, rocker], points: [A, Q], stiffness: 2 N/mm, rest_length: 400 mm, damping: 5 N·s/m}
  - {type: spring, links: [ground, crank], points: [O, P], stiffness: 1 kN/m, rest_length: 0.1}
)";

void checkVec(const Vec2& v, double x, double y)
{
    CHECK(v.x() == Approx(x));
    CHECK(v.y() == Approx(y));
}

}  // namespace

TEST_CASE("every field and unit loads with its documented value")
{
    const Mechanism m = load(kEverything);
    CHECK(m.name() == "Everything");
    CHECK(m.sourceFile() == "m.yaml");
    checkVec(m.gravity(), 0.5, -9.81);
    CHECK((m.analysis() == AnalysisMode::statics));

    REQUIRE(m.points().size() == 7);
    checkVec(m.point(m.pointId("P")).position, 0.2, 0.3);
    checkVec(m.point(m.pointId("R")).position, 1.0, 0.0);
    CHECK(toString(m.point(m.pointId("Q")).where) == "m.yaml:6:3");

    SUBCASE("links: ground first, then file order; mass properties")
    {
        REQUIRE(m.links().size() == 5);
        CHECK(m.links()[0].name == "ground");
        CHECK(m.links()[1].name == "crank");
        CHECK(m.links()[4].name == "slider");
        CHECK(m.links()[0].points.size() == 3);
        CHECK_FALSE(m.links()[0].mass.has_value());
        CHECK(toString(m.links()[0].where) == "m.yaml:12:3");
        CHECK(toString(linkNamed(m, "coupler").where) == "m.yaml:14:3");

        // crank: 1000 g uniform bar O-P: COM at the midpoint, I = m L²/12 with L² = 0.13.
        const MassProperties crank = *linkNamed(m, "crank").mass;
        CHECK(crank.mass == Approx(1.0));
        checkVec(crank.com, 0.1, 0.15);
        CHECK(crank.inertia == Approx(0.13 / 12.0));

        // coupler: uniform triangle P, Q, S: centroid = mean of the corners,
        // polar moment about it = m (a² + b² + c²) / 36 with the side lengths a, b, c.
        const MassProperties coupler = *linkNamed(m, "coupler").mass;
        checkVec(coupler.com, (0.2 + 0.9 + 0.6) / 3.0, (0.3 + 0.55 + 0.1) / 3.0);
        const double sides = (0.7 * 0.7 + 0.25 * 0.25) + (0.3 * 0.3 + 0.45 * 0.45) + (0.4 * 0.4 + 0.2 * 0.2);
        CHECK(coupler.inertia == Approx(2.0 * sides / 36.0));

        // rocker: explicit COM and inertia (300 g·cm² = 3e-5 kg·m²), line Q→R.
        const Link& rocker = linkNamed(m, "rocker");
        checkVec(rocker.mass->com, 0.95, 0.3);
        CHECK(rocker.mass->inertia == Approx(3e-5));
        REQUIRE(rocker.line.has_value());
        CHECK((*rocker.line)[0] == m.pointId("Q"));
        CHECK(rocker.theta0 == Approx(std::atan2(-0.55, 0.1)));
        CHECK(linkNamed(m, "crank").theta0 == Approx(std::atan2(0.3, 0.2)));
        checkVec(rocker.origin, 1.0, 0.0);

        // slider: a single point with a mass is a point mass.
        const MassProperties slider = *linkNamed(m, "slider").mass;
        CHECK(slider.mass == Approx(0.2));
        checkVec(slider.com, 0.7, 0.1);
        CHECK(slider.inertia == 0.0);
    }

    SUBCASE("joints: types, default and explicit 'at', axes as angles or vectors")
    {
        REQUIRE(m.joints().size() == 6);
        const Joint& o = m.joint(m.jointId("O"));
        CHECK((o.type == JointType::revolute));
        CHECK(o.at == m.pointId("O"));
        CHECK(o.links[0] == kGround);
        CHECK(o.links[1] == m.linkId("crank"));
        CHECK(toString(o.where) == "m.yaml:18:3");
        CHECK(m.joint(m.jointId("pivot")).at == m.pointId("R"));
        const Joint& guide = m.joint(m.jointId("guide"));
        CHECK((guide.type == JointType::prismatic));
        checkVec(guide.axis, std::sqrt(3.0) / 2.0, 0.5);
        const Joint& groove = m.joint(m.jointId("groove"));
        CHECK((groove.type == JointType::slot));
        checkVec(groove.axis, 0.0, -1.0);  // normalised
        CHECK(m.mobility() == 1);
    }

    SUBCASE("actuators of every type")
    {
        REQUIRE(m.actuators().size() == 10);
        const Actuator& motor = m.actuator(m.actuatorId("motor"));
        CHECK((motor.type == ActuatorType::angle));
        CHECK(motor.joint == m.jointId("O"));
        CHECK(toString(motor.where) == "m.yaml:25:3");
        CHECK((m.actuator(m.actuatorId("ram")).type == ActuatorType::slide));
        CHECK(m.actuator(m.actuatorId("ram")).joint == m.jointId("guide"));

        // Default links of a distance actuator: the first link in file order (ground first)
        // listing each point: A → ground, P → crank (listed before coupler).
        const Actuator& cylinder = m.actuator(m.actuatorId("cylinder"));
        CHECK((cylinder.type == ActuatorType::distance));
        CHECK(cylinder.points[0] == m.pointId("A"));
        CHECK(cylinder.points[1] == m.pointId("P"));
        CHECK(cylinder.links[0] == kGround);
        CHECK(cylinder.links[1] == m.linkId("crank"));
        CHECK(m.actuator(m.actuatorId("strut")).links[1] == m.linkId("coupler"));

        CHECK((m.actuator(m.actuatorId("tilt")).type == ActuatorType::orientation));
        CHECK(m.actuator(m.actuatorId("tilt")).link == m.linkId("coupler"));

        const Actuator& push = m.actuator(m.actuatorId("push"));
        CHECK((push.type == ActuatorType::force));
        CHECK((push.directionMode == DirectionMode::fixed));
        CHECK(push.at == m.pointId("P"));
        checkVec(push.direction, 0.0, 1.0);  // normalised
        checkVec(m.actuator(m.actuatorId("angled")).direction, -0.5, std::sqrt(3.0) / 2.0);
        const Actuator& pull = m.actuator(m.actuatorId("pull"));
        CHECK((pull.directionMode == DirectionMode::along));
        CHECK(pull.points[0] == m.pointId("P"));
        CHECK(pull.points[1] == m.pointId("S"));
        CHECK((m.actuator(m.actuatorId("hand")).directionMode == DirectionMode::normalTo));
        CHECK((m.actuator(m.actuatorId("shaft")).type == ActuatorType::torque));
        CHECK(m.actuator(m.actuatorId("shaft")).link == m.linkId("crank"));
    }

    SUBCASE("motion with several drivers, in the units of each actuator")
    {
        const Motion& motion = m.motion();
        CHECK(motion.steps == 5);
        REQUIRE(motion.drivers.size() == 2);
        const Driver& motor = motion.drivers[0];
        CHECK(motor.actuator == m.actuatorId("motor"));
        CHECK(motor.from == Approx(kPi / 6));
        CHECK(motor.to == Approx(kPi / 2));
        CHECK(motor.speed == Approx(2 * kPi));  // 60 rpm
        CHECK(motor.acceleration == Approx(kPi / 2));
        CHECK(toString(motor.where) == "m.yaml:38:12");
        const Driver& ram = motion.drivers[1];
        CHECK(ram.from == Approx(0.01));
        CHECK(ram.to == Approx(0.05));
        CHECK(ram.speed == Approx(0.1));
        CHECK(ram.acceleration == Approx(0.001));
        CHECK(motion.coordinate(1, 2) == Approx(0.03));
        CHECK(toString(motion.where) == "m.yaml:36:3");
    }

    SUBCASE("loads")
    {
        REQUIRE(m.loads().size() == 6);
        const Load& force = m.loads()[0];
        CHECK((force.type == LoadType::force));
        CHECK(force.link == m.linkId("rocker"));
        CHECK(force.at == m.pointId("Q"));
        checkVec(force.value, 1000.0, -50.0);
        CHECK(force.followsLink);
        CHECK(toString(force.where) == "m.yaml:42:5");
        checkVec(m.loads()[1].value, 0.0, -0.3);
        CHECK_FALSE(m.loads()[1].followsLink);  // frame: ground by default
        CHECK((m.loads()[2].type == LoadType::torque));
        CHECK(m.loads()[2].torque == Approx(2000.0));
        CHECK(m.loads()[3].torque == Approx(0.25));
        const Load& spring = m.loads()[4];
        CHECK((spring.type == LoadType::spring));
        CHECK(spring.links[0] == kGround);
        CHECK(spring.links[1] == m.linkId("rocker"));
        CHECK(spring.points[0] == m.pointId("A"));
        CHECK(spring.points[1] == m.pointId("Q"));
        CHECK(spring.stiffness == Approx(2000.0));
        CHECK(spring.restLength == Approx(0.4));
        CHECK(spring.damping == Approx(5.0));
        CHECK(m.loads()[5].stiffness == Approx(1000.0));
        CHECK(m.loads()[5].damping == 0.0);
    }
}

TEST_CASE("defaults")
{
    const std::string minimal = R"(points: {O: [0, 0], P: [0, 1]}
links: {ground: {points: [O]}, crank: {points: [O, P]}}
joints: {O: {type: revolute, links: [ground, crank]}}
actuators: {motor: {type: angle, joint: O}}
motion: {by: motor, from: 1.5}
)";
    const Mechanism m = loadMechanismFromString(minimal, "some/dir/lever.yaml");
    CHECK(m.name() == "lever");  // the file's stem
    checkVec(m.gravity(), 0.0, -9.81);
    CHECK((m.analysis() == AnalysisMode::kinetostatic));
    CHECK(m.links().size() == 2);
    CHECK_FALSE(m.links()[1].mass.has_value());
    CHECK(m.motion().steps == 1);
    REQUIRE(m.motion().drivers.size() == 1);
    CHECK(m.motion().drivers[0].from == 1.5);
    CHECK(m.motion().drivers[0].to == 1.5);
    CHECK(m.motion().drivers[0].speed == 0.0);
    CHECK(m.motion().drivers[0].acceleration == 0.0);
    CHECK(m.loads().empty());
    CHECK(loadMechanismFromString(minimal).name() == "<string>");
    CHECK(load(minimal + "loads:\n").loads().empty());

    // Ground exists without being listed (here nothing is attached to it).
    const Mechanism floating = load(R"(points: {O: [0, 0], P: [0, 1], Q: [1, 1]}
links: {a: {points: [O, P]}, b: {points: [P, Q]}}
joints: {P: {type: revolute, links: [a, b]}}
actuators: {bend: {type: angle, joint: P}}
motion: {by: bend, from: 0}
)");
    REQUIRE(floating.links().size() == 3);
    CHECK(floating.links()[0].name == "ground");
    CHECK(floating.links()[0].points.empty());
    CHECK(toString(floating.links()[0].where) == "m.yaml:2:8");
}

TEST_CASE("uniform plates and their degenerate cases")
{
    const auto plate = [](const std::string& points, const std::string& list) {
        const std::string text = "points: {" + points + "}\nlinks:\n  ground: {points: [O]}\n  body: {points: [" +
                                 list +
                                 "], mass: 4}\njoints: {O: {type: revolute, links: [ground, body]}}\n"
                                 "actuators: {motor: {type: angle, joint: O}}\nmotion: {by: motor, from: 0}\n";
        return *linkNamed(load(text), "body").mass;
    };
    SUBCASE("a rectangle, either way round: I = m (w² + h²) / 12")
    {
        const std::string corners = "O: [0, 0], B: [0.4, 0], C: [0.4, 0.2], D: [0, 0.2]";
        for (const char* order : {"O, B, C, D", "O, D, C, B", "C, D, O, B"}) {
            CAPTURE(order);
            const MassProperties p = plate(corners, order);
            checkVec(p.com, 0.2, 0.1);
            CHECK(p.inertia == Approx(4.0 * (0.16 + 0.04) / 12.0));
        }
    }
    SUBCASE("a non-convex L, checked as two rectangles by the parallel-axis theorem")
    {
        // [0,2]×[0,1] and [0,1]×[1,3], 2 kg each: centroid (0.75, 1.25);
        // each: I = 2 (1² + 2²)/12 about its own centre, offset² = 0.25² + 0.75².
        const MassProperties p =
            plate("O: [0, 0], B: [2, 0], C: [2, 1], D: [1, 1], E: [1, 3], F: [0, 3]", "O, B, C, D, E, F");
        checkVec(p.com, 0.75, 1.25);
        CHECK(p.inertia == Approx(2 * (2.0 * 5.0 / 12.0 + 2.0 * (0.0625 + 0.5625))));
    }
    SUBCASE("collinear points: a bar between the two farthest")
    {
        const MassProperties p = plate("O: [0, 0], B: [0.5, 0], C: [2, 0]", "B, O, C");
        checkVec(p.com, 1.0, 0.0);
        CHECK(p.inertia == Approx(4.0 * 4.0 / 12.0));
        const MassProperties q = plate("O: [0, 0], B: [1, 1], C: [3, 3], D: [2, 2]", "O, C, B, D");
        checkVec(q.com, 1.5, 1.5);
        CHECK(q.inertia == Approx(4.0 * 18.0 / 12.0));
    }
    SUBCASE("a crossed outline is rejected")
    {
        const std::string text = R"(points: {O: [0, 0], B: [1, 1], C: [1, 0], D: [0, 1]}
links:
  ground: {points: [O]}
  body: {points: [O, B, C, D], mass: 4}
joints: {O: {type: revolute, links: [ground, body]}}
actuators: {motor: {type: angle, joint: O}}
motion: {by: motor, from: 0}
)";
        CHECK_THROWS_WITH_AS((void)load(text),
                             "m.yaml:4:18: links.body.points: for a uniform plate the points, in file order, must "
                             "outline a simple polygon, but edges O-B and C-D cross (list them around the outline, or "
                             "give com and inertia)",
                             ModelError);
    }
}

TEST_CASE("the samples load")
{
    SUBCASE("fourbar.yaml")
    {
        const Mechanism m = loadMechanism(DYAD_SAMPLES_DIR "/fourbar.yaml");
        CHECK(m.name() == "Four-bar driven at the crank (paper Fig. 2)");
        CHECK(m.links().size() == 4);
        CHECK(m.joints().size() == 4);
        CHECK(m.actuators().size() == 2);
        CHECK(m.mobility() == 1);
        REQUIRE(m.motion().drivers.size() == 1);
        CHECK(m.motion().drivers[0].actuator == m.actuatorId("motor"));
        CHECK(m.motion().steps > 1);
        CHECK(m.motion().drivers[0].from < m.motion().drivers[0].to);
        CHECK(m.loads().size() == 2);
        CHECK(m.actuator(m.actuatorId("cylinder")).links[1] == m.linkId("crank"));
        CHECK(linkNamed(m, "rocker").mass->inertia == Approx(0.03));
    }
    SUBCASE("slider-crank.yaml")
    {
        const Mechanism m = loadMechanism(DYAD_SAMPLES_DIR "/slider-crank.yaml");
        CHECK(m.mobility() == 1);
        CHECK(m.links().size() == 4);
        const Link& crank = linkNamed(m, "crank");
        const Link& rod = linkNamed(m, "rod");
        CHECK((m.point(crank.points[1]).position - m.point(crank.points[0]).position).norm() == Approx(0.1));
        CHECK((m.point(rod.points[1]).position - m.point(rod.points[0]).position).norm() == Approx(0.35).epsilon(1e-6));
        CHECK(linkNamed(m, "piston").mass->mass == Approx(0.8));
        const Joint& guide = m.joint(m.jointId("guide"));
        CHECK((guide.type == JointType::prismatic));
        checkVec(guide.axis, 1.0, 0.0);
        CHECK((m.actuator(m.actuatorId("motor")).type == ActuatorType::angle));
        CHECK((m.actuator(m.actuatorId("ram")).type == ActuatorType::slide));
        CHECK(m.motion().drivers[0].actuator == m.actuatorId("motor"));
        CHECK(m.motion().drivers[0].to - m.motion().drivers[0].from == Approx(2 * kPi));
        CHECK(m.motion().drivers[0].speed == 10.0);
        CHECK((m.analysis() == AnalysisMode::kinetostatic));
        REQUIRE(m.loads().size() == 1);
        checkVec(m.loads()[0].value, -1000.0, 0.0);
    }
}

TEST_CASE("JSON loads")
{
    const std::string json = R"({
  "name": "four-bar in JSON",
  "points": {"O": [0, 0], "P": ["200 mm", 0.3], "Q": [0.9, 0.55], "R": [1, 0]},
  "links": {
    "ground": {"points": ["O", "R"]},
    "crank": {"points": ["O", "P"], "mass": 1},
    "coupler": {"points": ["P", "Q"], "mass": "2 kg"},
    "rocker": {"points": ["R", "Q"]}
  },
  "joints": {
    "O": {"type": "revolute", "links": ["ground", "crank"]},
    "P": {"type": "revolute", "links": ["crank", "coupler"]},
    "Q": {"type": "revolute", "links": ["coupler", "rocker"]},
    "R": {"type": "revolute", "links": ["ground", "rocker"]}
  },
  "actuators": {"motor": {"type": "angle", "joint": "O"}},
  "motion": {"by": "motor", "from": "30 deg", "to": "390 deg", "steps": 13, "speed": "10 rad/s"},
  "loads": [{"type": "torque", "link": "rocker", "value": 5}]
})";
    const Mechanism m = loadMechanismFromString(json, "m.json");
    CHECK(m.name() == "four-bar in JSON");
    checkVec(m.point(m.pointId("P")).position, 0.2, 0.3);
    CHECK(linkNamed(m, "coupler").mass->mass == 2.0);
    CHECK(m.motion().steps == 13);
    CHECK(m.motion().drivers[0].to == Approx(390 * kPi / 180));
    CHECK(m.loads()[0].torque == 5.0);
    CHECK(m.mobility() == 1);

    CHECK_THROWS_WITH_AS(
        (void)loadMechanismFromString(R"({"points": {"O": [0, 0]}, "links": {"crank": {"mas": 1}}})", "m.json"),
        "m.json:1:47: links.crank: unknown key 'mas' (did you mean 'mass'?)", ModelError);
}

TEST_CASE("files: missing, directories, names from the stem")
{
    CHECK_THROWS_WITH_AS((void)loadMechanism("/nonexistent/model.yaml"),
                         "/nonexistent/model.yaml: cannot open file (no such file)", ModelError);
    CHECK_THROWS_WITH_AS((void)loadMechanism(DYAD_SAMPLES_DIR),
                         DYAD_SAMPLES_DIR ": cannot open file (it is a directory)", ModelError);
    const std::filesystem::path path = std::filesystem::temp_directory_path() / "dyad-test-load-crank.yaml";
    {
        std::ofstream out(path);
        out << variant("mass: 2.0", "mass: 2.0 kg");
    }
    CHECK(loadMechanism(path.string()).name() == "dyad-test-load-crank");
    {
        std::ofstream out(path);
        out << variant("mass: 2.0", "mass: 2.0 kgs");
    }
    CHECK_THROWS_WITH_AS(
        (void)loadMechanism(path.string()),
        (path.string() + ":9:35: links.coupler.mass: unknown unit 'kgs' in '2.0 kgs' (expected a mass: "
                         "kg or g; did you mean 'kg'?)")
            .c_str(),
        ModelError);
    std::filesystem::remove(path);
}

TEST_CASE("unknown keys, with did-you-mean hints, at every level")
{
    CHECK_THROWS_WITH_AS((void)load(variant("mass: 1.0}", "mas: 1.0}")),
                         "m.yaml:8:29: links.crank: unknown key 'mas' (did you mean 'mass'?)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("links:\n", "lnks:\n")),
                         "m.yaml:6:1: unknown key 'lnks' (did you mean 'links'?)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("colour: red\n")),
                         "m.yaml:19:1: unknown key 'colour' (expected name, gravity, points, links, joints, actuators, "
                         "motion, analysis or loads)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("P: {type: revolute", "P: {typ: revolute")),
                         "m.yaml:13:7: joints.P: unknown key 'typ' (did you mean 'type'?)", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("{type: angle, joint: O}", "{type: angle, joint: O, speed: 3}")),
        "m.yaml:17:34: actuators.motor: unknown key 'speed' (expected type, joint, link, points, links, "
        "at, direction, along or normal_to)",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("steps: 10}", "step: 10}")),
                         "m.yaml:18:48: motion: unknown key 'step' (did you mean 'steps'?)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("loads:\n  - {type: torque, link: rocker, valeu: 5}\n")),
                         "m.yaml:20:34: loads[0]: unknown key 'valeu' (did you mean 'value'?)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("motion: {by: motor, from: 30 deg, to: 390 deg, steps: 10}",
                                            "motion: {drivers: [{by: motor, form: 1}]}")),
                         "m.yaml:18:32: motion.drivers[0]: unknown key 'form' (did you mean 'from'?)", ModelError);
}

TEST_CASE("keys that belong to another type")
{
    CHECK_THROWS_WITH_AS((void)load(variant("O: {type: revolute, links: [ground, crank]}",
                                            "O: {type: revolute, links: [ground, crank], axis: [1, 0]}")),
                         "m.yaml:12:47: joints.O: key 'axis' does not apply to a revolute joint (its keys are type, "
                         "links and at)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}", "{type: angle, link: crank}")),
                         "m.yaml:17:24: actuators.motor: key 'link' does not apply to an angle actuator (its keys are "
                         "type and joint)",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(withExtra("loads:\n  - {type: torque, link: rocker, value: 5, at: Q}\n")),
        "m.yaml:20:44: loads[0]: key 'at' does not apply to a torque load (its keys are type, link and "
        "value)",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("motion: {by: motor, from: 30 deg, to: 390 deg, steps: 10}",
                                            "motion: {drivers: [{by: motor, from: 1}], from: 2}")),
                         "m.yaml:18:43: motion: key 'from' does not apply to a motion with 'drivers' (give by, from, "
                         "to, speed and acceleration in each driver)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("motion: {by: motor, from: 30 deg, to: 390 deg, steps: 10}",
                                            "motion: {by: motor, from: 30 deg, drivers: []}")),
                         "m.yaml:18:10: motion: give either 'by' (one driver) or 'drivers' (a list, one per degree of "
                         "freedom), not both",
                         ModelError);
}

TEST_CASE("unknown references and type values")
{
    CHECK_THROWS_WITH_AS((void)load(variant("[coupler, rocker]", "[coupler, rocker2]")),
                         "m.yaml:14:40: joints.Q.links[1]: unknown link 'rocker2' (did you mean 'rocker'?)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("links: [crank, coupler]}", "links: [crank, coupler], at: X}")),
                         "m.yaml:13:52: joints.P.at: unknown point 'X' (expected 'O', 'P', 'Q' or 'R')", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{points: [P, Q], mass: 2.0}", "{points: [P, Qq], mass: 2.0}")),
                         "m.yaml:9:25: links.coupler.points[1]: unknown point 'Qq' (did you mean 'Q'?)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("joint: O}", "joint: Oo}")),
                         "m.yaml:17:31: actuators.motor.joint: unknown joint 'Oo' (did you mean 'O'?)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("by: motor", "by: motr")),
                         "m.yaml:18:14: motion.by: unknown actuator 'motr' (did you mean 'motor'?)", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("P: {type: revolute", "P2: {type: revolute")),
        "m.yaml:13:3: joints.P2: unknown point 'P2' (did you mean 'P'?); a joint stands at the point of "
        "its name unless 'at:' names one",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("O: {type: revolute,", "O: {type: revolut,")),
                         "m.yaml:12:13: joints.O.type: unknown joint type 'revolut' (expected revolute, prismatic or "
                         "slot; did you mean 'revolute'?)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}", "{type: angel, joint: O}")),
                         "m.yaml:17:17: actuators.motor.type: unknown actuator type 'angel' (expected angle, "
                         "orientation, distance, slide, force or torque; did you mean 'angle'?)",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(withExtra("loads:\n  - {type: sprung}\n")),
        "m.yaml:20:12: loads[0].type: unknown load type 'sprung' (expected force, torque or spring; did "
        "you mean 'spring'?)",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("analysis: kinetic\n")),
                         "m.yaml:19:11: analysis: unknown analysis 'kinetic' (expected kinematic, static or "
                         "kinetostatic; did you mean 'kinematic'?)",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(withExtra("loads:\n  - {type: force, link: rocker, at: Q, value: [0, -5], frame: world}\n")),
        "m.yaml:20:63: loads[0].frame: unknown frame 'world' (expected ground or link)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}", "{type: distance, points: [O, X]}")),
                         "m.yaml:17:39: actuators.motor.points[1]: unknown point 'X' (expected 'O', 'P', 'Q' or 'R')",
                         ModelError);
}

TEST_CASE("duplicate keys are rejected")
{
    CHECK_THROWS_WITH_AS((void)load(variant("  R: [1.0, 0]\n", "  R: [1.0, 0]\n  P: [1, 1]\n")),
                         "m.yaml:6:3: points: duplicate key 'P' (first given at line 3, column 3)", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("ground:  {points: [O, R]}", "ground:  {points: [O, R]}\n  crank: {points: [O]}")),
        "m.yaml:9:3: links: duplicate key 'crank' (first given at line 8, column 3)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("mass: 1.0}", "mass: 1.0, mass: 2}")),
                         "m.yaml:8:40: links.crank: duplicate key 'mass' (first given at line 8, column 29)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("motion: {by: motor, from: 0}\n")),
                         "m.yaml:19:1: duplicate key 'motion' (first given at line 18, column 1)", ModelError);
}

TEST_CASE("missing sections and keys")
{
    CHECK_THROWS_WITH_AS((void)load(variant("motion: {by: motor, from: 30 deg, to: 390 deg, steps: 10}\n", "")),
                         "m.yaml:1:1: missing section 'motion' (the prescribed motion: by, from, to, steps)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("actuators:\n  motor: {type: angle, joint: O}\n", "")),
                         "m.yaml:1:1: missing section 'actuators' (name: {type: angle, joint: J})", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("crank:   {points: [O, P], mass: 1.0}", "crank:   {mass: 1.0}")),
                         "m.yaml:8:12: links.crank: missing key 'points' (the link's points, e.g. points: [O, P])",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("P: {type: revolute, ", "P: {")),
                         "m.yaml:13:6: joints.P: missing key 'type' (revolute, prismatic or slot)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("Q: {type: revolute, links: [coupler, rocker]}",
                                            "Q: {type: slot, links: [coupler, rocker]}")),
                         "m.yaml:14:6: joints.Q: missing key 'axis' (a slot joint needs an axis: [dx, dy] or an angle)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}", "{type: angle}")),
                         "m.yaml:17:10: actuators.motor: missing key 'joint' (the revolute joint it drives)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("from: 30 deg, ", "")),
                         "m.yaml:18:9: motion: missing key 'from' (the starting angle)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("by: motor, ", "")),
                         "m.yaml:18:9: motion: missing key 'by' (the actuator whose coordinate prescribes the motion)",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(withExtra("loads:\n  - {type: spring, links: [ground, rocker], points: [O, Q], stiffness: 1}\n")),
        "m.yaml:20:5: loads[0]: missing key 'rest_length' (the unstretched length)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}", "{type: force, link: crank, at: P}")),
                         "m.yaml:17:10: actuators.motor: a force actuator needs one of 'direction', 'along' or "
                         "'normal_to'",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(
            variant("{type: angle, joint: O}", "{type: force, link: crank, at: P, direction: [0, 1], along: [O, P]}")),
        "m.yaml:17:10: actuators.motor: give only one of 'direction', 'along' and 'normal_to' (found 'direction' and "
        "'along')",
        ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("links:\n  ground:  {points: [O, R]}\n  crank:   {points: [O, P], mass: 1.0}\n"
                           "  coupler: {points: [P, Q], mass: 2.0}\n  rocker:  {points: [R, Q], mass: 1.5}\n",
                           "links: {ground: {points: [O, R]}}\n")),
        "m.yaml:6:8: links: no moving links (expected name: {points: [...]} entries)", ModelError);
}

TEST_CASE("values of the wrong form or unit")
{
    CHECK_THROWS_WITH_AS((void)load(variant("[0.2, 0.3]", "[0.2, 30 deg]")),
                         "m.yaml:3:12: points.P[1]: expected a length (m, mm, cm or km), got '30 deg' (an angle)",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("[0.2, 0.3]", "[0.2, 3 furlong]")),
        "m.yaml:3:12: points.P[1]: unknown unit 'furlong' in '3 furlong' (expected a length: m, mm, cm "
        "or km)",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("[0.2, 0.3]", "[0.2, .nan]")),
                         "m.yaml:3:12: points.P[1]: expected a finite length, got '.nan'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("[0.2, 0.3]", "[.inf, 0.3]")),
                         "m.yaml:3:7: points.P[0]: expected a finite length, got '.inf'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("[0.2, 0.3]", "[0.2, 2e13]")),
                         "m.yaml:3:12: points.P[1]: '2e13' is out of range for a length (magnitudes above 1e12 in SI "
                         "units are not accepted)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("[0.2, 0.3]", "[0.2, 0.3, 0]")),
                         "m.yaml:3:6: points.P: expected [x, y], got a list of 3 values", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("[0.2, 0.3]", "0.2")),
        "m.yaml:3:6: points.P: expected [x, y], or a construction: {from: [A, B], distances: [dA, dB], side: left}, "
        "{on: [A, B], distance: d} or {from: A, distance: d, angle: a}, got '0.2'",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("[0.2, 0.3]", "[0.2, [0.3]]")),
                         "m.yaml:3:12: points.P[1]: expected a length (m, mm, cm or km), got a list", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("  P: [0.2, 0.3]", "  P:")),
        "m.yaml:3:3: points.P: expected [x, y], or a construction: {from: [A, B], distances: [dA, dB], side: left}, "
        "{on: [A, B], distance: d} or {from: A, distance: d, angle: a}, got nothing",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("from: 30 deg", "from: 30 mm")),
                         "m.yaml:18:27: motion.from: expected an angle (rad, deg or °), got '30 mm' (a length)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("steps: 10}", "steps: 10, speed: 2 m/s}")),
                         "m.yaml:18:66: motion.speed: expected an angular speed (rad/s, deg/s or rpm), got '2 m/s' (a "
                         "linear speed)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("mass: 2.0}", "mass: 2 N}")),
                         "m.yaml:9:35: links.coupler.mass: expected a mass (kg or g), got '2 N' (a force)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("links: [crank, coupler]", "links: [crank]")),
                         "m.yaml:13:30: joints.P.links: expected two link names [A, B], got a list of 1 value",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("crank:   {points: [O, P], mass: 1.0}", "crank:   [O, P]")),
                         "m.yaml:8:12: links.crank: expected a map {points: [...], mass: ...}, got a list", ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("name: [a]\n")),
                         "m.yaml:19:7: name: expected the model's name, got a list", ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("gravity: 9.81\n")),
                         "m.yaml:19:10: gravity: expected a list [gx, gy], got '9.81'", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(withExtra("loads: {type: torque}\n")),
        "m.yaml:19:8: loads: expected a list of loads, e.g. - {type: force, link: L, at: P, value: [0, "
        "-10]}, got a map",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}", "{type: [angle], joint: O}")),
                         "m.yaml:17:17: actuators.motor.type: expected an actuator type (angle, orientation, distance, "
                         "slide, force or torque), got a list",
                         ModelError);
}

TEST_CASE("numbers out of their range")
{
    CHECK_THROWS_WITH_AS((void)load(variant("mass: 2.0}", "mass: -2}")),
                         "m.yaml:9:35: links.coupler.mass: must be positive, got '-2'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("mass: 2.0}", "mass: 0 kg}")),
                         "m.yaml:9:35: links.coupler.mass: must be positive, got '0 kg'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("mass: 1.0}", "mass: 1.0, com: [0.1, 0.1], inertia: -1}")),
                         "m.yaml:8:66: links.crank.inertia: must be non-negative, got '-1'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("loads:\n  - {type: spring, links: [ground, rocker], points: [O, Q], "
                                              "stiffness: -1, rest_length: 0.4}\n")),
                         "m.yaml:20:72: loads[0].stiffness: must be non-negative, got '-1'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("loads:\n  - {type: spring, links: [ground, rocker], points: [O, Q], "
                                              "stiffness: 1, rest_length: 0.4, damping: -3 N*s/m}\n")),
                         "m.yaml:20:102: loads[0].damping: must be non-negative, got '-3 N*s/m'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("steps: 10}", "steps: 0}")),
                         "m.yaml:18:55: motion.steps: expected a whole number of steps from 1 to 1000000, got '0'",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("steps: 10}", "steps: 1000001}")),
        "m.yaml:18:55: motion.steps: expected a whole number of steps from 1 to 1000000, got '1000001'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("steps: 10}", "steps: 7.5}")),
                         "m.yaml:18:55: motion.steps: expected a whole number of steps from 1 to 1000000, got '7.5'",
                         ModelError);
    // 10^6 steps is in range, but a four-bar's stored analysis would exceed the memory budget.
    CHECK(load(variant("steps: 10}", "steps: 100000}")).motion().steps == 100'000);
    CHECK_THROWS_WITH_AS((void)load(variant("steps: 10}", "steps: 1000000}")),
                         doctest::Contains("m.yaml:18:55: motion.steps: 1 000 000 steps × "), ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("Q: {type: revolute, links: [coupler, rocker]}",
                                            "Q: {type: slot, links: [coupler, rocker], axis: [0, 0]}")),
                         "m.yaml:14:51: joints.Q.axis: the axis must be a non-zero vector", ModelError);
}

TEST_CASE("mass rules")
{
    CHECK_THROWS_WITH_AS(
        (void)load(variant("mass: 1.0}", "com: [0.1, 0.1]}")),
        "m.yaml:8:34: links.crank.com: 'com' is given without 'mass' (give the mass too, or remove it)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("mass: 1.0}", "inertia: 0.1}")),
                         "m.yaml:8:38: links.crank.inertia: 'inertia' is given without 'mass' (give the mass too, or "
                         "remove it)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("mass: 1.0}", "mass: 1.0, inertia: 0.1}")),
                         "m.yaml:8:49: links.crank.inertia: an explicit inertia needs an explicit 'com' (give com, or "
                         "remove inertia to get a uniform body)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{points: [O, R]}", "{points: [O, R], mass: 3}")),
                         "m.yaml:7:35: links.ground.mass: ground cannot have a mass (it does not move)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{points: [O, R]}", "{points: [O, R], line: [O, R]}")),
                         "m.yaml:7:35: links.ground.line: ground's line is the x axis and cannot be set", ModelError);
    // mass + com without inertia: a point-like body with I = 0 about its COM.
    const Mechanism m = load(variant("mass: 1.0}", "mass: 1.0, com: [0.1, 0.1]}"));
    CHECK(linkNamed(m, "crank").mass->inertia == 0.0);
    checkVec(linkNamed(m, "crank").mass->com, 0.1, 0.1);
}

TEST_CASE("structural errors of the Mechanism constructor carry the element's location")
{
    CHECK_THROWS_WITH_AS((void)load(variant("links: [ground, crank]", "links: [crank, crank]")),
                         "m.yaml:12:3: joints.O.links: ties link 'crank' to itself", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("Q: [0.9, 0.55]", "Q: [0.2, 0.3]")),
                         "m.yaml:9:3: links.coupler.points[1]: points 'P' and 'Q' coincide: a link's points must be "
                         "distinct",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{points: [P, Q], mass: 2.0}", "{points: [P, Q, P], mass: 2.0}")),
                         "m.yaml:9:3: links.coupler.points[2]: point 'P' is listed twice", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{points: [R, Q], mass: 1.5}", "{points: [R, Q, P, Q], mass: 1.5}")),
                         "m.yaml:10:3: links.rocker.points[3]: point 'Q' is listed twice", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("links: [coupler, rocker]", "links: [coupler, crank]")),
                         "m.yaml:14:3: joints.Q: point 'Q' is not a point of link 'crank'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("Q: {type: revolute, links: [coupler, rocker]}",
                                            "Q: {type: slot, links: [coupler, rocker], axis: 30 deg}")),
                         "m.yaml:14:3: joints.Q.at: point 'Q' is also a point of the first link 'coupler': that would "
                         "weld the links (the first link carries the line, not the point)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}", "{type: slide, joint: O}")),
                         "m.yaml:17:31: actuators.motor.joint: 'O' is a revolute joint; a slide actuator needs a "
                         "prismatic joint",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}", "{type: torque, link: crank}")),
                         "m.yaml:18:14: motion.by: actuator 'motor' is a torque actuator and has no coordinate to "
                         "prescribe; prescribe an angle, orientation, distance or slide",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("motion: {by: motor, from: 30 deg, to: 390 deg, steps: 10}",
                                            "motion: {drivers: [{by: motor, from: 1}, {by: motor, from: 2}]}")),
                         "m.yaml:18:47: motion.drivers[1].by: actuator 'motor' is prescribed twice", ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("{type: angle, joint: O}\n",
                                            "{type: angle, joint: O}\n  bad: {type: distance, points: [O, R]}\n")),
                         "m.yaml:18:3: actuators.bad: both points are on the same link: the distance cannot change",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("{type: angle, joint: O}\n",
                           "{type: angle, joint: O}\n  hand: {type: force, link: crank, at: Q, direction: [0, 1]}\n")),
        "m.yaml:18:3: actuators.hand.at: must be a point of the actuator's link", ModelError);
    CHECK_THROWS_WITH_AS((void)load(withExtra("loads:\n  - {type: force, link: ground, at: O, value: [0, 1]}\n")),
                         "m.yaml:20:5: loads[0].link: must name a moving link", ModelError);
}

TEST_CASE("not a model: empty, not a map, syntax errors, binary, several documents")
{
    CHECK_THROWS_WITH_AS(
        (void)load(""),
        "m.yaml:1:1: the file is empty (expected a map with points, links, joints, actuators and motion)", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load("# only a comment\n\n"),
        "m.yaml:1:1: the file is empty (expected a map with points, links, joints, actuators and motion)", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load("- a\n- b\n"),
        "m.yaml:1:1: expected a map with points, links, joints, actuators and motion at the top level, "
        "got a list",
        ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load("just words"),
        "m.yaml:1:1: expected a map with points, links, joints, actuators and motion at the top level, "
        "got 'just words'",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("[0.2, 0.3]", "[0.2, 0.3")),
                         "m.yaml:4:4: YAML syntax error: end of sequence flow not found", ModelError);
    CHECK_THROWS_WITH_AS((void)load("points: {O: [0, 0]\nlinks: {}\n"),
                         "m.yaml:2:1: YAML syntax error: end of map flow not found", ModelError);
    CHECK_THROWS_WITH_AS((void)load(std::string("points: {O: [0,\0 0]}\n", 22)),
                         "m.yaml:1:16: not a text file: byte 0x00 is not printable text (a model file is YAML or JSON "
                         "text in UTF-8)",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load("\xff\xfe\x00g\x01"),
        "m.yaml:1:1: not a text file: byte 0xff is not valid UTF-8 (a model file is YAML or JSON text in "
        "UTF-8)",
        ModelError);
    const std::string longScalarMessage =
        "m.yaml:1:1: expected a map with points, links, joints, actuators and motion at the top level, got '" +
        std::string(77, 'x') + "…' (100 characters)";
    CHECK_THROWS_WITH_AS((void)load(std::string(100, 'x')), longScalarMessage.c_str(), ModelError);
    // Columns count bytes, like yaml-cpp's marks: 'é' takes two.
    CHECK_THROWS_WITH_AS((void)load("name: \xc3\xa9\xff\n"),
                         "m.yaml:1:9: not a text file: byte 0xff is not valid UTF-8 (a model file is YAML or JSON text "
                         "in UTF-8)",
                         ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load("name: caf\xc3\n"),
        "m.yaml:1:10: not a text file: byte 0xc3 is not valid UTF-8 (a model file is YAML or JSON text "
        "in UTF-8)",
        ModelError);
    CHECK_THROWS_WITH_AS((void)load(kFourBar + "---\nname: second\n"),
                         "m.yaml:19:1: a model file holds one YAML document, this is a second one", ModelError);
    // yaml-cpp 0.7 loops forever on a document that starts with ',' (jbeder/yaml-cpp#1040).
    CHECK_THROWS_WITH_AS((void)load(","), "m.yaml:1:1: YAML syntax error: unexpected ','", ModelError);
    CHECK_THROWS_WITH_AS((void)load("# comment\n  , x"), "m.yaml:2:3: YAML syntax error: unexpected ','", ModelError);
    CHECK_THROWS_WITH_AS((void)load(std::string(600, '[') + std::string(600, ']')),
                         "m.yaml:1:1: YAML nested too deeply (500 levels)", ModelError);
    // A UTF-8 byte-order mark and non-ASCII names are fine.
    CHECK(load("\xef\xbb\xbf" + variant("motor", "mötör", variant("by: motor", "by: mötör"))).actuators()[0].name ==
          "mötör");
}

TEST_CASE("random damage to a valid file gives a model or a ModelError, never anything else")
{
    // A deterministic mutation fuzz over the slider-crank sample: deletions, insertions and
    // replacements with YAML's special characters. Each outcome must be a Mechanism or a
    // ModelError with a location; no other exception, no crash, no hang.
    std::ifstream in(DYAD_SAMPLES_DIR "/slider-crank.yaml");
    const std::string base((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(!base.empty());
    const std::string alphabet = "{}[],:-#&*!|>'\"%@`? \n\tabOPB019.e+";
    std::mt19937 random(20240611);
    int loaded = 0, rejected = 0, other = 0;
    for (int trial = 0; trial < 1500; ++trial) {
        std::string text = base;
        const int edits = 1 + static_cast<int>(random() % 3);
        for (int e = 0; e < edits; ++e) {
            const std::size_t at = random() % (text.size() + 1);
            const char c = alphabet[random() % alphabet.size()];
            switch (random() % 3) {
            case 0:
                if (at < text.size()) text.erase(at, 1 + random() % 4);
                break;
            case 1: text.insert(at, 1, c); break;
            default:
                if (at < text.size()) text[at] = c;
            }
        }
        try {
            (void)loadMechanismFromString(text, "fuzz.yaml");
            ++loaded;
        }
        catch (const ModelError& e) {
            ++rejected;
            CHECK(std::string(e.what()).starts_with("fuzz.yaml"));
        }
        catch (...) {
            ++other;
        }
    }
    CHECK(other == 0);
    CHECK(loaded > 0);
    CHECK(rejected > 0);
}

// ---- limits (docs/model-format.md, "Limits") ----------------------------------------------

namespace {

/// A chain of `dyads` RRR dyads driven by a crank at O (1 DOF), with `extra` angle actuators
/// at the dyads' ground joints (points O, P0, Q_k, G_k; links crank, a_k, b_k).
std::string dyadChain(int dyads, int steps, std::string_view analysis, int extra = 0)
{
    std::string text = "points:\n  O: [0, 0]\n  P0: [0, 1]\n";
    for (int k = 1; k <= dyads; ++k) text += fmt::format("  Q{0}: [{0}, 1.3]\n  G{0}: [{0}, 0]\n", k);
    text += "links:\n  ground: {points: [O";
    for (int k = 1; k <= dyads; ++k) text += fmt::format(", G{}", k);
    text += "]}\n  crank: {points: [O, P0], mass: 1}\n";
    for (int k = 1; k <= dyads; ++k)
        text += fmt::format("  a{0}: {{points: [{1}, Q{0}], mass: 1}}\n  b{0}: {{points: [G{0}, Q{0}], mass: 1}}\n", k,
                            k == 1 ? std::string("P0") : fmt::format("Q{}", k - 1));
    text += "joints:\n  O: {type: revolute, links: [ground, crank]}\n";
    for (int k = 1; k <= dyads; ++k)
        text += fmt::format(
            "  J{0}: {{type: revolute, links: [{1}, a{0}], at: {2}}}\n"
            "  Q{0}: {{type: revolute, links: [a{0}, b{0}]}}\n"
            "  G{0}: {{type: revolute, links: [ground, b{0}]}}\n",
            k, k == 1 ? std::string("crank") : fmt::format("b{}", k - 1),
            k == 1 ? std::string("P0") : fmt::format("Q{}", k - 1));
    text += "actuators:\n  motor: {type: angle, joint: O}\n";
    for (int k = 1; k <= extra; ++k) text += fmt::format("  m{0}: {{type: angle, joint: G{0}}}\n", k);
    text += fmt::format("motion: {{by: motor, from: 90 deg, to: 100 deg, steps: {}, speed: 1}}\nanalysis: {}\n", steps,
                        analysis);
    return text;
}

/// Bytes in use on the heap (glibc: the arenas' chunks and the blocks mapped on their own);
/// 0 where a sanitizer replaces the allocator.
std::size_t heapInUse()
{
    const struct mallinfo2 info = mallinfo2();
    return info.uordblks + info.hblkhd;
}

}  // namespace

TEST_CASE("the analysis footprint mirrors the sizes of the stored structures")
{
    // analysisFootprint() (core) counts these sizes without seeing the dynamics headers.
    CHECK(sizeof(Outcome) <= 96);
    CHECK(sizeof(BodyState) <= 128);
    CHECK(sizeof(JointReaction) <= 48);
    CHECK(sizeof(std::optional<double>) <= 16);
}

TEST_CASE("the analysis footprint is an upper bound of what analyze() keeps, within a factor")
{
    struct Case {
        std::string name;
        std::string text;
    };
    std::ifstream in(DYAD_SAMPLES_DIR "/fourbar.yaml");
    std::stringstream fourbar;
    fourbar << in.rdbuf();
    std::string manySteps = fourbar.str();
    manySteps.replace(manySteps.find("steps: 49"), 9, "steps: 1000");
    const std::vector<Case> cases{{"fourbar, 1000 steps", manySteps},
                                  {"chain of 10 dyads, 6 actuators", dyadChain(10, 50, "kinetostatic", 5)},
                                  {"chain of 20 dyads, kinematic", dyadChain(20, 100, "kinematic", 3)},
                                  {"chain of 5 dyads, 6 actuators, static", dyadChain(5, 20, "static", 5)}};
    for (const Case& c : cases) {
        CAPTURE(c.name);
        const Mechanism m = loadMechanismFromString(c.text, "m.yaml");
        const AnalysisFootprint footprint = analysisFootprint(m);
        const std::size_t before = heapInUse();
        const Analysis analysis = analyze(m);
        const std::size_t after = heapInUse();
        CHECK(analysis.steps.size() == static_cast<std::size_t>(m.motion().steps));
        if (after <= before) {
            MESSAGE("heap statistics unavailable (sanitizer allocator): footprint not measured");
            continue;
        }
        const auto kept = static_cast<double>(after - before);
        const auto estimate = static_cast<double>(footprint.total(static_cast<std::uint64_t>(m.motion().steps)));
        CAPTURE(kept);
        CAPTURE(estimate);
        CHECK(kept <= estimate);
        CHECK(estimate <= 8.0 * kept);
    }
}

TEST_CASE("motion.steps within the memory budget: the bound the message names is exact")
{
    std::string text = kFourBar;
    const std::size_t steps = text.find("steps: ");
    REQUIRE(steps != std::string::npos);
    const std::size_t end = text.find_first_of(",}\n", steps);
    const auto withSteps = [&](long n) {
        std::string t = text;
        t.replace(steps, end - steps, fmt::format("steps: {}", n));
        return t;
    };
    std::string message;
    try {
        (void)load(withSteps(1'000'000));
    }
    catch (const ModelError& e) {
        message = e.what();
    }
    CAPTURE(message);
    REQUIRE(message.find("motion.steps: 1 000 000 steps × ") != std::string::npos);
    CHECK(message.find("over the 1.0 GiB memory budget for the stored analysis") != std::string::npos);
    const std::string marker = "this model allows at most ";
    REQUIRE(message.find(marker) != std::string::npos);
    std::string digits;
    for (char c : message.substr(message.find(marker) + marker.size()))
        if (c >= '0' && c <= '9')
            digits += c;
        else if (c != ' ')
            break;
    const long allowed = std::stol(digits);
    CHECK(allowed > 100'000);  // a four-bar: ≈ 2.6 kB per step
    const Mechanism m = load(withSteps(allowed));
    CHECK(analysisFootprint(m).total(static_cast<std::uint64_t>(allowed)) <= kAnalysisMemoryBudget);
    CHECK_THROWS_AS((void)load(withSteps(allowed + 1)), ModelError);
}

TEST_CASE("a ground with many points loads in linear time and still finds coincident points")
{
    // 1 000 ground points and joints on ground (pairwise: 10^6 comparisons per check).
    const Mechanism m = load(dyadChain(1'000, 2, "kinematic"));
    CHECK(m.links()[0].points.size() == 1'001);
    // The grid check finds the same pair as the pairwise one, past its 32-point threshold.
    std::string text = dyadChain(40, 2, "kinematic");
    text.replace(text.find("  G37: [37, 0]"), 14, "  G37: [3, 0]");
    CHECK_THROWS_WITH_AS((void)load(text),
                         "m.yaml:85:3: links.ground.points[37]: points 'G3' and 'G37' coincide: a "
                         "link's points must be distinct",
                         ModelError);
}

namespace {
std::vector<std::string> warningsOf(const Mechanism& m)
{
    std::vector<std::string> texts;
    for (const Warning& w : m.warnings()) texts.push_back(toString(w));
    return texts;
}
}  // namespace

TEST_CASE("warnings: bare angles beyond a turn, a unit left out, a start turns away, links 10^4 times apart")
{
    CHECK(load(kFourBar).warnings().empty());
    for (const fs::directory_entry& f : fs::directory_iterator(DYAD_SAMPLES_DIR))
        if (f.path().extension() == ".yaml") {
            CAPTURE(f.path());
            CHECK(warningsOf(loadMechanism(f.path().string())).empty());
        }

    // motion from/to: a bare number is radians.
    const Mechanism bare = load(variant("from: 30 deg, to: 390 deg", "from: 60, to: 420"));
    CHECK(warningsOf(bare) ==
          std::vector<std::string>{"m.yaml:18:27: motion.from: '60' is a bare number, taken as radians: 3437.75°, "
                                   "more than a turn (write '60 deg' for degrees)",
                                   "m.yaml:18:35: motion.to: '420' is a bare number, taken as radians: 24064.2°, "
                                   "more than a turn (write '420 deg' for degrees)"});
    CHECK(bare.warnings()[0].where.line == 18);
    CHECK(bare.warnings()[0].where.column == 27);
    CHECK(bare.warnings()[0].element == "motion.from");
    CHECK(load(variant("from: 30 deg, to: 390 deg", "from: 6, to: -6")).warnings().empty());

    // Every angle field: a slot's axis, a force's direction, a construction's angle.
    const Mechanism fields = load(variant(
        "R: [1.0, 0]", "R: [1.0, 0]\n  T: {from: O, distance: 0.1, angle: 45}",
        variant("  motor: {type: angle, joint: O}\n",
                "  motor: {type: angle, joint: O}\n  push: {type: force, link: crank, at: P, direction: 180}\n")));
    CHECK(warningsOf(fields) ==
          std::vector<std::string>{"m.yaml:6:38: points.T.angle: '45' is a bare number, taken as radians: 2578.31°, "
                                   "more than a turn (write '45 deg' for degrees)",
                                   "m.yaml:19:54: actuators.push.direction: '180' is a bare number, taken as radians: "
                                   "10313.2°, more than a turn (write '180 deg' for degrees)"});
    std::string slotted = variant("R: [1.0, 0]\n", "R: [1.0, 0]\n  S: [0.5, 0.5]\n");
    slotted = variant("  rocker:  {points: [R, Q], mass: 1.5}\n",
                      "  rocker:  {points: [R, Q], mass: 1.5}\n  block: {points: [S]}\n", slotted);
    slotted = variant("  R: {type: revolute, links: [ground, rocker]}\n",
                      "  R: {type: revolute, links: [ground, rocker]}\n  S: {type: slot, links: [ground, block], "
                      "axis: 90}\n",
                      slotted);
    CHECK(warningsOf(load(slotted)) ==
          std::vector<std::string>{"m.yaml:18:49: joints.S.axis: '90' is a bare number, taken as radians: 5156.62°, "
                                   "more than a turn (write '90 deg' for degrees)"});

    // A coordinate without the unit its neighbour has.
    CHECK(warningsOf(load(variant("P: [0.2, 0.3]", "P: [50 mm, 86.6]"))) ==
          std::vector<std::string>{"m.yaml:3:14: points.P[1]: '86.6' has no unit beside '50 mm': a bare number is "
                                   "SI, so this is 86.6 m (write '86.6 mm' if that is meant)"});
    CHECK(load(variant("P: [0.2, 0.3]", "P: [200 mm, 0]")).warnings().empty());

    // A start more than a turn from the drawing (with units: no bare-number warning).
    CHECK(warningsOf(load(variant("from: 30 deg, to: 390 deg", "from: 450 deg, to: 460 deg"))) ==
          std::vector<std::string>{"m.yaml:18:27: motion.from: starts at 450°, 1.094 turns from the drawn angle of "
                                   "actuator 'motor' (56.3099°): more than a turn away, most likely a slip"});
    CHECK(load(variant("from: 30 deg, to: 390 deg", "from: 416 deg, to: 460 deg")).warnings().empty());

    // Link lengths 10^4 times apart: each longer link once, at its first such joint.
    CHECK(warningsOf(load(variant("P: [0.2, 0.3]", "P: [0.00002, 0.00003]"))) ==
          std::vector<std::string>{"m.yaml:7:3: links.ground: 1 m long, 27735× its neighbour 'crank' at joint 'O' "
                                   "(3.606e-05 m): is a unit missing on a coordinate? (a bare number is metres)",
                                   "m.yaml:9:3: links.coupler: 1.055 m long, 29253× its neighbour 'crank' at joint 'P' "
                                   "(3.606e-05 m): is a unit missing on a coordinate? (a bare number is metres)"});
}

TEST_CASE("points by construction: from two points with a side, on a line, at a distance and angle")
{
    const Mechanism m = load(variant("  Q: [0.9, 0.55]\n", R"(  Q: {from: [P, R], distances: [0.7, 0.6], side: left}
  S: {from: [P, R], distances: [0.7, 0.6], side: right}
  M: {on: [O, R], distance: 250 mm}
  N: {on: [R, O], distance: -0.5}
  T: {from: Q, distance: 0.1, angle: 90 deg}
  U: {from: [O, R], distances: [0.5, 0.5], side: left}
)"));
    const auto at = [&](const char* name) { return m.point(m.pointId(name)).position; };
    const Vec2 p(0.2, 0.3), r(1.0, 0.0);
    CHECK((at("Q") - p).norm() == Approx(0.7));
    CHECK((at("Q") - r).norm() == Approx(0.6));
    CHECK(cross(r - p, at("Q") - p) > 0.0);  // left of P→R
    CHECK((at("S") - p).norm() == Approx(0.7));
    CHECK((at("S") - r).norm() == Approx(0.6));
    CHECK(cross(r - p, at("S") - p) < 0.0);
    checkVec(at("M"), 0.25, 0.0);
    checkVec(at("N"), 1.5, 0.0);
    checkVec(at("T"), at("Q").x(), at("Q").y() + 0.1);
    checkVec(at("U"), 0.5, 0.0);  // tangent circles: one point
    CHECK(m.point(m.pointId("Q")).constructed);
    CHECK_FALSE(m.point(m.pointId("P")).constructed);
    // A construction may name points given after it, and chains of them are placed in order.
    const Mechanism later = load(variant("  O: [0, 0]\n", "  O: {on: [R, Z], distance: 1}\n  Z: [-1, 0]\n"));
    checkVec(later.point(later.pointId("O")).position, 0.0, 0.0);
}

TEST_CASE("points by construction: every error at its line and column")
{
    const auto fails = [](const std::string& construction) {
        return variant("  Q: [0.9, 0.55]\n", "  Q: " + construction + "\n");
    };
    CHECK_THROWS_WITH_AS((void)load(fails("{from: [P, R], distances: [0.3, 0.2], side: left}")),
                         "m.yaml:4:32: points.Q.distances: the circles of radius 0.3 m about 'P' and 0.2 m about 'R' "
                         "do not meet: the points are 0.8544 m apart, more than dA + dB = 0.5 m",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{from: [P, R], distances: [2, 0.2], side: left}")),
                         "m.yaml:4:32: points.Q.distances: the circles of radius 2 m about 'P' and 0.2 m about 'R' do "
                         "not meet: the points are 0.8544 m apart, less than |dA − dB| = 1.8 m",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{from: [P, P], distances: [2, 0.2], side: left}")),
                         "m.yaml:4:17: points.Q.from[1]: names point 'P' twice: the construction needs two points",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{from: [P, Rr], distances: [2, 0.2], side: left}")),
                         "m.yaml:4:17: points.Q.from[1]: unknown point 'Rr' (did you mean 'R'?)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{from: [P, R], distances: [0.7, 0], side: left}")),
                         "m.yaml:4:38: points.Q.distances[1]: must be positive, got '0'", ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{from: [P, R], distances: [0.7, 0.6], side: up}")),
                         "m.yaml:4:50: points.Q.side: unknown side 'up' (expected left or right)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{from: [P, R], distances: [0.7, 0.6]}")),
                         "m.yaml:4:6: points.Q: missing key 'side' (left or right of the line from the first point to "
                         "the second)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{from: [P, R], distance: 0.7, side: left}")),
                         "m.yaml:4:21: points.Q: key 'distance' does not apply to a point at distances from two points "
                         "(from: [A, B], distances: [dA, dB] and side: left or right)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{on: [O, O], distance: 0.3}")),
                         "m.yaml:4:15: points.Q.on[1]: names point 'O' twice: a line needs two points", ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{on: [O, R], distance: 0.3, side: left}")),
                         "m.yaml:4:34: points.Q: key 'side' does not apply to a point on a line (on: [A, B] and "
                         "distance: d from A)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{from: P, distance: 0.3}")),
                         "m.yaml:4:6: points.Q: missing key 'angle' (the direction from the point, counter-clockwise "
                         "from the x axis)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{distance: 0.3}")),
                         "m.yaml:4:6: points.Q: expected [x, y], or a construction: {from: [A, B], distances: [dA, "
                         "dB], side: left}, {on: [A, B], distance: d} or {from: A, distance: d, angle: a}, got a map "
                         "without 'from' or 'on'",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("{form: P, distance: 0.3}")),
                         "m.yaml:4:7: points.Q: unknown key 'form' (did you mean 'from'?)", ModelError);
    CHECK_THROWS_WITH_AS((void)load(fails("here")),
                         "m.yaml:4:6: points.Q: expected [x, y], or a construction: {from: [A, B], distances: [dA, "
                         "dB], side: left}, {on: [A, B], distance: d} or {from: A, distance: d, angle: a}, got 'here'",
                         ModelError);
    // Cycles: a point built from itself, directly or through others.
    CHECK_THROWS_WITH_AS((void)load(fails("{from: Q, distance: 0.3, angle: 0}")),
                         "m.yaml:4:13: points.Q.from: the constructions go round in a loop: Q → Q (a point cannot be "
                         "built from itself)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)load(variant("  P: [0.2, 0.3]\n", "  P: {on: [O, Q], distance: 0.36}\n",
                                            fails("{from: [P, R], distances: [0.7, 0.6], side: left}"))),
                         "m.yaml:4:14: points.Q.from[0]: the constructions go round in a loop: P → Q → P (a point "
                         "cannot be built from itself)",
                         ModelError);
}

TEST_CASE("JSON is strict: errors in JSON terms at the character where they stand")
{
    const auto json = [](const std::string& text) { return loadMechanismFromString(text, "m.json"); };
    CHECK_THROWS_WITH_AS((void)json("{\"points\": {\"O\": [0, 0],}}"),
                         "m.json:1:24: JSON syntax error: a comma before '}' (JSON allows no comma after the last "
                         "member of an object)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)json("{\"points\": {\"O\": [0, 0,]}}"),
                         "m.json:1:23: JSON syntax error: a comma before ']' (JSON allows no comma after the last "
                         "element of an array)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)json("{\"points\": {\"O\": [0,, 0]}}"),
                         "m.json:1:21: JSON syntax error: two commas in a row (a value is missing between them)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)json("{\"points\": {\"O\": [, 0]}}"),
                         "m.json:1:19: JSON syntax error: a comma right after '[' (a value is missing before it)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)json("{\"points\":\n  {\"O\": [0, 0]}"),
                         "m.json:2:15: JSON syntax error while parsing object: unexpected end of input; expected '}'",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)json("# a model\n{}"),
                         "m.json:1:1: JSON syntax error: JSON has no comments (a file named .yaml may have '#' "
                         "comments)",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)json("{\"points\": {'O': [0, 0]}}"),
                         "m.json:1:13: JSON syntax error while parsing object key: invalid literal; expected string "
                         "literal",
                         ModelError);
    CHECK_THROWS_WITH_AS((void)json("{\"steps\": 1e400}"),
                         "m.json:1:15: JSON syntax error: a number too large for a double: '1e400'", ModelError);
    CHECK_THROWS_WITH_AS((void)json(kFourBar), "m.json:1:1: JSON syntax error while parsing value: invalid literal",
                         ModelError);
    // Whitespace only is the empty file, as in YAML; tabs between tokens are JSON whitespace.
    CHECK_THROWS_WITH_AS((void)json(" \n\t\n"),
                         "m.json:1:1: the file is empty (expected a map with points, links, joints, actuators and "
                         "motion)",
                         ModelError);
    const std::string tabbed =
        "{\n\t\"points\": {\"O\": [0, 0], \"P\": [0.2, 0.3], \"Q\": [0.9, 0.55], \"R\": [1, 0]},\n"
        "\t\"links\": {\"ground\": {\"points\": [\"O\", \"R\"]}, \"crank\": {\"points\": [\"O\", \"P\"]},\n"
        "\t\t\"coupler\": {\"points\": [\"P\", \"Q\"]}, \"rocker\": {\"points\": [\"R\", \"Q\"]}},\n"
        "\t\"joints\": {\"O\": {\"type\": \"revolute\", \"links\": [\"ground\", \"crank\"]},\n"
        "\t\t\"P\": {\"type\": \"revolute\", \"links\": [\"crank\", \"coupler\"]},\n"
        "\t\t\"Q\": {\"type\": \"revolute\", \"links\": [\"coupler\", \"rocker\"]},\n"
        "\t\t\"R\": {\"type\": \"revolute\", \"links\": [\"ground\", \"rocker\"]}},\n"
        "\t\"actuators\": {\"motor\": {\"type\": \"angle\", \"joint\": \"O\"}},\n"
        "\t\"motion\": {\"by\": \"motor\", \"from\": \"30 deg\", \"steps\": \"ten\"}\n}\n";
    // The content's checks are the YAML ones, at the same places.
    CHECK_THROWS_WITH_AS((void)json(tabbed),
                         "m.json:10:55: motion.steps: expected a whole number of steps from 1 to 1000000, got 'ten'",
                         ModelError);
    const std::string ok = variant("\"steps\": \"ten\"", "\"steps\": 3", tabbed);
    CHECK(json(ok).motion().steps == 3);
    // The same text named .yaml is YAML, which allows a trailing comma in a flow map.
    std::string spaced = variant("\"steps\": 3", "\"steps\": 3,", ok);
    std::replace(spaced.begin(), spaced.end(), '\t', ' ');
    CHECK(loadMechanismFromString(spaced, "m.yaml").motion().steps == 3);
}

TEST_CASE("a tab in the indentation says so")
{
    CHECK_THROWS_WITH_AS((void)load(variant("  P: [0.2, 0.3]", "\tP: [0.2, 0.3]")),
                         "m.yaml:3:1: tab character in indentation; YAML indents with spaces", ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("  crank:   {points: [O, P], mass: 1.0}", " \tcrank:   {points: [O, P], mass: 1.0}")),
        "m.yaml:8:2: tab character in indentation; YAML indents with spaces", ModelError);
}

TEST_CASE("echoed text is cut to 80 characters, with its length")
{
    const std::string unit(100'000, 'x');
    const std::string cut = "'" + std::string(77, 'x') + "…' (100 000 characters)";
    CHECK_THROWS_WITH_AS(
        (void)load(variant("P: [0.2, 0.3]", "P: [0.2 " + unit + ", 0.3]")),
        ("m.yaml:3:7: points.P[0]: unknown unit " + cut + " (expected a length: m, mm, cm or km)").c_str(), ModelError);
    CHECK_THROWS_WITH_AS(
        (void)load(variant("links: [ground, rocker]}\nactuators", "links: [ground, " + unit + "]}\nactuators")),
        ("m.yaml:15:39: joints.R.links[1]: unknown link " + cut +
         " (expected 'ground', 'crank', 'coupler' or 'rocker')")
            .c_str(),
        ModelError);
    // (YAML limits an implicit key to 1024 characters.)
    const std::string key(1000, 'x');
    CHECK_THROWS_WITH_AS((void)load(variant("  crank:   {points: [O, P], mass: 1.0}",
                                            "  crank:   {points: [O, P], mass: 1.0, " + key + ": 1}")),
                         ("m.yaml:8:40: links.crank: unknown key '" + std::string(77, 'x') + "…' (1 000 characters)" +
                          " (expected points, mass, com, inertia or line)")
                             .c_str(),
                         ModelError);
    // Exactly 78 characters fit with the quotes; 79 are cut to 77 and the ellipsis.
    CHECK(echoed(std::string(78, 'a')) == "'" + std::string(78, 'a') + "'");
    CHECK(echoed(std::string(79, 'a')) == "'" + std::string(77, 'a') + "…' (79 characters)");
    CHECK(echoed(std::string(79, 'a')).find(" (") == 1 + 77 + std::string_view("…").size() + 1);
    // Characters, not bytes: a cut never splits a letter.
    const std::string accents = [] {
        std::string text;
        for (int i = 0; i < 100; ++i) text += "é";
        return text;
    }();
    std::string expected = "'";
    for (int i = 0; i < 77; ++i) expected += "é";
    CHECK(echoed(accents) == expected + "…' (100 characters)");
}
