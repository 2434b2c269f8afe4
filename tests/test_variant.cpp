// Variants of a mechanism (dyad/core/variant.hpp): withPoints gives the mechanism that
// loading the edited file gives — frames, lines, uniform bodies' mass properties and the
// whole analysis — keeps explicit mass properties, and rejects what the new drawing or
// the call gets wrong with exact messages.
#include <doctest/doctest.h>

#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "dyad/core/load.hpp"
#include "dyad/core/variant.hpp"
#include "dyad/dynamics/analysis.hpp"

using namespace dyad;

namespace {

// The paper's four-bar with the crank pin P at `p` (line 3 holds P).
std::string fourBar(const std::string& p)
{
    return "points:\n  O: [0, 0]\n  P: " + p + R"(
  Q: [0.9, 0.65]
  R: [1.0, 0]
  A: [0.5, -0.2]
links:
  ground:  {points: [O, R, A]}
  crank:   {points: [O, P], mass: 1.0}
  coupler: {points: [P, Q], mass: 2.0}
  rocker:  {points: [R, Q], mass: 1.5, com: [0.95, 0.33], inertia: 0.03}
joints:
  O: {type: revolute, links: [ground, crank]}
  P: {type: revolute, links: [crank, coupler]}
  Q: {type: revolute, links: [coupler, rocker]}
  R: {type: revolute, links: [ground, rocker]}
actuators:
  motor:    {type: angle, joint: O}
  cylinder: {type: distance, points: [A, P], links: [ground, crank]}
motion: {by: motor, from: 20 deg, to: 140 deg, steps: 13, speed: 10 rad/s}
loads:
  - {type: force, link: rocker, at: Q, value: [0, -50]}
)";
}

void checkSameMechanism(const Mechanism& a, const Mechanism& b)
{
    REQUIRE(a.points().size() == b.points().size());
    for (std::size_t p = 0; p < a.points().size(); ++p) CHECK(a.points()[p].position == b.points()[p].position);
    REQUIRE(a.links().size() == b.links().size());
    for (std::size_t l = 0; l < a.links().size(); ++l) {
        const Link& x = a.links()[l];
        const Link& y = b.links()[l];
        CAPTURE(x.name);
        CHECK(x.origin == y.origin);
        CHECK(x.theta0 == y.theta0);
        REQUIRE(x.mass.has_value() == y.mass.has_value());
        if (!x.mass) continue;
        CHECK(x.mass->mass == y.mass->mass);
        CHECK(x.mass->com == y.mass->com);
        CHECK(x.mass->inertia == y.mass->inertia);
        CHECK(x.mass->uniform == y.mass->uniform);
    }
    CHECK(a.lengthScale() == b.lengthScale());
}

void checkSameAnalysis(const Analysis& a, const Analysis& b)
{
    REQUIRE(a.steps.size() == b.steps.size());
    for (std::size_t k = 0; k < a.steps.size(); ++k) {
        CAPTURE(k);
        REQUIRE(a.steps[k].kinematics.ok());
        REQUIRE(b.steps[k].kinematics.ok());
        for (std::size_t l = 0; l < a.steps[k].bodies.size(); ++l) {
            CHECK(a.steps[k].bodies[l].r == b.steps[k].bodies[l].r);
            CHECK(a.steps[k].bodies[l].phi == b.steps[k].bodies[l].phi);
            CHECK(a.steps[k].bodies[l].alpha == b.steps[k].bodies[l].alpha);
        }
        REQUIRE(a.steps[k].forces.size() == b.steps[k].forces.size());
        for (std::size_t s = 0; s < a.steps[k].forces.size(); ++s) {
            CHECK(std::ranges::equal(a.steps[k].forces[s].efforts, b.steps[k].forces[s].efforts));
            for (std::size_t j = 0; j < a.steps[k].forces[s].reactions.size(); ++j)
                CHECK(a.steps[k].forces[s].reactions[j].force == b.steps[k].forces[s].reactions[j].force);
        }
    }
}

}  // namespace

TEST_CASE("withPoints: the same mechanism as the edited file, down to the analysis")
{
    const Mechanism drawn = loadMechanismFromString(fourBar("[0.2, 0.3]"), "m.yaml");
    const Mechanism edited = loadMechanismFromString(fourBar("[0.15, 0.35]"), "m.yaml");
    const PointMove move[] = {{drawn.pointId("P"), Vec2(0.15, 0.35)}};
    const Mechanism variant = withPoints(drawn, move);
    checkSameMechanism(variant, edited);
    // The crank is a uniform bar and follows P; the rocker's explicit com stays.
    CHECK(variant.link(variant.linkId("crank")).mass->com == Vec2(0.075, 0.175));
    CHECK(variant.link(variant.linkId("rocker")).mass->com == Vec2(0.95, 0.33));
    CHECK_FALSE(variant.link(variant.linkId("rocker")).mass->uniform);
    CHECK(variant.name() == drawn.name());
    CHECK(variant.sourceFile() == "m.yaml");
    checkSameAnalysis(analyze(variant), analyze(edited));
    // The original is untouched, and no move gives the same mechanism.
    CHECK(drawn.point(drawn.pointId("P")).position == Vec2(0.2, 0.3));
    checkSameMechanism(withPoints(drawn, {}), drawn);
}

