// Body wrenches of everything but the constraints (docs/numerics.md): gravity at
// the centre of mass, point forces, torques, springs/dampers and the d'Alembert inertia
// −m·a_G, −I·α; all reduced to each body's frame origin.
#include <cmath>

#include "dyad/dynamics/kinetostatics.hpp"

namespace dyad {

namespace {

void addForce(std::vector<Wrench>& out, LinkId link, const BodyState& body, const Vec2& at, const Vec2& force)
{
    Wrench& w = out[link.index()];
    w.force += force;
    w.moment += cross(at - body.r, force);
}

}  // namespace

namespace {

void addLoads(const Mechanism& mechanism, std::span<const BodyState> bodies, std::vector<Wrench>& out);

}  // namespace

void bodyWrenches(const Mechanism& mechanism, std::span<const BodyState> bodies, AnalysisMode mode,
                  std::vector<Wrench>& out)
{
    out.resize(mechanism.links().size());
    for (Wrench& w : out) w = Wrench{};
    if (mode == AnalysisMode::kinematic) return;

    for (std::uint32_t l = 1; l < mechanism.links().size(); ++l) {
        const Link& link = mechanism.links()[l];
        if (!link.mass) continue;
        addMassWrench({l, link.mass->mass, link.mass->com - link.origin, link.mass->inertia}, bodies[l],
                      mechanism.gravity(), mode == AnalysisMode::kinetostatic, out[l]);
    }
    addLoads(mechanism, bodies, out);
}

void bodyWrenches(const Mechanism& mechanism, std::span<const BodyState> bodies, AnalysisMode mode,
                  std::span<const MassTerm> masses, std::vector<Wrench>& out)
{
    out.resize(mechanism.links().size());
    for (Wrench& w : out) w = Wrench{};
    if (mode == AnalysisMode::kinematic) return;
    const Vec2 gravity = mechanism.gravity();
    const bool inertial = mode == AnalysisMode::kinetostatic;
    for (const MassTerm& m : masses) addMassWrench(m, bodies[m.link], gravity, inertial, out[m.link]);
    addLoads(mechanism, bodies, out);
}

namespace {

void addLoads(const Mechanism& mechanism, std::span<const BodyState> bodies, std::vector<Wrench>& out)
{
    for (const Load& load : mechanism.loads()) {
        switch (load.type) {
        case LoadType::force: {
            const BodyState& body = bodies[load.link.index()];
            const Vec2 at = body.position(mechanism.local(load.link, load.at));
            addForce(out, load.link, body, at, load.followsLink ? body.turn(load.value) : load.value);
            break;
        }
        case LoadType::torque: out[load.link.index()].moment += load.torque; break;
        case LoadType::spring: {
            // Tension T = k(|d| − L0) + c·d|d|/dt pulls the two points together.
            const BodyState& b0 = bodies[load.links[0].index()];
            const BodyState& b1 = bodies[load.links[1].index()];
            const Vec2 s0 = mechanism.local(load.links[0], load.points[0]);
            const Vec2 s1 = mechanism.local(load.links[1], load.points[1]);
            const Vec2 p0 = b0.position(s0);
            const Vec2 p1 = b1.position(s1);
            const Vec2 d = p1 - p0;
            const double length = d.norm();
            if (!(length > 0.0)) break;  // coincident points: the force has no direction
            const Vec2 e = d / length;
            const double lengthRate = e.dot(b1.velocity(s1) - b0.velocity(s0));
            const double tension = load.stiffness * (length - load.restLength) + load.damping * lengthRate;
            addForce(out, load.links[0], b0, p0, tension * e);
            addForce(out, load.links[1], b1, p1, -tension * e);
            break;
        }
        }
    }
    out[kGround.index()] = Wrench{};
}

}  // namespace

}  // namespace dyad
