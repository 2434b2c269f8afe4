#include "dyad/core/mechanism.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace dyad {

bool Link::hasPoint(PointId p) const { return std::find(points.begin(), points.end(), p) != points.end(); }

bool Actuator::hasCoordinate() const { return type != ActuatorType::force && type != ActuatorType::torque; }

std::string_view toString(JointType type)
{
    switch (type) {
    case JointType::revolute: return "revolute";
    case JointType::prismatic: return "prismatic";
    case JointType::slot: return "slot";
    }
    return "unknown";
}

std::string_view toString(ActuatorType type)
{
    switch (type) {
    case ActuatorType::angle: return "angle";
    case ActuatorType::orientation: return "orientation";
    case ActuatorType::distance: return "distance";
    case ActuatorType::slide: return "slide";
    case ActuatorType::force: return "force";
    case ActuatorType::torque: return "torque";
    }
    return "unknown";
}

std::string_view toString(AnalysisMode mode)
{
    switch (mode) {
    case AnalysisMode::kinematic: return "kinematic";
    case AnalysisMode::statics: return "static";
    case AnalysisMode::kinetostatic: return "kinetostatic";
    }
    return "unknown";
}

double Motion::coordinate(std::size_t d, int k) const
{
    const Driver& driver = drivers.at(d);
    if (steps <= 1) return driver.from;
    return driver.from + (driver.to - driver.from) * static_cast<double>(k) / static_cast<double>(steps - 1);
}

namespace {

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }

template <class Element, class IdType>
void indexNames(const std::vector<Element>& elements, std::unordered_map<std::string, IdType>& index,
                const char* section)
{
    for (std::uint32_t i = 0; i < elements.size(); ++i) {
        const auto& element = elements[i];
        if (element.name.empty()) throw ModelError(SourceLocation{}, fmt::format("{}[{}]", section, i), "has no name");
        if (!index.emplace(element.name, IdType{i}).second) {
            SourceLocation where;
            if constexpr (requires { element.where; }) where = element.where;
            throw ModelError(where, fmt::format("{}.{}", section, element.name), "duplicate name");
        }
    }
}

/// The first pair (m, k), m < k, of a link's points that are the same point or drawn within
/// `coincident` of each other, for the smallest such k and then the smallest m. Linear in
/// the number of points (a grid of cells of size `coincident`: points closer than that are
/// in the same or adjacent cells), so that a ground with 10^5 points is checked in
/// milliseconds; a short list is checked pairwise, which gives the same answer.
std::optional<std::pair<std::size_t, std::size_t>> firstCoincidentPair(const std::vector<Point>& points,
                                                                       const std::vector<PointId>& onLink,
                                                                       double coincident)
{
    const auto same = [&](std::size_t m, std::size_t k) {
        return onLink[m] == onLink[k] ||
               (points[onLink[m].index()].position - points[onLink[k].index()].position).norm() <= coincident;
    };
    constexpr std::size_t kPairwise = 32;
    if (onLink.size() <= kPairwise || !std::isfinite(coincident) || !(coincident > 0.0)) {
        for (std::size_t k = 1; k < onLink.size(); ++k)
            for (std::size_t m = 0; m < k; ++m)
                if (same(m, k)) return std::pair{m, k};
        return std::nullopt;
    }
    // Cells of size `coincident` (> 0, finite: positions are finite and the scale is > 0);
    // coordinates are at most ~1e9 cells from the first point, which fits in 64 bits.
    const Vec2 origin = points[onLink[0].index()].position;
    const auto cellOf = [&](const Vec2& p) {
        return std::pair<std::int64_t, std::int64_t>{
            static_cast<std::int64_t>(std::floor((p.x() - origin.x()) / coincident)),
            static_cast<std::int64_t>(std::floor((p.y() - origin.y()) / coincident))};
    };
    struct CellHash {
        std::size_t operator()(const std::pair<std::int64_t, std::int64_t>& c) const
        {
            return std::hash<std::uint64_t>{}(static_cast<std::uint64_t>(c.first) * 0x9E3779B97F4A7C15ULL ^
                                              static_cast<std::uint64_t>(c.second));
        }
    };
    std::unordered_map<std::pair<std::int64_t, std::int64_t>, std::vector<std::size_t>, CellHash> cells;
    cells.reserve(onLink.size());
    for (std::size_t k = 0; k < onLink.size(); ++k) {
        const auto [cx, cy] = cellOf(points[onLink[k].index()].position);
        std::optional<std::size_t> earliest;
        for (std::int64_t dx = -1; dx <= 1; ++dx)
            for (std::int64_t dy = -1; dy <= 1; ++dy) {
                const auto found = cells.find({cx + dx, cy + dy});
                if (found == cells.end()) continue;
                for (const std::size_t m : found->second)
                    if ((!earliest || m < *earliest) && same(m, k)) earliest = m;
            }
        if (earliest) return std::pair{*earliest, k};
        cells[{cx, cy}].push_back(k);
    }
    return std::nullopt;
}

