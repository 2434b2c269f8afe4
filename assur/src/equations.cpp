// The constraint geometry of every row kind (docs/numerics.md;
// sign conventions of the README's Conventions). Notation: a body's state is (r, phi), a body-fixed
// point with local s is P = r + R s, d = R s, v_P = v + ω d⊥, a_P = a + α d⊥ − ω² d.
// The Jacobian entries are ∂Φ/∂(x, y, phi) of each of the row's two links; the quadratic
// term c is the part of Φ̈ without accelerations: Φ̈ = J q̈ + c (for driver rows Φ̈ also
// contains −ẍ, which the solver adds).
#include "dyad/assur/equations.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace dyad {

namespace {

constexpr double kPi = std::numbers::pi;

/// Wraps an angle to (−π, π].
double wrapAngle(double angle)
{
    if (angle > -kPi && angle <= kPi) return angle;
    double wrapped = std::remainder(angle, 2.0 * kPi);  // in [−π, π]
    if (wrapped <= -kPi) wrapped += 2.0 * kPi;
    return wrapped;
}

void setPartials(std::array<double, 3>& out, const Vec2& translation, double rotation)
{
    out = {translation.x(), translation.y(), rotation};
}

/// A body-fixed point of one link in the current state: d = R s, P = r + d.
struct BodyPoint {
    Vec2 d;
    Vec2 position;
    Vec2 velocity;
};

BodyPoint bodyPoint(const BodyState& body, const Vec2& local)
{
    const Vec2 d = body.turn(local);
    return {d, body.r + d, body.v + body.omega * perp(d)};
}

/// Rows of a line fixed in links[0] (through Q = the joint's `at` point as drawn) and
/// the joint point P of links[1]: Φ = w·(P_B − Q_A), w = R_A w_local.
RowTerms lineRow(const Mechanism& mechanism, const Row& row, std::span<const BodyState> bodies,
                 const Vec2& directionLocal)
{
    const Joint& joint = mechanism.joint(*row.joint);
    const LinkId linkA = row.links[0];
    const LinkId linkB = row.links[1];
    const BodyState& A = bodies[linkA.index()];
    const BodyState& B = bodies[linkB.index()];
    const BodyPoint q = bodyPoint(A, mechanism.local(linkA, joint.at));
    const BodyPoint p = bodyPoint(B, mechanism.local(linkB, joint.at));
    const Vec2 w = A.turn(directionLocal);
    const Vec2 d = p.position - q.position;
    const Vec2 dDot = p.velocity - q.velocity;

    RowTerms terms;
    terms.residual = w.dot(d);
    if (linkA != kGround) setPartials(terms.d0, -w, perp(w).dot(d) - w.dot(perp(q.d)));
    if (linkB != kGround) setPartials(terms.d1, w, w.dot(perp(p.d)));
    const double omegaA = A.omega;
    const double omegaB = B.omega;
    terms.quadratic = -omegaA * omegaA * w.dot(d) + 2.0 * omegaA * perp(w).dot(dDot) +
                      w.dot(-omegaB * omegaB * p.d + omegaA * omegaA * q.d);
    return terms;
}

/// The unit direction of a force actuator in the current state, and its rate.
void forceDirection(const Mechanism& mechanism, const Actuator& actuator, const BodyState& body, Vec2& e, Vec2& eDot)
{
    if (actuator.directionMode == DirectionMode::fixed) {
        e = actuator.direction.normalized();
        eDot = Vec2::Zero();
        return;
    }
    Vec2 local = (mechanism.point(actuator.points[1]).position - mechanism.point(actuator.points[0]).position);
    local.normalize();
    if (actuator.directionMode == DirectionMode::normalTo) local = perp(local);
    e = body.turn(local);
    eDot = body.omega * perp(e);
}

}  // namespace

