// A small fluent builder of MechanismSpec for tests (no file needed):
//   auto m = MechanismBuilder("four-bar")
//                .point("O", 0, 0).point("P", 0.2, 0.3).point("Q", 0.9, 0.55).point("R", 1, 0)
//                .ground({"O", "R"}).link("crank", {"O", "P"}, 1.0).link("coupler", {"P", "Q"}, 2.0)
//                .link("rocker", {"R", "Q"}, 1.5)
//                .revolute("O", "ground", "crank").revolute("P", "crank", "coupler")
//                .revolute("Q", "coupler", "rocker").revolute("R", "ground", "rocker")
//                .angle("motor", "O").drive("motor", from, to, steps, speed, acceleration)
//                .build();
#pragma once

#include <initializer_list>
#include <string>
#include <utility>

#include "dyad/core/mechanism.hpp"

namespace dyad::test {

class MechanismBuilder {
public:
    explicit MechanismBuilder(std::string name = "test")
    {
        spec_.name = std::move(name);
        spec_.links.push_back(Link{"ground", {}, std::nullopt, std::nullopt, {}, 0.0, {}});
    }

    MechanismBuilder& point(const std::string& name, double x, double y)
    {
        spec_.points.push_back(Point{name, Vec2(x, y)});
        return *this;
    }
    MechanismBuilder& ground(std::initializer_list<std::string> points)
    {
        for (const auto& p : points) spec_.links[0].points.push_back(pointId(p));
        return *this;
    }
    /// A link; mass > 0 makes it a uniform bar between its first two points (I = mL²/12),
    /// or a point mass at its only point; mass 0 = massless.
    MechanismBuilder& link(const std::string& name, std::initializer_list<std::string> points, double mass = 0.0)
    {
        Link l;
        l.name = name;
        for (const auto& p : points) l.points.push_back(pointId(p));
        if (mass > 0.0) {
            MassProperties m;
            m.mass = mass;
            const Vec2 a = spec_.points[l.points[0].index()].position;
            const Vec2 b = l.points.size() > 1 ? spec_.points[l.points[1].index()].position : a;
            m.com = 0.5 * (a + b);
            m.inertia = mass * (b - a).squaredNorm() / 12.0;
            l.mass = m;
        }
        spec_.links.push_back(l);
        return *this;
    }
    /// Explicit mass properties for the last added link.
    MechanismBuilder& mass(double mass, double comX, double comY, double inertia)
    {
        spec_.links.back().mass = MassProperties{mass, Vec2(comX, comY), inertia};
        return *this;
    }
    MechanismBuilder& revolute(const std::string& at, const std::string& a, const std::string& b)
    {
        return joint(at, JointType::revolute, a, b, at, Vec2(1, 0));
    }
    MechanismBuilder& prismatic(const std::string& name, const std::string& a, const std::string& b,
                                const std::string& at, double ax, double ay)
    {
        return joint(name, JointType::prismatic, a, b, at, Vec2(ax, ay));
    }
    MechanismBuilder& slot(const std::string& name, const std::string& a, const std::string& b, const std::string& at,
                           double ax, double ay)
    {
        return joint(name, JointType::slot, a, b, at, Vec2(ax, ay));
    }
    MechanismBuilder& joint(const std::string& name, JointType type, const std::string& a, const std::string& b,
                            const std::string& at, Vec2 axis)
    {
        spec_.joints.push_back(Joint{name, type, {linkId(a), linkId(b)}, pointId(at), axis, {}});
        return *this;
    }
    MechanismBuilder& angle(const std::string& name, const std::string& joint)
    {
        Actuator a;
        a.name = name;
        a.type = ActuatorType::angle;
        a.joint = jointId(joint);
        spec_.actuators.push_back(a);
        return *this;
    }
    MechanismBuilder& slide(const std::string& name, const std::string& joint)
    {
        Actuator a;
        a.name = name;
        a.type = ActuatorType::slide;
        a.joint = jointId(joint);
        spec_.actuators.push_back(a);
        return *this;
    }
    MechanismBuilder& orientation(const std::string& name, const std::string& link)
    {
        Actuator a;
        a.name = name;
        a.type = ActuatorType::orientation;
        a.link = linkId(link);
        spec_.actuators.push_back(a);
        return *this;
    }
    MechanismBuilder& torque(const std::string& name, const std::string& link)
    {
        Actuator a;
        a.name = name;
        a.type = ActuatorType::torque;
        a.link = linkId(link);
        spec_.actuators.push_back(a);
        return *this;
    }
    MechanismBuilder& distance(const std::string& name, const std::string& p0, const std::string& link0,
                               const std::string& p1, const std::string& link1)
    {
        Actuator a;
        a.name = name;
        a.type = ActuatorType::distance;
        a.points = {pointId(p0), pointId(p1)};
        a.links = {linkId(link0), linkId(link1)};
        spec_.actuators.push_back(a);
        return *this;
    }
    /// Force actuator at `at` on `link`, fixed global direction.
    MechanismBuilder& force(const std::string& name, const std::string& link, const std::string& at, double dx,
                            double dy)
    {
        Actuator a;
        a.name = name;
        a.type = ActuatorType::force;
        a.link = linkId(link);
        a.at = pointId(at);
        a.direction = Vec2(dx, dy).normalized();
        spec_.actuators.push_back(a);
        return *this;
    }
    /// Force actuator along (or normal to) X→Y, two points of the link, turning with it.
    MechanismBuilder& forceAlong(const std::string& name, const std::string& link, const std::string& at,
                                 const std::string& x, const std::string& y, bool normal)
    {
        Actuator a;
        a.name = name;
        a.type = ActuatorType::force;
        a.link = linkId(link);
        a.at = pointId(at);
        a.directionMode = normal ? DirectionMode::normalTo : DirectionMode::along;
        a.points = {pointId(x), pointId(y)};
        spec_.actuators.push_back(a);
        return *this;
    }
    MechanismBuilder& drive(const std::string& actuator, double from, double to, int steps, double speed = 0.0,
                            double acceleration = 0.0)
    {
        spec_.motion.drivers.push_back(Driver{actuatorId(actuator), from, to, speed, acceleration});
        spec_.motion.steps = steps;
        return *this;
    }
    MechanismBuilder& pointForce(const std::string& link, const std::string& at, double fx, double fy,
                                 bool follows = false)
    {
        Load l;
        l.type = LoadType::force;
        l.link = linkId(link);
        l.at = pointId(at);
        l.value = Vec2(fx, fy);
        l.followsLink = follows;
        spec_.loads.push_back(l);
        return *this;
    }
    MechanismBuilder& torqueLoad(const std::string& link, double value)
    {
        Load l;
        l.type = LoadType::torque;
        l.link = linkId(link);
        l.torque = value;
        spec_.loads.push_back(l);
        return *this;
    }
    MechanismBuilder& spring(const std::string& link0, const std::string& p0, const std::string& link1,
                             const std::string& p1, double stiffness, double rest, double damping = 0.0)
    {
        Load l;
        l.type = LoadType::spring;
        l.links = {linkId(link0), linkId(link1)};
        l.points = {pointId(p0), pointId(p1)};
        l.stiffness = stiffness;
        l.restLength = rest;
        l.damping = damping;
        spec_.loads.push_back(l);
        return *this;
    }
    MechanismBuilder& gravity(double gx, double gy)
    {
        spec_.gravity = Vec2(gx, gy);
        return *this;
    }
    MechanismBuilder& analysis(AnalysisMode mode)
    {
        spec_.analysis = mode;
        return *this;
    }

    [[nodiscard]] MechanismSpec spec() const { return spec_; }
    [[nodiscard]] Mechanism build() const { return Mechanism(spec_); }

private:
    template <class IdType, class Vector>
    static IdType find(const Vector& v, const std::string& name)
    {
        for (std::uint32_t i = 0; i < v.size(); ++i)
            if (v[i].name == name) return IdType{i};
        throw std::out_of_range("builder: unknown name '" + name + "'");
    }
    PointId pointId(const std::string& n) const { return find<PointId>(spec_.points, n); }
    LinkId linkId(const std::string& n) const { return find<LinkId>(spec_.links, n); }
    JointId jointId(const std::string& n) const { return find<JointId>(spec_.joints, n); }
    ActuatorId actuatorId(const std::string& n) const { return find<ActuatorId>(spec_.actuators, n); }

    MechanismSpec spec_;
};

}  // namespace dyad::test
