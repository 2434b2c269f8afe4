// The immutable model of a planar mechanism: topology, geometry of the drawn (assembly)
// configuration, mass properties, actuators, loads and the prescribed motion.
//
// Frames. Every link has a body frame whose origin is its first point (ground: the
// global origin) and whose axes are parallel to the global axes in the drawn
// configuration. A link's pose is therefore (x, y, phi) with phi = 0 as drawn, and a
// body-fixed point's local coordinates are its drawn position minus the link's origin.
// The angle reported to users (`theta`) is phi plus the drawn direction of the link's
// line (the README's Conventions).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "dyad/core/errors.hpp"
#include "dyad/core/geometry.hpp"
#include "dyad/core/ids.hpp"

namespace dyad {

struct Point {
    std::string name;
    Vec2 position;             ///< global, in the drawn configuration [m]
    SourceLocation where{};    ///< where the point is defined in the model file (if loaded)
    bool constructed = false;  ///< given by construction in the file (from two points, on a line, ...)
};

struct MassProperties {
    double mass = 0.0;     ///< [kg], > 0
    Vec2 com{0.0, 0.0};    ///< centre of mass, global in the drawn configuration [m]
    double inertia = 0.0;  ///< about the centre of mass [kg·m²], >= 0
    /// A uniform body (mass given without com): com and inertia follow the link's points
    /// (withPoints in dyad/core/variant.hpp recomputes them).
    bool uniform = false;
};

struct Link {
    std::string name;
    std::vector<PointId> points;                 ///< body-fixed points, in file order
    std::optional<MassProperties> mass;          ///< nullopt: massless (carries no inertia, no weight)
    std::optional<std::array<PointId, 2>> line;  ///< explicit `line:`; else first two points
    Vec2 origin{0.0, 0.0};                       ///< drawn position of the frame origin (first point; ground: 0,0)
    double theta0 = 0.0;                         ///< drawn direction of the link's line (0 if it has none)
    SourceLocation where;

    [[nodiscard]] bool hasPoint(PointId p) const;
};

enum class JointType { revolute, prismatic, slot };
std::string_view toString(JointType type);

struct Joint {
    std::string name;
    JointType type = JointType::revolute;
    std::array<LinkId, 2> links{};  ///< reaction reported is exerted by links[0] on links[1]
    PointId at;                     ///< the pin (revolute: on both links; prismatic/slot: on links[1])
    Vec2 axis{1.0, 0.0};            ///< unit axis, fixed in links[0] (prismatic, slot), as drawn
    SourceLocation where;
};

enum class ActuatorType { angle, orientation, distance, slide, force, torque };
std::string_view toString(ActuatorType type);

/// How a force actuator's direction is given (the README's Conventions).
enum class DirectionMode { fixed, along, normalTo };

struct Actuator {
    std::string name;
    ActuatorType type = ActuatorType::angle;
    JointId joint;                    ///< angle (revolute), slide (prismatic)
    LinkId link;                      ///< orientation, force, torque
    std::array<PointId, 2> points{};  ///< distance: the two end points; force along/normal_to: X, Y
    std::array<LinkId, 2> links{};    ///< distance: the link each end point is taken on
    PointId at;                       ///< force: point of application (on `link`)
    DirectionMode directionMode = DirectionMode::fixed;
    Vec2 direction{1.0, 0.0};  ///< force with DirectionMode::fixed: unit, global
    SourceLocation where;

    /// True for the actuators that have a coordinate and can prescribe a motion.
    [[nodiscard]] bool hasCoordinate() const;
};

enum class LoadType { force, torque, spring };

struct Load {
    LoadType type = LoadType::force;
    LinkId link;                      ///< force, torque
    PointId at;                       ///< force
    Vec2 value{0.0, 0.0};             ///< force [N], global as drawn
    bool followsLink = false;         ///< force turns with its link (`frame: link`)
    double torque = 0.0;              ///< torque [N·m], CCW positive
    std::array<LinkId, 2> links{};    ///< spring: point i is taken on link i
    std::array<PointId, 2> points{};  ///< spring
    double stiffness = 0.0;           ///< [N/m]
    double restLength = 0.0;          ///< [m]
    double damping = 0.0;             ///< [N·s/m]
    SourceLocation where;
};

/// One prescribed coordinate: it runs linearly from `from` to `to` over the motion's
/// steps; `speed` and `acceleration` are its first and second time derivatives at every step.
struct Driver {
    ActuatorId actuator;
    double from = 0.0;
    double to = 0.0;
    double speed = 0.0;
    double acceleration = 0.0;
    SourceLocation where{};      ///< where its `by:` stands in the model file (if loaded)
    SourceLocation fromWhere{};  ///< where its `from:` value stands (if loaded)
    std::string fromElement{};   ///< its `from` as an element path ("motion.from"; empty: built in code)
    // The units the file wrote from, to, speed and acceleration in (the listed spelling:
    // "deg", "mm", "rpm"); empty: a bare number (SI) or not given.
    std::string fromUnit{};
    std::string toUnit{};
    std::string speedUnit{};
    std::string accelerationUnit{};
};

struct Motion {
    std::vector<Driver> drivers;  ///< one per DOF
    int steps = 1;                ///< configurations along the path (>= 1)
    SourceLocation where;

