// The decomposition of a mechanism with its actuators into the driving sub-chain and
// Assur groups in solving order (docs/theory.md), computed once per actuator set.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dyad/assur/constraints.hpp"
#include "dyad/core/errors.hpp"
#include "dyad/core/mechanism.hpp"

namespace dyad {

/// The catalogue of group patterns the decomposition recognises, one name each. The
/// closed-form patterns (crank … RPP) and the triad come first, in the order of the
/// compiled program's kernels (dyad/dynamics/program.hpp, KernelKind: same values, same
/// spellings); a group of one of these kinds whose geometry allows it is solved in
/// closed form (Group::solver).
enum class GroupKind {
    crank,             ///< one body: revolute to a known body + angle/orientation driver
    slider,            ///< one body: prismatic to a known body + slide driver of that joint
    revoluteDistance,  ///< one body: revolute + distance driver (circle–circle)
    revoluteSlot,      ///< one body: revolute + slot, the pin on either side (circle–line, slotted lever)
    prismaticSlot,     ///< one body: prismatic + slot (e.g. the yoke of a Scotch yoke)
    RRR,               ///< dyads by their joints, Group's ordering contract (never PRR or PPR)
    RRP,
    RPR,
    PRP,
    RPP,
    triad,    ///< class III: one ternary + three binary links, three external joints
    unit,     ///< any other one-body group (e.g. a force or torque actuator's body): Newton
    generic,  ///< anything else (solved by the local Newton solver)
};
std::string_view toString(GroupKind kind);

enum class SolverKind { closedForm, numeric };
std::string_view toString(SolverKind kind);

/// One group of the plan: a minimal rigid sub-system once the earlier groups are known.
///
/// Ordering contract (set by decompose(), independent of the order of joints in the file):
/// - links ascending by LinkId, rows ascending, internal/external joints ascending by JointId,
///   drivers in row order; except:
/// - dyads (assurClass 2): links = {i, j} as in closed_form.hpp; i carries the first letter's
///   external joint, and is the body whose external joint is revolute when exactly one is
///   (so a dyad is never PRR or PPR: it comes out as RRP or RPP), else the smaller LinkId;
///   externalJoints = {on i, on j}, internalJoints = {i–j}.
/// - triads (assurClass 3): links = {ternary, b1, b2, b3} with the binaries ascending;
///   internalJoints = {ternary–b1, ternary–b2, ternary–b3}, externalJoints = {on b1, b2, b3}.
struct Group {
    GroupKind kind = GroupKind::generic;
    /// Assur class: 1 driving unit, 2 dyad, 3 triad, and for the other groups of links and
    /// joints only their Artobolevsky class (3, 4, ...: the pairs of the most complex closed
    /// contour or link); 0 for a group that is not an Assur group (it holds a driver's
    /// locked coordinate, or is the global method's single group).
    int assurClass = 0;
    SolverKind solver = SolverKind::numeric;
    int branch = 1;  ///< assembly mode σ of a closed-form dyad, read off the drawing
    // (what a solve reads of every group first: kind, solver, branch, links, rows in 64 bytes)
    std::vector<LinkId> links;             ///< the group's bodies
    std::vector<std::uint32_t> rows;       ///< indices into Plan::rows owned by this group (3 per body)
    std::vector<JointId> internalJoints;   ///< both links in the group
    std::vector<JointId> externalJoints;   ///< one link in the group, the other known before
    std::vector<ActuatorId> drivers;       ///< actuators whose locked coordinate is in this group
    std::vector<std::uint32_t> dependsOn;  ///< groups (indices into Plan::groups) this one uses directly

