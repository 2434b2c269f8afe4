// The compiled program against Simbody 3.7 (an independent multibody engine) on the
// benchmarks' four-bar (samples/bench/simbody_fourbar.cpp: prescribed crank motion, loop
// closed by constraints, the motion's torque and the mobilizers' and constraint's
// reactions): at every configuration of the motion the crank torque, the four pin forces
// and ω, α of coupler and rocker agree to 1e-9. Skipped when Simbody is not installed
// (Debian libsimbody-dev).
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>

#ifdef DYAD_HAVE_SIMBODY
#include "bench_support.hpp"
#include "dyad/dynamics/program.hpp"
#include "fourbar.hpp"
#include "simbody_fourbar.hpp"
constexpr bool kHaveSimbody = true;
#else
constexpr bool kHaveSimbody = false;
#endif

TEST_CASE("Simbody's four-bar: the program's torque, pin forces, rates and accelerations to 1e-9" *
          doctest::skip(!kHaveSimbody))
{
#ifdef DYAD_HAVE_SIMBODY
    using namespace dyad;
    const Mechanism m = bench::grashofFourBar();
    const bench::Pass pass = bench::motionPass(m);
    const Program program = compile(m, decompose(m, bench::motionActuators(m)));
    REQUIRE(toString(program.kernel(0)) == "crank");  // the closed-form kernels, not the Newton solve
    REQUIRE(toString(program.kernel(1)) == "RRR");
    ProgramState state(program);
    bench::FourBarModel model;
    const auto point = [&](const char* name) {
        const Vec2 p = m.points()[m.pointId(name).index()].position;
        return bench::FourBarModel::Point{p.x(), p.y()};
    };
    model.O = point("O");
    model.P = point("P");
    model.Q = point("Q");
    model.R = point("R");
    const char* links[] = {"crank", "coupler", "rocker"};
    for (int k = 0; k < 3; ++k) {
        const MassProperties& mass = *m.links()[m.linkId(links[k]).index()].mass;
        model.mass[k] = mass.mass;
        model.inertia[k] = mass.inertia;
        model.com[k] = {mass.com.x(), mass.com.y()};
    }
    model.gravity = {m.gravity().x(), m.gravity().y()};
    model.crankAngle = drawnCoordinate(m, ActuatorId{0});
    bench::SimbodyFourBar simbody(model);

    const LinkId coupler = m.linkId("coupler"), rocker = m.linkId("rocker");
    const std::array<JointId, 4> joints{m.jointId("O"), m.jointId("P"), m.jointId("Q"), m.jointId("R")};
    double force = 0.0, worstForce = 0.0, worstTorque = 0.0, worstRate = 0.0;
    std::vector<std::array<double, 2>> torques;
    for (std::size_t k = 0; k < pass.size(); ++k) {
        REQUIRE(evaluate(program, state, pass.x[k], pass.xd[k], pass.xdd[k]).ok());
        bench::FourBarResult r;
        simbody.solve(pass.x[k][0], pass.xd[k][0], pass.xdd[k][0], r);
        const std::array<std::array<double, 2>, 4> theirs{r.FO, r.FP, r.FQ, r.FR};
        for (int j = 0; j < 4; ++j) {
            const Vec2 mine = state.reaction(joints[j]).force;
            force = std::max(force, mine.norm());
            worstForce = std::max(worstForce, (mine - Vec2(theirs[j][0], theirs[j][1])).norm());
        }
        torques.push_back({state.efforts()[0], r.torque});
        const auto rate = [](double mine, double theirs) { return std::abs(mine - theirs) / (1.0 + std::abs(mine)); };
        worstRate =
            std::max({worstRate, rate(state.body(coupler).omega, r.omega2), rate(state.body(rocker).omega, r.omega3),
                      rate(state.body(coupler).alpha, r.alpha2), rate(state.body(rocker).alpha, r.alpha3)});
    }
    for (const auto& [mine, theirs] : torques)
        worstTorque = std::max(worstTorque, std::abs(mine - theirs) / (force * m.lengthScale()));
    REQUIRE(force > 1.0);  // the comparison is of real forces (gravity and inertia load every pin)
    CHECK(worstForce / force < 1e-9);
    CHECK(worstTorque < 1e-9);
    CHECK(worstRate < 1e-9);
#endif
}
