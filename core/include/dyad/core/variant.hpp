// Variants of a mechanism: the same model drawn with some points moved (a design study
// tries link lengths without writing model files), and the mass properties of uniform
// bodies that follow their points.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>

#include "dyad/core/mechanism.hpp"

namespace dyad {

/// A uniform body of `mass` over a link's points (docs/model-format.md, "Mass"): one point
/// a point mass, two a bar, three or more the polygon of the points in the given order
/// (points on one line: a bar between the farthest two).
struct UniformBody {
    MassProperties properties;  ///< with `uniform` set; unset when the outline crosses itself
    /// When the polygon crosses itself: the first corners i, j of the crossing edges
    /// i→i+1 and j→j+1 (indices into the corners, the closing edge wraps to 0).
    std::optional<std::array<std::size_t, 2>> crossingEdges;
};

/// Needs at least one corner (else std::invalid_argument).
UniformBody uniformBody(double mass, std::span<const Vec2> corners);

/// A point of the drawn configuration moved to `position` (global, m).
struct PointMove {
    PointId point;
    Vec2 position{0.0, 0.0};
};

/// The same mechanism drawn with the given points moved: links, joints, actuators, loads
/// and motion are kept; every link's frame, line direction and — for a uniform body (mass
/// given without com) — centre of mass and inertia follow its points; an explicit com
/// and inertia stay as given. The drawn configuration is the assembly configuration, so
/// any positions assemble; the new drawing fixes the assembly branches. Structural
/// problems the new positions create (coincident points of a link, a self-crossing
/// uniform plate) throw ModelError at the element's location in the model file.
/// Misuse throws std::invalid_argument: a non-finite position ("point 'P' moved to
/// (nan, 0): a position must be finite"), a point moved twice ("point 'P' is moved
/// twice"); std::out_of_range for a PointId the mechanism does not have.
Mechanism withPoints(const Mechanism& mechanism, std::span<const PointMove> moves);

/// The ModelError problem text of a uniform plate whose outline crosses itself, edges
/// a-b and c-d (the loader and withPoints report it alike).
std::string crossingOutlineProblem(std::string_view a, std::string_view b, std::string_view c, std::string_view d);

}  // namespace dyad