    /// e.g. "RRR{coupler, rocker}"
    [[nodiscard]] std::string label(const Mechanism& mechanism) const;
};

/// A group's name by kind and Assur class, for people: "crank", "slider", "revoluteDistance",
/// "revoluteSlot", "prismaticSlot", "unit", "RRR dyad",
/// "class-III triad", "class-III group", "class-IV group", or "driven group" (assurClass 0:
/// it holds a driver's locked coordinate, or is the global method's single group).
std::string groupName(const Group& group);

/// Group::label with a triad's or another higher group's kind replaced by its class name:
/// "class-III triad{coupler, crank, rocker, link5}", "class-IV group{a, b, c, d}",
/// "driven group{crank, coupler}"; dyads and units as label ("RRR{coupler, rocker}").
std::string groupLabel(const Mechanism& mechanism, const Group& group);

/// How to decompose.
enum class Method {
    plan,     ///< Assur groups, closed form where the group has one
    numeric,  ///< Assur groups, every group by the local Newton solver
    global,   ///< one group holding every body (the global reference solver)
};
std::string_view toString(Method method);

/// The drawn geometry of one joint of a closed-form layout (copied from the Mechanism so
/// that a solve needs no lookups): its links, its `at` point as drawn and its axis.
struct ClosedFormJoint {
    Vec2 point{0.0, 0.0};  ///< drawn position of the joint's `at` point
    Vec2 axis{1.0, 0.0};   ///< prismatic/slot axis (local to links[0] = global as drawn)
    std::array<LinkId, 2> links{};
    JointType type = JointType::revolute;  // (the vectors first: 48 bytes, not 64)
};

/// Roles by kind (a "known" body is one outside the group):
/// - units: bodies = {b, b}; joints[0] = the revolute/prismatic joint, joints[1] = the slot
///   (slot patterns); driverRow = the actuator row (crank, slider, revoluteDistance).
/// - RRR: bodies {i, j}, joints {A (i–a), B (i–j), C (j–c)}.
/// - RRP: bodies {crank k, slider s}, joints {R at A (k–known), R at B (k–s), P (s–known)}.
/// - RPR: bodies {i, j}, joints {R at A (i–a), P (i–j), R at C (j–c)}.
/// - PRP: bodies {i, j}, joints {P (i–a), R at B (i–j), P (j–c)}.
/// - RPP: bodies {X, Y}, joints {R at Z (X–known), P (X–Y), P (Y–known K)}.
/// jointRows[k] are the plan rows of joints[k]: {pinX, pinY} or {parallel, onLine}; a
/// slot's single onLine row is stored twice.
struct ClosedFormLayout {
    GroupKind kind = GroupKind::RRR;  ///< the group's kind: one of the closed-form patterns crank … RPP
    std::array<LinkId, 2> bodies{};
    std::array<JointId, 3> joints{};
    std::array<std::array<std::uint32_t, 2>, 3> jointRows{};
    bool hasDriver = false;
    std::uint32_t driverRow = 0;  ///< index into Plan::rows
    std::size_t driverIndex = 0;  ///< index into Plan::actuators (and x, xd, xdd)

    // Precomputed geometry (filled by closedFormLayout()).
    std::array<ClosedFormJoint, 3> geometry{};  ///< of joints[k] (units: entries past the joint count unused)
    RowKind driverKind = RowKind::driveAngle;   ///< the driver row's kind
    std::array<LinkId, 2> driverLinks{};        ///< the driver row's links
    double driverOffset = 0.0;                  ///< angle: drawnCoordinate; orientation: the link's theta0
    std::array<Vec2, 2> driverPoints{};         ///< distance driver: drawn positions of its two points
    /// Link lengths between the layout's pins as drawn (constant: the links are rigid).
    /// RRR: {|B−A|, |B−C|}; RRP: {|B−A|, 0}; other patterns {0, 0}.
    std::array<double, 2> lengths{};
};

struct Plan {
    Method method = Method::plan;
    std::vector<ActuatorId> actuators;  ///< the locked coordinates, in row order
    std::vector<Row> rows;              ///< constraintRows(mechanism, actuators)
    std::vector<Group> groups;          ///< in solving order
    std::vector<int> groupOfLink;       ///< by LinkId index; -1 for ground
    /// By group index: the closed-form layout of each closed-form group, derived once by
    /// decompose() (dyad/assur/closed_form.hpp, cacheClosedFormLayouts); empty for a plan
    /// built by hand (the solvers then derive the layout on each call).
    std::vector<std::optional<ClosedFormLayout>> closedForms;
};

/// Groups are in solving order: a group comes after every group it depends on, and among
/// the groups ready at once the one with the smallest LinkId comes first.
/// Decomposes the mechanism with the given actuators (their coordinates locked).
/// Structural problems are thrown as ModelError naming the element: redundant
/// constraints (with the rows rejected), missing drivers (with the count), angle rows
/// that close a cycle (e.g. PPP), a group singular at the drawn configuration.
Plan decompose(const Mechanism& mechanism, std::span<const ActuatorId> actuators, Method method = Method::plan);

/// What tryDecompose found: a plan, or (`failure`) the ModelError that decompose() would
/// throw, for actuators that cannot drive the mechanism (redundant or missing constraints,
/// a rotation fixed twice, a group singular at the drawn configuration).
struct Decomposition {
    std::optional<Plan> plan;
    std::optional<ModelError> failure;  ///< set exactly when `plan` is not
    [[nodiscard]] bool ok() const { return plan.has_value(); }
};

/// decompose() for probing candidate actuator sets: the structural problems decompose()
/// throws as ModelError are returned as a value. Misuse (an actuator id out of range)
/// still throws std::invalid_argument.
Decomposition tryDecompose(const Mechanism& mechanism, std::span<const ActuatorId> actuators,
                           Method method = Method::plan);

}  // namespace dyad
