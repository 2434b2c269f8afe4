// Row equations against finite differences: J = ∂Φ/∂q, c = d/dt(J)·q̇ along q(t) = q + q̇t,
// and Φ̈ = J q̈ + c along q(t) = q + q̇t + q̈t²/2; plus residual values by hand.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "dyad/assur/equations.hpp"
#include "support/builder.hpp"

using namespace dyad;

namespace {

constexpr double kPi = std::numbers::pi;

/// A mechanism carrying every row kind (not meant to move: only its rows are evaluated).
Mechanism allRowKinds()
{
    return test::MechanismBuilder("rows")
        .point("O", 0, 0)
        .point("P", 0.3, 0.4)
        .point("Q", 1.0, 0.6)
        .point("R", 1.2, 0.1)
        .point("S", 0.6, -0.2)
        .point("T", 0.8, 0.9)
        .ground({"O", "R"})
        .link("a", {"O", "P", "S"}, 1.0)
        .link("b", {"P", "Q", "T"}, 2.0)
        .link("c", {"R", "Q"}, 1.5)
        .revolute("O", "ground", "a")
        .revolute("P", "a", "b")
        .prismatic("pr", "b", "c", "R", 0.6, 0.8)
        .slot("sl", "a", "c", "Q", -0.28, 0.96)
        .joint("Rg", JointType::revolute, "c", "ground", "R", Vec2(1, 0))
        .angle("motor", "O")
        .angle("elbow", "P")
        .orientation("tilt", "b")
        .distance("cyl", "S", "a", "T", "b")
        .slide("ram", "pr")
        .force("push", "b", "T", 0.3, -1.0)
        .forceAlong("pull", "c", "Q", "R", "Q", false)
        .forceAlong("lift", "c", "Q", "R", "Q", true)
        .torque("shaft", "c")
        .build();
}

std::vector<ActuatorId> allActuators(const Mechanism& m)
{
    std::vector<ActuatorId> ids;
    for (std::uint32_t k = 0; k < m.actuators().size(); ++k) ids.push_back(ActuatorId{k});
    return ids;
}

std::vector<BodyState> randomState(const Mechanism& m, std::mt19937& rng)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<BodyState> bodies(m.links().size());
    for (std::size_t l = 0; l < bodies.size(); ++l) bodies[l].r = m.links()[l].origin;
    for (std::size_t l = 1; l < bodies.size(); ++l) {
        BodyState& b = bodies[l];
        b.r += 0.2 * Vec2(u(rng), u(rng));
        b.setAngle(0.8 * u(rng));
        b.v = Vec2(u(rng), u(rng));
        b.omega = 2.0 * u(rng);
        b.a = Vec2(u(rng), u(rng));
        b.alpha = 2.0 * u(rng);
    }
    return bodies;
}

/// q(t) = q + q̇ t + q̈ t²/2 for every moving body, velocities kept (for J·q̇).
std::vector<BodyState> alongPath(const std::vector<BodyState>& bodies, double t, bool withAcceleration)
{
    std::vector<BodyState> out = bodies;
    for (std::size_t l = 1; l < out.size(); ++l) {
        const BodyState& b = bodies[l];
        const double k = withAcceleration ? 0.5 * t * t : 0.0;
        out[l].r = b.r + t * b.v + k * b.a;
        out[l].setAngle(b.phi + t * b.omega + k * b.alpha);
        out[l].v = b.v + (withAcceleration ? t : 0.0) * b.a;
        out[l].omega = b.omega + (withAcceleration ? t : 0.0) * b.alpha;
    }
    return out;
}

double jacobianTimes(const RowTerms& terms, const Row& row, const std::vector<BodyState>& bodies, bool accelerations)
{
    double sum = 0.0;
    for (int side = 0; side < 2; ++side) {
        const BodyState& b = bodies[row.links[side].index()];
        const auto& d = side == 0 ? terms.d0 : terms.d1;
        if (accelerations)
            sum += d[0] * b.a.x() + d[1] * b.a.y() + d[2] * b.alpha;
        else
            sum += d[0] * b.v.x() + d[1] * b.v.y() + d[2] * b.omega;
    }
    return sum;
}

const char* kindName(RowKind kind)
{
    switch (kind) {
    case RowKind::pinX: return "pinX";
    case RowKind::pinY: return "pinY";
    case RowKind::parallel: return "parallel";
    case RowKind::onLine: return "onLine";
    case RowKind::driveAngle: return "driveAngle";
    case RowKind::driveOrientation: return "driveOrientation";
    case RowKind::driveDistance: return "driveDistance";
    case RowKind::driveSlide: return "driveSlide";
    case RowKind::lockForce: return "lockForce";
    case RowKind::lockTorque: return "lockTorque";
    }
    return "?";
}

