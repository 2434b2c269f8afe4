// The decomposition of a mechanism with its actuators into the driving sub-chain and
// Assur groups in solving order (algorithms.md §1.3), computed once per actuator set.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dyad/assur/constraints.hpp"
#include "dyad/core/mechanism.hpp"

namespace dyad {

enum class GroupKind {
    crank,    ///< one body: revolute to a known body + angle/orientation driver
    slider,   ///< one body: prismatic to a known body + slide driver
    unit,     ///< any other one-body group (e.g. R + slot, R + distance driver)
    RRR,
    RRP,
    PRR,
    RPR,
    PRP,
    RPP,
    PPR,
    triad,    ///< class III: one ternary + three binary links, three external joints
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
///   (so PRR and PPR never occur: they come out as RRP and RPP), else the smaller LinkId;
///   externalJoints = {on i, on j}, internalJoints = {i–j}.
/// - triads (assurClass 3): links = {ternary, b1, b2, b3} with the binaries ascending;
///   internalJoints = {ternary–b1, ternary–b2, ternary–b3}, externalJoints = {on b1, b2, b3}.
struct Group {
    GroupKind kind = GroupKind::generic;
    int assurClass = 0;              ///< 1 driver unit, 2 dyad, 3 triad, 0 other
    std::vector<LinkId> links;       ///< the group's bodies
    std::vector<std::uint32_t> rows; ///< indices into Plan::rows owned by this group (3 per body)
    std::vector<JointId> internalJoints;  ///< both links in the group
    std::vector<JointId> externalJoints;  ///< one link in the group, the other known before
    std::vector<ActuatorId> drivers;      ///< actuators whose locked coordinate is in this group
    std::vector<std::uint32_t> dependsOn; ///< groups (indices into Plan::groups) this one uses directly
    SolverKind solver = SolverKind::numeric;
    int branch = 1;                  ///< assembly mode σ of a closed-form dyad, read off the drawing

    /// e.g. "RRR{coupler, rocker}"
    [[nodiscard]] std::string label(const Mechanism& mechanism) const;
};

/// How to decompose.
enum class Method {
    plan,     ///< Assur groups, closed form where the group has one
    numeric,  ///< Assur groups, every group by the local Newton solver
    global,   ///< one group holding every body (the global reference solver)
};
std::string_view toString(Method method);

struct Plan {
    Method method = Method::plan;
    std::vector<ActuatorId> actuators;   ///< the locked coordinates, in row order
    std::vector<Row> rows;               ///< constraintRows(mechanism, actuators)
    std::vector<Group> groups;           ///< in solving order
    std::vector<int> groupOfLink;        ///< by LinkId index; -1 for ground
};

/// Groups are in solving order: a group comes after every group it depends on, and among
/// the groups ready at once the one with the smallest LinkId comes first.
/// Decomposes the mechanism with the given actuators (their coordinates locked).
/// Structural problems are thrown as ModelError naming the element: redundant
/// constraints (with the rows rejected), missing drivers (with the count), angle rows
/// that close a cycle (e.g. PPP), a group singular at the drawn configuration.
Plan decompose(const Mechanism& mechanism, std::span<const ActuatorId> actuators, Method method = Method::plan);

}  // namespace dyad