TEST_CASE("withPoints: a uniform plate follows its corners")
{
    const std::string text = R"(points: {O: [0, 0], B: [0.4, 0], C: [0.4, 0.2], D: [0, 0.2]}
links:
  ground: {points: [O]}
  body: {points: [O, B, C, D], mass: 4}
joints: {O: {type: revolute, links: [ground, body]}}
actuators: {motor: {type: angle, joint: O}}
motion: {by: motor, from: 0}
)";
    const Mechanism plate = loadMechanismFromString(text, "plate.yaml");
    const PointMove wider[] = {{plate.pointId("B"), Vec2(0.8, 0)}, {plate.pointId("C"), Vec2(0.8, 0.2)}};
    const MassProperties m = *withPoints(plate, wider).link(LinkId{1}).mass;
    CHECK(m.com.x() == doctest::Approx(0.4));
    CHECK(m.com.y() == doctest::Approx(0.1));
    CHECK(m.inertia == doctest::Approx(4.0 * (0.64 + 0.04) / 12.0));
    CHECK(m.uniform);

    SUBCASE("a move that makes the outline cross itself is the loader's error, at the link")
    {
        const PointMove crossing[] = {{plate.pointId("B"), Vec2(0.4, 0.2)}, {plate.pointId("C"), Vec2(0.4, 0)}};
        try {
            (void)withPoints(plate, crossing);
            FAIL("expected a ModelError");
        }
        catch (const ModelError& e) {
            CHECK(std::string(e.what()) ==
                  "plate.yaml:4:3: links.body.points: for a uniform plate the points, in file order, must outline a "
                  "simple polygon, but edges O-B and C-D cross (list them around the outline, or give com and "
                  "inertia)");
        }
    }
}

TEST_CASE("withPoints: what the new drawing or the call gets wrong")
{
    const Mechanism m = loadMechanismFromString(fourBar("[0.2, 0.3]"), "m.yaml");
    const PointId p = m.pointId("P");
    SUBCASE("two points of a link made to coincide: the constructor's error at the link")
    {
        const PointMove onto[] = {{p, Vec2(0.9, 0.65)}};
        CHECK_THROWS_WITH_AS(
            (void)withPoints(m, onto),
            "m.yaml:10:3: links.coupler.points[1]: points 'P' and 'Q' coincide: a link's points must be distinct",
            ModelError);
    }
    SUBCASE("a position that is not finite")
    {
        const PointMove bad[] = {{p, Vec2(std::numeric_limits<double>::quiet_NaN(), 0.0)}};
        CHECK_THROWS_WITH_AS((void)withPoints(m, bad), "point 'P' moved to (nan, 0): a position must be finite",
                             std::invalid_argument);
        const PointMove infinite[] = {{p, Vec2(0.0, std::numeric_limits<double>::infinity())}};
        CHECK_THROWS_WITH_AS((void)withPoints(m, infinite), "point 'P' moved to (0, inf): a position must be finite",
                             std::invalid_argument);
    }
    SUBCASE("a point moved twice")
    {
        const PointMove twice[] = {{p, Vec2(0.1, 0.3)}, {p, Vec2(0.2, 0.3)}};
        CHECK_THROWS_WITH_AS((void)withPoints(m, twice), "point 'P' is moved twice", std::invalid_argument);
    }
    SUBCASE("a point the mechanism does not have")
    {
        const PointMove missing[] = {{PointId{99}, Vec2(0.1, 0.3)}};
        CHECK_THROWS_AS((void)withPoints(m, missing), std::out_of_range);
    }
}

TEST_CASE("uniformBody: needs a corner; one corner is a point mass")
{
    CHECK_THROWS_WITH_AS((void)uniformBody(1.0, {}), "uniformBody: a uniform body needs at least one point",
                         std::invalid_argument);
    const Vec2 one[] = {Vec2(0.5, 0.25)};
    const UniformBody body = uniformBody(2.0, one);
    CHECK(body.properties.com == Vec2(0.5, 0.25));
    CHECK(body.properties.inertia == 0.0);
    CHECK(body.properties.uniform);
    CHECK_FALSE(body.crossingEdges.has_value());
}
