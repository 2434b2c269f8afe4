// The terms every kernel of the catalogue shares (patterns.hpp): a joint as a kernel
// reports its reaction, drawn points in a link's frame.
#include "patterns.hpp"

#include <algorithm>

namespace dyad::patterns {

std::uint32_t otherBody(const ClosedFormLayout& layout, int k, std::uint32_t body)
{
    const auto& links = layout.geometry[static_cast<std::size_t>(k)].links;
    return links[0].index() == body ? links[1].index() : links[0].index();
}

Vec2 localPoint(const Mechanism& mechanism, std::uint32_t l, const Vec2& drawn)
{
    return drawn - mechanism.links()[l].origin;
}

JointTerm jointTerm(const Mechanism& mechanism, const ClosedFormLayout& layout, int k, std::uint32_t body)
{
    const ClosedFormJoint& joint = layout.geometry[static_cast<std::size_t>(k)];
    JointTerm t;
    t.index = layout.joints[static_cast<std::size_t>(k)].index();
    t.first = joint.links[0].index();
    t.second = joint.links[1].index();
    t.sign = t.second == body ? 1.0 : -1.0;
    t.axis = joint.axis;
    t.atOnSecond = localPoint(mechanism, t.second, joint.point);
    return t;
}

}  // namespace dyad::patterns

namespace dyad::patterns {

LeverPosition leverPosition(double offset, const Vec2& O, const Vec2& P, int sigma)
{
    LeverPosition out;
    const Vec2 d = P - O;
    const LineThroughPoint line = rprDirection(d, offset, sigma);
    const double scale2 = std::max(d.squaredNorm(), offset * offset);
    if (line.degenerate || !(scale2 > 0.0)) {
        out.failure = offset == 0.0 ? singularAt(0.0, Stage::position) : cannotAssemble(-1.0);
        return out;
    }
    const double relative = line.discriminant / scale2;
    if (relative < -kClosedFormEpsilon) {
        out.failure = cannotAssemble(relative);
        return out;
    }
    if (relative <= kClosedFormEpsilon) out.toggle = singularAt(line.rho / d.norm(), Stage::position);
    out.axis = line.axis;
    return out;
}

}  // namespace dyad::patterns