    /// The value of driver d's coordinate at step k (0 <= k < steps).
    [[nodiscard]] double coordinate(std::size_t d, int k) const;
};

enum class AnalysisMode { kinematic, statics, kinetostatic };
std::string_view toString(AnalysisMode mode);

/// Everything needed to build a Mechanism; the loader fills it, tests may too.
struct MechanismSpec {
    std::string name;
    std::string sourceFile;
    Vec2 gravity{0.0, -9.81};
    std::vector<Point> points;
    std::vector<Link> links;  ///< links[0] must be ground
    std::vector<Joint> joints;
    std::vector<Actuator> actuators;
    std::vector<Load> loads;
    Motion motion;
    AnalysisMode analysis = AnalysisMode::kinetostatic;
    /// Slips found while reading the file (the loader's); the Mechanism constructor adds
    /// its own (a `from` more than a turn from the drawing, link lengths 10⁴× apart).
    std::vector<Warning> warnings;
};

/// Immutable mechanism. Build it from a MechanismSpec (checked: throws ModelError) or
/// with loadMechanism() (dyad/core/load.hpp).
class Mechanism {
public:
    explicit Mechanism(MechanismSpec spec);

    [[nodiscard]] const std::string& name() const { return spec_.name; }
    [[nodiscard]] const std::string& sourceFile() const { return spec_.sourceFile; }
    [[nodiscard]] const Vec2& gravity() const { return spec_.gravity; }
    [[nodiscard]] AnalysisMode analysis() const { return spec_.analysis; }
    [[nodiscard]] const Motion& motion() const { return spec_.motion; }

    [[nodiscard]] std::span<const Point> points() const { return spec_.points; }
    [[nodiscard]] std::span<const Link> links() const { return spec_.links; }
    [[nodiscard]] std::span<const Joint> joints() const { return spec_.joints; }
    [[nodiscard]] std::span<const Actuator> actuators() const { return spec_.actuators; }
    [[nodiscard]] std::span<const Load> loads() const { return spec_.loads; }
    /// What looks like a slip but does not stop the model (docs/model-format.md, "Warnings"):
    /// the loader's, then the constructor's, in the order found.
    [[nodiscard]] std::span<const Warning> warnings() const { return spec_.warnings; }

    // Inline: these are on every solver's hot path. Bounds-checked (std::out_of_range).
    [[nodiscard]] const Point& point(PointId id) const { return spec_.points.at(id.index()); }
    [[nodiscard]] const Link& link(LinkId id) const { return spec_.links.at(id.index()); }
    [[nodiscard]] const Joint& joint(JointId id) const { return spec_.joints.at(id.index()); }
    [[nodiscard]] const Actuator& actuator(ActuatorId id) const { return spec_.actuators.at(id.index()); }

    /// Look-ups by name; throw std::out_of_range("no link named 'x'") when absent.
    [[nodiscard]] PointId pointId(std::string_view name) const;
    [[nodiscard]] LinkId linkId(std::string_view name) const;
    [[nodiscard]] JointId jointId(std::string_view name) const;
    [[nodiscard]] ActuatorId actuatorId(std::string_view name) const;

    /// Number of moving links (ground excluded).
    [[nodiscard]] std::size_t movingLinkCount() const { return spec_.links.size() - 1; }

    /// Local coordinates of point p in link l's body frame (p must be on l, or be any
    /// point: the local coordinates of its drawn position are returned).
    [[nodiscard]] Vec2 local(LinkId l, PointId p) const { return point(p).position - link(l).origin; }

    /// A length scale of the mechanism (largest extent of its drawn points), for
    /// relative tolerances. Never zero.
    [[nodiscard]] double lengthScale() const { return lengthScale_; }

    /// Grübler–Kutzbach mobility M = 3(n−1) − 2 j1 − j2 (docs/theory.md).
    [[nodiscard]] int mobility() const;

private:
    MechanismSpec spec_;
    std::unordered_map<std::string, PointId> pointIndex_;
    std::unordered_map<std::string, LinkId> linkIndex_;
    std::unordered_map<std::string, JointId> jointIndex_;
    std::unordered_map<std::string, ActuatorId> actuatorIndex_;
    double lengthScale_ = 1.0;
};

/// The drawn-configuration value of an actuator's coordinate (angle: direction of B's
/// line minus A's line at the joint, where a link's line runs from the joint's point to
/// its first other point or is its `line:`; orientation: the link line's direction;
/// distance: the points' distance; slide, force, torque: 0).
double drawnCoordinate(const Mechanism& mechanism, ActuatorId actuator);

/// The direction of a link's line at joint point `at`, for angle coordinates: from `at`
/// to the link's first other point, or the link's `line:`; ground: the x axis (0).
double jointLineDirection(const Mechanism& mechanism, LinkId link, PointId at);

}  // namespace dyad
