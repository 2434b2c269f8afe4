// Expected failures of an evaluation, returned as values: which group, which step of the
// solve, and the measure that crossed its threshold.
#pragma once

#include <string>
#include <string_view>
#include <utility>

namespace dyad {

enum class StepStatus {
    ok,
    cannotAssemble,  ///< a group's equations have no real solution (e.g. a dyad's circles do not meet)
    singular,        ///< a group's Jacobian lost rank: toggle / limit position
    deadPoint,       ///< an actuator's coordinate rate vanishes: its effort is unbounded
    noConvergence,   ///< a numeric group solve did not converge
    branchJump,      ///< continuation would have jumped to another assembly branch
};

std::string_view toString(StepStatus status);

/// The outcome of one solve step. `group` names the group (e.g. "RRR{coupler, rocker}"),
/// `stage` the solve stage ("position", "velocity", "acceleration", "reactions"), and
/// `measure` the number that crossed its threshold (discriminant, determinant, rcond,
/// rate ratio), with `measureName` saying which.
struct Outcome {
    StepStatus status = StepStatus::ok;
    std::string group;
    std::string_view stage;        ///< always a string literal (static storage)
    std::string_view measureName;  ///< always a string literal (static storage)
    double measure = 0.0;

    [[nodiscard]] bool ok() const { return status == StepStatus::ok; }
    static Outcome success() { return {}; }
};

/// "singular in RRR{coupler, rocker} (velocity): determinant = 1.2e-14"
/// The measure of a Newton solve's failure: the smallest residual norm it reached. A
/// cannot-assemble with this measure is a Newton solve that stalled, not a proof (unlike
/// a closed form's negative discriminant): the sweep tells them apart by it.
inline constexpr std::string_view kNewtonResidual = "residual";

/// What a solver finds inside one group and stage, before its caller names the group and
/// the stage: an Outcome without its strings. Trivially copyable, so a solver's success
/// path builds no string (the closed forms return one per group and stage, every step).
struct Finding {
    StepStatus status = StepStatus::ok;
    std::string_view measureName;  ///< always a string literal (static storage)
    double measure = 0.0;

    [[nodiscard]] bool ok() const { return status == StepStatus::ok; }
};

/// The Outcome of a finding in `group` at `stage` (a string literal).
inline Outcome named(const Finding& finding, std::string group, std::string_view stage)
{
    return Outcome{finding.status, std::move(group), stage, finding.measureName, finding.measure};
}

std::string describe(const Outcome& outcome);

}  // namespace dyad