/// The velocity-level quantity of a lock row, computed independently: e·v_P or ω.
double lockRate(const Mechanism& m, const Row& row, const std::vector<BodyState>& bodies)
{
    const Actuator& a = m.actuator(*row.actuator);
    const BodyState& b = bodies[a.link.index()];
    if (a.type == ActuatorType::torque) return b.omega;
    Vec2 e = a.direction;
    if (a.directionMode != DirectionMode::fixed) {
        Vec2 local = (m.point(a.points[1]).position - m.point(a.points[0]).position).normalized();
        if (a.directionMode == DirectionMode::normalTo) local = Vec2(-local.y(), local.x());
        e = b.turn(local);
    }
    return e.dot(b.velocity(m.local(a.link, a.at)));
}

}  // namespace

TEST_CASE("every row's Jacobian matches central differences of its residual")
{
    const Mechanism m = allRowKinds();
    const std::vector<ActuatorId> actuators = allActuators(m);
    const std::vector<Row> rows = constraintRows(m, actuators);
    std::mt19937 rng(7);
    const double h = 1e-6;
    int checked = 0;
    for (int trial = 0; trial < 5; ++trial) {
        const std::vector<BodyState> bodies = randomState(m, rng);
        for (const Row& row : rows) {
            const double x = row.actuator ? 0.37 : 0.0;
            const RowTerms terms = evaluateRow(m, row, bodies, x);
            for (int side = 0; side < 2; ++side) {
                const LinkId link = row.links[side];
                const auto& d = side == 0 ? terms.d0 : terms.d1;
                if (link == kGround) {
                    CHECK(d[0] == 0.0);
                    CHECK(d[1] == 0.0);
                    CHECK(d[2] == 0.0);
                    continue;
                }
                for (int c = 0; c < 3; ++c) {
                    double fd;
                    if (row.holonomic()) {
                        auto plus = bodies, minus = bodies;
                        if (c < 2) {
                            plus[link.index()].r[c] += h;
                            minus[link.index()].r[c] -= h;
                        }
                        else {
                            plus[link.index()].setAngle(bodies[link.index()].phi + h);
                            minus[link.index()].setAngle(bodies[link.index()].phi - h);
                        }
                        fd = (evaluateRow(m, row, plus, x).residual - evaluateRow(m, row, minus, x).residual) / (2 * h);
                    }
                    else {
                        // Velocity-level rows: J is ∂(rate)/∂q̇ of the rate e·v_P (or ω).
                        auto plus = bodies, minus = bodies;
                        if (c < 2) {
                            plus[link.index()].v[c] += h;
                            minus[link.index()].v[c] -= h;
                        }
                        else {
                            plus[link.index()].omega += h;
                            minus[link.index()].omega -= h;
                        }
                        fd = (lockRate(m, row, plus) - lockRate(m, row, minus)) / (2 * h);
                    }
                    INFO(kindName(row.kind), " link ", link.index(), " coordinate ", c);
                    CHECK(d[c] == doctest::Approx(fd).epsilon(1e-7).scale(1.0));
                    ++checked;
                }
            }
        }
    }
    CHECK(checked > 100);
}

TEST_CASE("every row's quadratic term is d/dt(J)·q̇, and Φ̈ = J q̈ + c")
{
    const Mechanism m = allRowKinds();
    const std::vector<Row> rows = constraintRows(m, allActuators(m));
    std::mt19937 rng(11);
    for (int trial = 0; trial < 5; ++trial) {
        const std::vector<BodyState> bodies = randomState(m, rng);
        for (const Row& row : rows) {
            INFO(kindName(row.kind));
            const RowTerms terms = evaluateRow(m, row, bodies, 0.2);
            // c = d/dt (J q̇) with q̈ = 0
            const double h = 1e-5;
            const auto plus = alongPath(bodies, h, false);
            const auto minus = alongPath(bodies, -h, false);
            const double fd = (jacobianTimes(evaluateRow(m, row, plus, 0.2), row, plus, false) -
                               jacobianTimes(evaluateRow(m, row, minus, 0.2), row, minus, false)) /
                              (2 * h);
            CHECK(terms.quadratic == doctest::Approx(fd).epsilon(1e-7).scale(1.0));
            // Lock rows: J q̇ is the actuator's rate, computed independently.
            if (!row.holonomic())
                CHECK(jacobianTimes(terms, row, bodies, false) == doctest::Approx(lockRate(m, row, bodies)));
            if (!row.holonomic()) continue;
            // Φ̈ along a path with accelerations (second central difference).
            const double h2 = 1e-4;
            const double f0 = evaluateRow(m, row, bodies, 0.2).residual;
            const double fp = evaluateRow(m, row, alongPath(bodies, h2, true), 0.2).residual;
            const double fm = evaluateRow(m, row, alongPath(bodies, -h2, true), 0.2).residual;
            const double second = (fp - 2 * f0 + fm) / (h2 * h2);
            CHECK(jacobianTimes(terms, row, bodies, true) + terms.quadratic ==
                  doctest::Approx(second).epsilon(1e-5).scale(1.0));
        }
    }
}

