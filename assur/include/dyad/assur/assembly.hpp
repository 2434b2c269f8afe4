// Every assembly of a class-III triad for given inputs (docs/numerics.md "Triads (class
// III) and above"): a scan of the angle θ1 of the first binary link, both circle branches
// σ of the second, brackets of sign changes of the closure residual refined by Brent,
// near-double roots detected as singular, each root polished by Newton on the full group.
// Used to start a sweep on the drawn assembly (sweep.hpp) and to test the branch choice.
#pragma once

#include <span>
#include <vector>

#include "dyad/assur/data.hpp"
#include "dyad/core/status.hpp"

namespace dyad {

/// One assembly of a triad group: the poses of Group::links, in that order (rates zero;
/// angles the representatives nearest the state the search was given).
struct Assembly {
    std::vector<BodyState> poses;
    double theta1 = 0.0;      ///< direction of B1 − A1 (global) [rad]
    int sigma = 1;            ///< circle branch of B2 on the scan (+1 or −1)
    double residual = 0.0;    ///< largest constraint residual of the group after polishing [m]
    double rcond = 0.0;       ///< reciprocal condition number of the scaled group block (sweep.hpp)
    int determinantSign = 0;  ///< sign of det of the scaled group block (constant along a regular path)
    bool singular = false;    ///< a (near-)double root or rcond < kSingularRcond: toggle / lock-up
};

struct Assemblies {
    /// ok when at least one assembly exists; else cannotAssemble naming the group, with the
    /// measure "min |f| / L^2" (closure residual of the scan) or "circle discriminant / L^2"
    /// (B2 never exists).
    Outcome outcome;
    std::vector<Assembly> solutions;  ///< sorted by (theta1 in [0, 2π), sigma); no duplicates
};

struct AssemblyOptions {
    int samples = 3600;  ///< scan samples of θ1 over a full turn, per circle branch σ (360–3600)
};

/// All assemblies of `group` (kind triad, all joints revolute; ordering contract of
/// plan.hpp) with the bodies of the earlier groups known in `bodies` (indexed by LinkId;
/// the group's own bodies only choose the angle representatives). Throws
/// std::invalid_argument if the group is not a triad.
Assemblies triadAssemblies(const Mechanism& mechanism, const Plan& plan, const Group& group,
                           std::span<const BodyState> bodies, const AssemblyOptions& options = {});

/// Scaled distance between the group's bodies in two states: sqrt Σ |Δr|² + (L·Δphi)², Δphi
/// wrapped to (−π, π] (L = lengthScale()).
double groupDistance(const Mechanism& mechanism, const Group& group, std::span<const BodyState> a,
                     std::span<const BodyState> b);

/// Index of the solution nearest `state` by groupDistance, −1 if there is none.
int nearestAssembly(const Mechanism& mechanism, const Group& group, const Assemblies& assemblies,
                    std::span<const BodyState> state);

/// Writes an assembly's poses into `bodies` (positions only; rates unchanged).
void applyAssembly(const Group& group, const Assembly& assembly, std::span<BodyState> bodies);

}  // namespace dyad
