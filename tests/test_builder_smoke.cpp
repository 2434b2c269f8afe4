#include <doctest/doctest.h>

#include "support/builder.hpp"

using namespace dyad;

TEST_CASE("the test builder makes a four-bar with one DOF")
{
    const Mechanism m = test::MechanismBuilder("four-bar")
                            .point("O", 0, 0).point("P", 0.2, 0.3).point("Q", 0.9, 0.55).point("R", 1, 0)
                            .ground({"O", "R"}).link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0)
                            .link("rocker", {"R", "Q"}, 1.5)
                            .revolute("O", "ground", "crank").revolute("P", "crank", "coupler")
                            .revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker")
                            .angle("motor", "O").drive("motor", 0, 1, 3)
                            .build();
    CHECK(m.mobility() == 1);
    CHECK(m.links().size() == 4);
    CHECK(m.link(m.linkId("crank")).theta0 == doctest::Approx(std::atan2(0.3, 0.2)));
    CHECK(m.lengthScale() == doctest::Approx(1.0));
}