TEST_CASE("drawn coordinates follow the README's Conventions; a rigid motion of the drawing keeps relative rows")
{
    const Mechanism m = allRowKinds();
    const auto id = [&](const char* name) { return m.actuatorId(name); };
    // motor at O [ground, a]: direction O→P (a's first other point) minus the x axis.
    CHECK(drawnCoordinate(m, id("motor")) == doctest::Approx(std::atan2(0.4, 0.3)));
    // elbow at P [a, b]: direction P→Q (b) minus direction P→O (a's first point other than P).
    CHECK(drawnCoordinate(m, id("elbow")) == doctest::Approx(std::atan2(0.2, 0.7) - std::atan2(-0.4, -0.3)));
    CHECK(drawnCoordinate(m, id("tilt")) == doctest::Approx(std::atan2(0.2, 0.7)));
    CHECK(drawnCoordinate(m, id("cyl")) == doctest::Approx(std::hypot(0.2, 1.1)));
    CHECK(drawnCoordinate(m, id("ram")) == 0.0);

    // Every moving body carried by one rigid motion (turn by theta, then shift) of the
    // drawing: a row between two moving bodies measures their relative geometry, which the
    // motion keeps (the joint rows vanish, the drivers keep their drawn coordinate); a row
    // to ground sees the turn (the motor's and the tilt's angles grow by theta).
    const double theta = 0.7;
    const Vec2 shift(0.25, -0.4);
    std::vector<BodyState> moved(m.links().size());
    for (std::size_t l = 1; l < moved.size(); ++l) {
        moved[l].setAngle(theta);
        moved[l].r = moved[l].turn(m.links()[l].origin) + shift;
    }
    int relative = 0;
    for (const Row& row : constraintRows(m, allActuators(m))) {
        INFO(kindName(row.kind));
        if (!row.holonomic()) continue;
        const bool coordinate = row.actuator && m.actuator(*row.actuator).hasCoordinate();
        const double x = coordinate ? drawnCoordinate(m, *row.actuator) : 0.0;
        const double residual = evaluateRow(m, row, moved, x).residual;
        if (row.links[0] != kGround && row.links[1] != kGround) {
            CHECK(std::abs(residual) < 1e-14);
            ++relative;
        }
        else if (row.kind == RowKind::driveAngle || row.kind == RowKind::driveOrientation)
            CHECK(residual == doctest::Approx(theta));
    }
    CHECK(relative >= 8);  // P (2), pr (2), sl (1), elbow, cyl, ram
}

TEST_CASE("residual values by hand, and angle residuals wrap whole turns")
{
    const Mechanism m = allRowKinds();
    const std::vector<ActuatorId> actuators = allActuators(m);
    const std::vector<Row> rows = constraintRows(m, actuators);
    std::mt19937 rng(3);
    const std::vector<BodyState> bodies = randomState(m, rng);
    const LinkId a = m.linkId("a"), b = m.linkId("b"), c = m.linkId("c");
    const auto pointOn = [&](LinkId l, const char* p) { return bodies[l.index()].position(m.local(l, m.pointId(p))); };
    for (const Row& row : rows) {
        const RowTerms t = evaluateRow(m, row, bodies, 0.3);
        if (row.kind == RowKind::pinX && row.joint == m.jointId("P"))
            CHECK(t.residual == doctest::Approx((pointOn(a, "P") - pointOn(b, "P")).x()));
        if (row.kind == RowKind::pinY && row.joint == m.jointId("Rg"))
            CHECK(t.residual == doctest::Approx(pointOn(c, "R").y() - m.point(m.pointId("R")).position.y()));
        if (row.kind == RowKind::driveDistance)
            CHECK(t.residual == doctest::Approx((pointOn(b, "T") - pointOn(a, "S")).norm() - 0.3));
        if (row.kind == RowKind::onLine && row.joint == m.jointId("sl")) {
            // line of slot sl fixed in a through Q as drawn, normal = axis⊥ turned with a
            const Vec2 axis = Vec2(-0.28, 0.96).normalized();
            const Vec2 n = bodies[a.index()].turn(Vec2(-axis.y(), axis.x()));
            CHECK(t.residual == doctest::Approx(n.dot(pointOn(c, "Q") - pointOn(a, "Q"))));
        }
        if (row.kind == RowKind::driveSlide) {
            const Vec2 u = bodies[b.index()].turn(Vec2(0.6, 0.8));
            CHECK(t.residual == doctest::Approx(u.dot(pointOn(c, "R") - pointOn(b, "R")) - 0.3));
        }
        if (row.kind == RowKind::driveAngle || row.kind == RowKind::driveOrientation) {
            const double shifted = evaluateRow(m, row, bodies, 0.3 + 4 * kPi).residual;
            CHECK(shifted == doctest::Approx(t.residual));
            CHECK(t.residual > -kPi);
            CHECK(t.residual <= kPi);
            const double offset = drawnCoordinate(m, *row.actuator);
            const double raw = row.kind == RowKind::driveAngle
                                   ? offset + bodies[row.links[1].index()].phi - bodies[row.links[0].index()].phi - 0.3
                                   : offset + bodies[row.links[1].index()].phi - 0.3;
            CHECK(std::remainder(t.residual - raw, 2 * kPi) == doctest::Approx(0.0).scale(1.0));
        }
        if (!row.holonomic()) CHECK(t.residual == 0.0);
    }
}
