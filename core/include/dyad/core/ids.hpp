// Strong id types: an index into one of the Mechanism's tables, tagged by what it
// indexes so that a PointId never converts into a LinkId (or into an integer).
#pragma once

#include <compare>
#include <cstdint>
#include <functional>

namespace dyad {

template <class Tag>
class Id {
public:
    constexpr Id() = default;
    constexpr explicit Id(std::uint32_t index) : index_(index) {}
    [[nodiscard]] constexpr std::uint32_t index() const { return index_; }
    friend constexpr auto operator<=>(Id, Id) = default;

private:
    std::uint32_t index_ = 0;
};

using PointId = Id<struct PointTag>;
using LinkId = Id<struct LinkTag>;
using JointId = Id<struct JointTag>;
using ActuatorId = Id<struct ActuatorTag>;
using LoadId = Id<struct LoadTag>;

/// The ground link always has index 0.
inline constexpr LinkId kGround{0};

}  // namespace dyad

template <class Tag>
struct std::hash<dyad::Id<Tag>> {
    std::size_t operator()(dyad::Id<Tag> id) const noexcept { return std::hash<std::uint32_t>{}(id.index()); }
};