constexpr double kTurn = 2.0 * std::numbers::pi;
constexpr double kNeighbourRatio = 1e4;  // link lengths this far apart are a unit slip, not a design

/// The distance from a link's first point to its farthest other point (0 for one point).
double linkLength(const Mechanism& m, const Link& link)
{
    double longest = 0.0;
    for (const PointId p : link.points)
        longest = std::max(longest, (m.point(p).position - m.point(link.points.front()).position).norm());
    return longest;
}

/// A length for messages: metres, 4 significant digits ("0.2 m", "86.6 m").
std::string metres(double length) { return fmt::format("{:.4g} m", length); }

/// The constructor's warnings (docs/model-format.md, "Warnings"): a motion that starts more
/// than a turn from the drawing, and links 10⁴× longer than a neighbour.
void addSlipWarnings(const Mechanism& m, std::vector<Warning>& warnings)
{
    for (std::size_t d = 0; d < m.motion().drivers.size(); ++d) {
        const Driver& driver = m.motion().drivers[d];
        const Actuator& a = m.actuator(driver.actuator);
        if (a.type != ActuatorType::angle && a.type != ActuatorType::orientation) continue;
        const double drawn = drawnCoordinate(m, driver.actuator);
        if (!(std::abs(driver.from - drawn) > kTurn * (1.0 + 1e-12))) continue;
        const bool loaded = !driver.fromElement.empty();
        // A bare number above a turn has its own warning from the loader.
        if (loaded && driver.fromUnit.empty() && std::abs(driver.from) > kTurn) continue;
        const std::string element = loaded
                                        ? driver.fromElement
                                        : (m.motion().drivers.size() == 1 ? std::string("motion.from")
                                                                          : fmt::format("motion.drivers[{}].from", d));
        warnings.push_back(Warning{
            driver.fromWhere.file.empty() ? (driver.where.file.empty() ? m.motion().where : driver.where)
                                          : driver.fromWhere,
            element,
            fmt::format("starts at {:.6g}°, {:.4g} turns from the drawn {} of actuator {} ({:.6g}°): more than a "
                        "turn away, most likely a slip",
                        driver.from / kTurn * 360.0, (driver.from - drawn) / kTurn,
                        a.type == ActuatorType::angle ? "angle" : "orientation", echoed(a.name),
                        drawn / kTurn * 360.0)});
    }

    std::vector<double> length(m.links().size());
    for (std::size_t l = 0; l < length.size(); ++l) length[l] = linkLength(m, m.links()[l]);
    std::vector<bool> warned(m.links().size(), false);
    for (const Joint& joint : m.joints()) {
        std::size_t a = joint.links[0].index(), b = joint.links[1].index();
        if (!(length[a] > 0.0) || !(length[b] > 0.0)) continue;
        if (length[a] < length[b]) std::swap(a, b);
        if (!(length[a] > kNeighbourRatio * length[b]) || warned[a]) continue;
        warned[a] = true;
        const Link& longer = m.links()[a];
        warnings.push_back(Warning{
            longer.where, "links." + longer.name,
            fmt::format("{} long, {:.0f}× its neighbour {} at joint {} ({}): is a unit missing on a coordinate? "
                        "(a bare number is metres)",
                        metres(length[a]), length[a] / length[b], echoed(m.links()[b].name), echoed(joint.name),
                        metres(length[b]))});
    }
}

}  // namespace

