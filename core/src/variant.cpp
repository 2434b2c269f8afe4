#include "dyad/core/variant.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace dyad {

namespace {

/// A uniform bar between a and b: COM at the midpoint, I = m·L²/12 about it.
MassProperties uniformBar(double mass, const Vec2& a, const Vec2& b)
{
    return MassProperties{mass, 0.5 * (a + b), mass * (b - a).squaredNorm() / 12.0, true};
}

/// Whether segments ab and cd cross or touch; `size` scales the tolerances.
bool segmentsTouch(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, double size)
{
    const double tolerance = 1e-12 * size;
    const auto side = [&](const Vec2& p, const Vec2& q, const Vec2& r) {
        const double s = cross(q - p, r - p);
        return std::abs(s) <= tolerance * size ? 0 : (s > 0 ? 1 : -1);
    };
    const auto within = [&](const Vec2& p, const Vec2& q, const Vec2& r) {  // r on segment pq, given collinear
        return std::min(p.x(), q.x()) - tolerance <= r.x() && r.x() <= std::max(p.x(), q.x()) + tolerance &&
               std::min(p.y(), q.y()) - tolerance <= r.y() && r.y() <= std::max(p.y(), q.y()) + tolerance;
    };
    const int s1 = side(a, b, c), s2 = side(a, b, d), s3 = side(c, d, a), s4 = side(c, d, b);
    if (s1 * s2 < 0 && s3 * s4 < 0) return true;
    return (s1 == 0 && within(a, b, c)) || (s2 == 0 && within(a, b, d)) || (s3 == 0 && within(c, d, a)) ||
           (s4 == 0 && within(c, d, b));
}

}  // namespace

UniformBody uniformBody(double mass, std::span<const Vec2> corners)
{
    if (corners.empty()) throw std::invalid_argument("uniformBody: a uniform body needs at least one point");
    if (corners.size() == 1) return {MassProperties{mass, corners[0], 0.0, true}, std::nullopt};
    // The two farthest points, for the scale and for the degenerate (collinear) case.
    std::size_t far0 = 0, far1 = 1;
    for (std::size_t i = 0; i < corners.size(); ++i)
        for (std::size_t j = i + 1; j < corners.size(); ++j)
            if ((corners[j] - corners[i]).squaredNorm() > (corners[far1] - corners[far0]).squaredNorm()) {
                far0 = i;
                far1 = j;
            }
    const double size = (corners[far1] - corners[far0]).norm();
    if (corners.size() == 2 || !(size > 0.0)) return {uniformBar(mass, corners[far0], corners[far1]), std::nullopt};
    // Repeated or coincident points: the Mechanism constructor rejects them with its own
    // message; any placeholder will do until then.
    for (std::size_t i = 0; i < corners.size(); ++i)
        for (std::size_t j = i + 1; j < corners.size(); ++j)
            if ((corners[j] - corners[i]).norm() <= 1e-9 * size)
                return {uniformBar(mass, corners[0], corners[1]), std::nullopt};
    // All points on one line: a polygon of zero area, taken as a bar between the farthest two.
    const Vec2 along = (corners[far1] - corners[far0]) / size;
    const bool collinear = std::all_of(corners.begin(), corners.end(), [&](const Vec2& c) {
        return std::abs(cross(along, c - corners[far0])) <= 1e-9 * size;
    });
    if (collinear) return {uniformBar(mass, corners[far0], corners[far1]), std::nullopt};

    // Polygon in the given order, coordinates relative to its first corner (shoelace sums):
    // A = ½ Σ c_i, centroid = Σ (q_i + q_{i+1}) c_i / (6A),
    // polar moment about q_0 = (m/A)/12 Σ c_i (q_i·q_i + q_i·q_{i+1} + q_{i+1}·q_{i+1}),
    // with c_i = q_i × q_{i+1}.
    const std::size_t n = corners.size();
    double twiceArea = 0.0, polarSum = 0.0;
    Vec2 centroidSum = Vec2::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2 a = corners[i] - corners[0];
        const Vec2 b = corners[(i + 1) % n] - corners[0];
        const double c = cross(a, b);
        twiceArea += c;
        centroidSum += (a + b) * c;
        polarSum += c * (a.dot(a) + a.dot(b) + b.dot(b));
    }
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 2; j < n; ++j) {
            if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
            if (segmentsTouch(corners[i], corners[i + 1], corners[j], corners[(j + 1) % n], size))
                return {MassProperties{}, std::array<std::size_t, 2>{i, j}};
        }
    // A simple polygon that is not collinear has an area; this guards the division.
    if (std::abs(0.5 * twiceArea) <= 1e-12 * size * size)
        return {uniformBar(mass, corners[far0], corners[far1]), std::nullopt};
    const Vec2 centroid = centroidSum / (3.0 * twiceArea);
    const double polarAboutFirst = mass / (0.5 * twiceArea) * polarSum / 12.0;
    const double inertia = std::max(0.0, polarAboutFirst - mass * centroid.squaredNorm());
    return {MassProperties{mass, corners[0] + centroid, inertia, true}, std::nullopt};
}

std::string crossingOutlineProblem(std::string_view a, std::string_view b, std::string_view c, std::string_view d)
{
    return fmt::format(
        "for a uniform plate the points, in file order, must outline a simple polygon, but edges {}-{} "
        "and {}-{} cross (list them around the outline, or give com and inertia)",
        a, b, c, d);
}

Mechanism withPoints(const Mechanism& mechanism, std::span<const PointMove> moves)
{
    MechanismSpec spec;
    spec.name = mechanism.name();
    spec.sourceFile = mechanism.sourceFile();
    spec.gravity = mechanism.gravity();
    spec.points.assign(mechanism.points().begin(), mechanism.points().end());
    spec.links.assign(mechanism.links().begin(), mechanism.links().end());
    spec.joints.assign(mechanism.joints().begin(), mechanism.joints().end());
    spec.actuators.assign(mechanism.actuators().begin(), mechanism.actuators().end());
    spec.loads.assign(mechanism.loads().begin(), mechanism.loads().end());
    spec.motion = mechanism.motion();
    spec.analysis = mechanism.analysis();

    std::vector<bool> moved(spec.points.size(), false);
    for (const PointMove& move : moves) {
        Point& point = spec.points.at(move.point.index());
        if (moved[move.point.index()])
            throw std::invalid_argument(fmt::format("point '{}' is moved twice", point.name));
        if (!std::isfinite(move.position.x()) || !std::isfinite(move.position.y()))
            throw std::invalid_argument(fmt::format("point '{}' moved to ({}, {}): a position must be finite",
                                                    point.name, move.position.x(), move.position.y()));
        moved[move.point.index()] = true;
        point.position = move.position;
    }
    // Uniform bodies follow their points; the Mechanism constructor recomputes every
    // link's origin and line direction.
    for (Link& link : spec.links) {
        if (!link.mass || !link.mass->uniform || link.points.empty()) continue;
        std::vector<Vec2> corners;
        for (PointId p : link.points) corners.push_back(spec.points.at(p.index()).position);
        const UniformBody body = uniformBody(link.mass->mass, corners);
        if (body.crossingEdges) {
            const auto [i, j] = *body.crossingEdges;
            const std::size_t n = link.points.size();
            const auto nameOf = [&](std::size_t k) { return spec.points[link.points[k % n].index()].name; };
            throw ModelError(link.where, "links." + link.name + ".points",
                             crossingOutlineProblem(nameOf(i), nameOf(i + 1), nameOf(j), nameOf(j + 1)));
        }
        link.mass = body.properties;
    }
    return Mechanism(std::move(spec));
}

}  // namespace dyad
