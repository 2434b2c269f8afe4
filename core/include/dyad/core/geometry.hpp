// Planar vector helpers (notation: a×b = a_x b_y − a_y b_x, a⊥ = (−a_y, a_x)).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace dyad {

using Vec2 = Eigen::Vector2d;

inline double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
inline Vec2 perp(const Vec2& a) { return {-a.y(), a.x()}; }
/// Rotate a vector by the rotation whose cosine and sine are c, s.
inline Vec2 rotate(const Vec2& a, double c, double s) { return {c * a.x() - s * a.y(), s * a.x() + c * a.y()}; }
inline Vec2 rotate(const Vec2& a, double angle) { return rotate(a, std::cos(angle), std::sin(angle)); }
inline double direction(const Vec2& a) { return std::atan2(a.y(), a.x()); }

}  // namespace dyad