double drawnCoordinate(const Mechanism& mechanism, ActuatorId id)
{
    const Actuator& actuator = mechanism.actuator(id);
    switch (actuator.type) {
    case ActuatorType::angle: {
        const Joint& joint = mechanism.joint(actuator.joint);
        return jointLineDirection(mechanism, joint.links[1], joint.at) -
               jointLineDirection(mechanism, joint.links[0], joint.at);
    }
    case ActuatorType::orientation: return mechanism.link(actuator.link).theta0;
    case ActuatorType::distance:
        return (mechanism.point(actuator.points[1]).position - mechanism.point(actuator.points[0]).position).norm();
    case ActuatorType::slide:
    case ActuatorType::force:
    case ActuatorType::torque: return 0.0;
    }
    return 0.0;
}

double jointLineDirection(const Mechanism& mechanism, LinkId linkId, PointId at)
{
    if (linkId == kGround) return 0.0;
    const Link& link = mechanism.link(linkId);
    if (link.line) {
        return direction(mechanism.point((*link.line)[1]).position - mechanism.point((*link.line)[0]).position);
    }
    for (PointId p : link.points) {
        if (p != at) return direction(mechanism.point(p).position - mechanism.point(at).position);
    }
    return link.theta0;
}

Mechanism::Mechanism(MechanismSpec spec) : spec_(std::move(spec))
{
    const SourceLocation file{spec_.sourceFile, 0, 0};
    if (spec_.links.empty() || spec_.links[0].name != "ground")
        throw ModelError(file, "links", "links[0] must be the ground link named 'ground'");
    if (!finite(spec_.gravity)) throw ModelError(file, "gravity", "must be two finite numbers");

    indexNames(spec_.points, pointIndex_, "points");
    indexNames(spec_.links, linkIndex_, "links");
    indexNames(spec_.joints, jointIndex_, "joints");
    indexNames(spec_.actuators, actuatorIndex_, "actuators");

    double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
    for (std::size_t i = 0; i < spec_.points.size(); ++i) {
        const Point& p = spec_.points[i];
        if (!finite(p.position))
            throw ModelError(p.where.file.empty() ? file : p.where, "points." + p.name, "coordinates must be finite");
        if (i == 0) {
            xmin = xmax = p.position.x();
            ymin = ymax = p.position.y();
        }
        xmin = std::min(xmin, p.position.x());
        xmax = std::max(xmax, p.position.x());
        ymin = std::min(ymin, p.position.y());
        ymax = std::max(ymax, p.position.y());
    }
    lengthScale_ = std::max(xmax - xmin, ymax - ymin);
    if (!(lengthScale_ > 0.0)) lengthScale_ = 1.0;
    const double coincident = 1e-9 * lengthScale_;
    const auto validPoint = [&](PointId p) { return p.index() < spec_.points.size(); };

    for (std::size_t li = 0; li < spec_.links.size(); ++li) {
        Link& link = spec_.links[li];
        const std::string element = "links." + link.name;
        for (std::size_t k = 0; k < link.points.size(); ++k)
            if (!validPoint(link.points[k])) throw ModelError(link.where, element, "refers to a missing point");
        if (const auto pair = firstCoincidentPair(spec_.points, link.points, coincident)) {
            const auto [m, k] = *pair;
            const Point& a = point(link.points[m]);
            const Point& b = point(link.points[k]);
            if (link.points[m] == link.points[k])
                throw ModelError(link.where, fmt::format("{}.points[{}]", element, k),
                                 fmt::format("point '{}' is listed twice", b.name));
            throw ModelError(
                link.where, fmt::format("{}.points[{}]", element, k),
                fmt::format("points '{}' and '{}' coincide: a link's points must be distinct", a.name, b.name));
        }
        if (li == 0) {
            link.origin = Vec2::Zero();
            link.theta0 = 0.0;
            if (link.mass) throw ModelError(link.where, element, "ground cannot have a mass");
            if (link.line) throw ModelError(link.where, element, "ground's line is the x axis and cannot be set");
            continue;
        }
        if (link.points.empty()) throw ModelError(link.where, element, "a moving link needs at least one point");
        link.origin = point(link.points[0]).position;
        std::optional<std::array<PointId, 2>> line = link.line;
        if (line) {
            for (PointId p : *line)
                if (!validPoint(p) || !link.hasPoint(p))
                    throw ModelError(link.where, element + ".line", "must name two points of the link");
        }
        else if (link.points.size() >= 2) {
            line = std::array<PointId, 2>{link.points[0], link.points[1]};
        }
        if (line) link.theta0 = direction(point((*line)[1]).position - point((*line)[0]).position);
        if (link.mass) {
            const MassProperties& m = *link.mass;
            if (!std::isfinite(m.mass) || !(m.mass > 0.0))
                throw ModelError(link.where, element + ".mass",
                                 fmt::format("must be positive and finite, got {}", m.mass));
            if (!std::isfinite(m.inertia) || m.inertia < 0.0)
                throw ModelError(link.where, element + ".inertia",
                                 fmt::format("must be non-negative and finite, got {}", m.inertia));
            if (!finite(m.com)) throw ModelError(link.where, element + ".com", "must be finite");
        }
    }

    // Membership of points in links by binary search (Link::hasPoint scans its list: a
    // ground with n points and n joints on it would cost n² here).
    std::vector<std::vector<PointId>> sortedPoints(spec_.links.size());
    for (std::size_t li = 0; li < spec_.links.size(); ++li) {
        sortedPoints[li] = spec_.links[li].points;
        std::sort(sortedPoints[li].begin(), sortedPoints[li].end());
    }
    const auto validLink = [&](LinkId l) { return l.index() < spec_.links.size(); };
    const auto onLink = [&](LinkId l, PointId p) {
        const std::vector<PointId>& sorted = sortedPoints.at(l.index());
        return std::binary_search(sorted.begin(), sorted.end(), p);
    };
    for (Joint& joint : spec_.joints) {
        const std::string element = "joints." + joint.name;
        if (!validLink(joint.links[0]) || !validLink(joint.links[1]))
            throw ModelError(joint.where, element + ".links", "refers to a missing link");
        if (joint.links[0] == joint.links[1])
            throw ModelError(joint.where, element + ".links",
                             fmt::format("ties link '{}' to itself", link(joint.links[0]).name));
        if (!validPoint(joint.at)) throw ModelError(joint.where, element + ".at", "refers to a missing point");
        const Link& first = link(joint.links[0]);
        const Link& second = link(joint.links[1]);
        const std::string& pin = point(joint.at).name;
        if (joint.type == JointType::revolute) {
            for (const LinkId l : joint.links)
                if (!onLink(l, joint.at))
                    throw ModelError(joint.where, element,
                                     fmt::format("point '{}' is not a point of link '{}'", pin, link(l).name));
        }
        else {
            if (!onLink(joint.links[1], joint.at))
                throw ModelError(joint.where, element + ".at",
                                 fmt::format("point '{}' must be a point of the second link '{}'", pin, second.name));
            if (onLink(joint.links[0], joint.at))
                throw ModelError(joint.where, element + ".at",
                                 fmt::format("point '{}' is also a point of the first link '{}': that would weld "
                                             "the links (the first link carries the line, not the point)",
                                             pin, first.name));
            if (!finite(joint.axis) || !(joint.axis.norm() > 1e-12))
                throw ModelError(joint.where, element + ".axis", "must be a non-zero finite vector");
            joint.axis.normalize();
        }
    }

    for (Actuator& a : spec_.actuators) {
        const std::string element = "actuators." + a.name;
        switch (a.type) {
        case ActuatorType::angle:
        case ActuatorType::slide: {
            if (a.joint.index() >= spec_.joints.size())
                throw ModelError(a.where, element + ".joint", "refers to a missing joint");
            const Joint& j = joint(a.joint);
            const JointType wanted = a.type == ActuatorType::angle ? JointType::revolute : JointType::prismatic;
            if (j.type != wanted)
                throw ModelError(
                    a.where, element + ".joint",
                    fmt::format("'{}' is a {} joint; {} {} actuator needs a {} joint", j.name, toString(j.type),
                                a.type == ActuatorType::angle ? "an" : "a", toString(a.type), toString(wanted)));
            // An angle is measured between the two links' lines through the joint's point
            // (the README's Conventions): a moving link needs a point other than the pin, or `line:`.
            if (a.type == ActuatorType::angle)
                for (LinkId l : j.links) {
                    const Link& body = link(l);
                    if (l == kGround || body.line) continue;
                    if (std::none_of(body.points.begin(), body.points.end(), [&](PointId p) { return p != j.at; }))
                        throw ModelError(a.where, element + ".joint",
                                         fmt::format("link '{}' has no line to measure the angle at joint '{}' "
                                                     "(needs a point other than '{}', or `line:`)",
                                                     body.name, j.name, point(j.at).name));
                }
            break;
        }
        case ActuatorType::orientation:
        case ActuatorType::torque:
        case ActuatorType::force:
            if (!validLink(a.link) || a.link == kGround)
                throw ModelError(a.where, element + ".link", "must name a moving link");
            if (a.type == ActuatorType::orientation && !link(a.link).line && link(a.link).points.size() < 2)
                throw ModelError(a.where, element + ".link",
                                 fmt::format("link '{}' has no line (needs two points or `line:`)", link(a.link).name));
            if (a.type == ActuatorType::force) {
                if (!validPoint(a.at) || !onLink(a.link, a.at))
                    throw ModelError(a.where, element + ".at", "must be a point of the actuator's link");
                if (a.directionMode == DirectionMode::fixed) {
                    if (!finite(a.direction) || !(a.direction.norm() > 1e-12))
                        throw ModelError(a.where, element + ".direction", "must be a non-zero finite vector");
                    a.direction.normalize();
                }
                else {
                    for (PointId p : a.points)
                        if (!validPoint(p) || !onLink(a.link, p))
                            throw ModelError(a.where, element,
                                             "direction points must be points of the actuator's link");
                    if ((point(a.points[1]).position - point(a.points[0]).position).norm() <= coincident)
                        throw ModelError(a.where, element, "direction points coincide");
                }
            }
            break;
        case ActuatorType::distance:
            for (int k = 0; k < 2; ++k) {
                if (!validPoint(a.points[k]) || !validLink(a.links[k]) || !onLink(a.links[k], a.points[k]))
                    throw ModelError(a.where, fmt::format("{}.points[{}]", element, k),
                                     "must be a point of the link it is taken on");
            }
            if (a.links[0] == a.links[1])
                throw ModelError(a.where, element, "both points are on the same link: the distance cannot change");
            if ((point(a.points[1]).position - point(a.points[0]).position).norm() <= coincident)
                throw ModelError(a.where, element, "the two points coincide in the drawn configuration");
            break;
        }
    }

    for (std::size_t i = 0; i < spec_.loads.size(); ++i) {
        const Load& load = spec_.loads[i];
        const std::string element = fmt::format("loads[{}]", i);
        switch (load.type) {
        case LoadType::force:
            if (!validLink(load.link) || load.link == kGround)
                throw ModelError(load.where, element + ".link", "must name a moving link");
            if (!validPoint(load.at) || !onLink(load.link, load.at))
                throw ModelError(load.where, element + ".at", "must be a point of the load's link");
            if (!finite(load.value)) throw ModelError(load.where, element + ".value", "must be finite");
            break;
        case LoadType::torque:
            if (!validLink(load.link) || load.link == kGround)
                throw ModelError(load.where, element + ".link", "must name a moving link");
            if (!std::isfinite(load.torque)) throw ModelError(load.where, element + ".value", "must be finite");
            break;
        case LoadType::spring:
            for (int k = 0; k < 2; ++k)
                if (!validPoint(load.points[k]) || !validLink(load.links[k]) || !onLink(load.links[k], load.points[k]))
                    throw ModelError(load.where, fmt::format("{}.points[{}]", element, k),
                                     "must be a point of the link it is taken on");
            if (load.links[0] == load.links[1])
                throw ModelError(load.where, element + ".links", "a spring needs two different links");
            if (!std::isfinite(load.stiffness) || load.stiffness < 0.0)
                throw ModelError(load.where, element + ".stiffness", "must be non-negative and finite");
            if (!std::isfinite(load.restLength) || load.restLength < 0.0)
                throw ModelError(load.where, element + ".rest_length", "must be non-negative and finite");
            if (!std::isfinite(load.damping) || load.damping < 0.0)
                throw ModelError(load.where, element + ".damping", "must be non-negative and finite");
            break;
        }
    }

    const Motion& motion = spec_.motion;
    if (motion.steps < 1) throw ModelError(motion.where, "motion.steps", "must be at least 1");
    if (motion.steps > 1'000'000)
        throw ModelError(motion.where, "motion.steps", fmt::format("must be at most 1000000, got {}", motion.steps));
    std::set<std::uint32_t> seen;
    for (std::size_t d = 0; d < motion.drivers.size(); ++d) {
        const Driver& driver = motion.drivers[d];
        const std::string element = motion.drivers.size() == 1 ? "motion" : fmt::format("motion.drivers[{}]", d);
        const SourceLocation& where = driver.where.file.empty() ? motion.where : driver.where;
        if (driver.actuator.index() >= spec_.actuators.size())
            throw ModelError(where, element + ".by", "refers to a missing actuator");
        const Actuator& a = actuator(driver.actuator);
        if (!a.hasCoordinate())
            throw ModelError(where, element + ".by",
                             fmt::format("actuator '{}' is a {} actuator and has no coordinate to prescribe; "
                                         "prescribe an angle, orientation, distance or slide",
                                         a.name, toString(a.type)));
        if (!seen.insert(driver.actuator.index()).second)
            throw ModelError(where, element + ".by", fmt::format("actuator '{}' is prescribed twice", a.name));
        for (double value : {driver.from, driver.to, driver.speed, driver.acceleration})
            if (!std::isfinite(value)) throw ModelError(where, element, "from/to/speed/acceleration must be finite");
    }
    addSlipWarnings(*this, spec_.warnings);
}

namespace {
template <class IdType>
IdType lookUp(const std::unordered_map<std::string, IdType>& index, std::string_view name, const char* what)
{
    const auto found = index.find(std::string(name));
    if (found == index.end()) throw std::out_of_range(fmt::format("no {} named '{}'", what, name));
    return found->second;
}
}  // namespace

PointId Mechanism::pointId(std::string_view name) const { return lookUp(pointIndex_, name, "point"); }
LinkId Mechanism::linkId(std::string_view name) const { return lookUp(linkIndex_, name, "link"); }
JointId Mechanism::jointId(std::string_view name) const { return lookUp(jointIndex_, name, "joint"); }
ActuatorId Mechanism::actuatorId(std::string_view name) const { return lookUp(actuatorIndex_, name, "actuator"); }

int Mechanism::mobility() const
{
    int lowerPairs = 0;
    int higherPairs = 0;
    for (const Joint& j : spec_.joints) (j.type == JointType::slot ? higherPairs : lowerPairs) += 1;
    return 3 * static_cast<int>(movingLinkCount()) - 2 * lowerPairs - higherPairs;
}

}  // namespace dyad
