// The benchmarks' four-bar (samples/fourbar.yaml: Grashof, Q = (0.9, 0.65)), shared by
// bench_kinematics and bench_simbody.
#pragma once

#include <cmath>

#include "mechanisms.hpp"

namespace dyad::bench {

/// The crank turns a full turn in 37 steps at 10 rad/s, 3 rad/s²; masses 1, 2, 1.5 kg.
inline Mechanism grashofFourBar()
{
    namespace mech = dyad::test::mechanisms;
    test::MechanismBuilder b("four-bar");
    b.point("O", 0, 0).point("P", 0.2, 0.3).point("Q", 0.9, 0.65).point("R", 1, 0);
    b.ground({"O", "R"});
    b.link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0).link("rocker", {"R", "Q"}, 1.5);
    b.revolute("O", "ground", "crank").revolute("P", "crank", "coupler");
    b.revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker");
    b.angle("motor", "O");
    const double start = std::atan2(0.3, 0.2);
    b.drive("motor", start, start + mech::kTurn, 37, 10.0, 3.0);
    return b.build();
}

}  // namespace dyad::bench