RowTerms evaluateRow(const Mechanism& mechanism, const Row& row, std::span<const BodyState> bodies, double x)
{
    const LinkId link0 = row.links[0];
    const LinkId link1 = row.links[1];
    const BodyState& body0 = bodies[link0.index()];
    const BodyState& body1 = bodies[link1.index()];
    RowTerms terms;

    switch (row.kind) {
    case RowKind::pinX:
    case RowKind::pinY: {
        // Φ = P on links[0] − P on links[1]
        const PointId at = mechanism.joint(*row.joint).at;
        const BodyPoint p0 = bodyPoint(body0, mechanism.local(link0, at));
        const BodyPoint p1 = bodyPoint(body1, mechanism.local(link1, at));
        const int axis = row.kind == RowKind::pinX ? 0 : 1;
        const Vec2 unit = axis == 0 ? Vec2(1.0, 0.0) : Vec2(0.0, 1.0);
        terms.residual = p0.position[axis] - p1.position[axis];
        if (link0 != kGround) setPartials(terms.d0, unit, perp(p0.d)[axis]);
        if (link1 != kGround) setPartials(terms.d1, -unit, -perp(p1.d)[axis]);
        const Vec2 c = -body0.omega * body0.omega * p0.d + body1.omega * body1.omega * p1.d;
        terms.quadratic = c[axis];
        return terms;
    }
    case RowKind::parallel:
        terms.residual = wrapAngle(body1.phi - body0.phi);
        if (link0 != kGround) terms.d0 = {0.0, 0.0, -1.0};
        if (link1 != kGround) terms.d1 = {0.0, 0.0, 1.0};
        return terms;
    case RowKind::onLine: return lineRow(mechanism, row, bodies, perp(mechanism.joint(*row.joint).axis));
    case RowKind::driveSlide: {
        const Actuator& actuator = mechanism.actuator(*row.actuator);
        Row jointRow = row;
        jointRow.joint = actuator.joint;
        terms = lineRow(mechanism, jointRow, bodies, mechanism.joint(actuator.joint).axis);
        terms.residual -= x;
        return terms;
    }
    case RowKind::driveAngle: {
        const double offset = drawnCoordinate(mechanism, *row.actuator);
        terms.residual = wrapAngle(offset + body1.phi - body0.phi - x);
        if (link0 != kGround) terms.d0 = {0.0, 0.0, -1.0};
        if (link1 != kGround) terms.d1 = {0.0, 0.0, 1.0};
        return terms;
    }
    case RowKind::driveOrientation:
        terms.residual = wrapAngle(mechanism.link(link1).theta0 + body1.phi - x);
        if (link1 != kGround) terms.d1 = {0.0, 0.0, 1.0};
        return terms;
    case RowKind::driveDistance: {
        const Actuator& actuator = mechanism.actuator(*row.actuator);
        const BodyPoint p0 = bodyPoint(body0, mechanism.local(link0, actuator.points[0]));
        const BodyPoint p1 = bodyPoint(body1, mechanism.local(link1, actuator.points[1]));
        const Vec2 d = p1.position - p0.position;
        const Vec2 dDot = p1.velocity - p0.velocity;
        const double length = d.norm();
        terms.residual = length - x;
        if (!(length > 0.0)) return terms;  // coincident points: no direction (a zero row, caught as singular)
        const Vec2 e = d / length;
        if (link0 != kGround) setPartials(terms.d0, -e, -e.dot(perp(p0.d)));
        if (link1 != kGround) setPartials(terms.d1, e, e.dot(perp(p1.d)));
        const double along = e.dot(dDot);
        terms.quadratic = (dDot.squaredNorm() - along * along) / length +
                          e.dot(-body1.omega * body1.omega * p1.d + body0.omega * body0.omega * p0.d);
        return terms;
    }
    case RowKind::lockForce: {
        // Velocity level only: J q̇ = e·v_P. Its quadratic term is the exact one of
        // d/dt(e·v_P) = J q̈ + ė·v_P − ω² e·d (ė = ω e⊥ when e turns with the link).
        const Actuator& actuator = mechanism.actuator(*row.actuator);
        const BodyPoint p = bodyPoint(body1, mechanism.local(link1, actuator.at));
        Vec2 e, eDot;
        forceDirection(mechanism, actuator, body1, e, eDot);
        if (link1 != kGround) setPartials(terms.d1, e, e.dot(perp(p.d)));
        terms.quadratic = eDot.dot(p.velocity) - body1.omega * body1.omega * e.dot(p.d);
        return terms;
    }
    case RowKind::lockTorque:
        if (link1 != kGround) terms.d1 = {0.0, 0.0, 1.0};
        return terms;
    }
    throw std::invalid_argument(fmt::format("evaluateRow: unknown row kind {}", static_cast<int>(row.kind)));
}

}  // namespace dyad
