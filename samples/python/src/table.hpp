// The conversion layer between the library's results and the Python module: a table of
// named columns (one row per step or configuration; NaN where a value was not computed),
// and the per-design summary of a study. This is the one place that reads the fields of
// dyad::Analysis, dyad::SweepResult and the batched evaluation, so a change of those
// structures is followed here only. Pure C++ (no Python): the benchmark uses it too.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dyad/assur/sweep.hpp"
#include "dyad/dynamics/analysis.hpp"
#include "dyad/dynamics/program.hpp"

namespace dyad::python {

inline constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();

/// A value of the library as a cell: NaN when it was not computed (or is not finite).
inline double cell(double value) { return std::isfinite(value) ? value : kMissing; }
inline double cell(const std::optional<double>& value) { return value ? cell(*value) : kMissing; }

struct Column {
    std::string name;
    std::vector<double> numbers;     ///< a numeric column (empty for a text column)
    std::vector<std::string> texts;  ///< a text column (status, problem)
    bool text = false;
};

struct Table {
    std::size_t rows = 0;
    std::vector<Column> columns;  ///< in a stable documented order
    /// The column named `name`, or nullptr.
    [[nodiscard]] const Column* find(const std::string& name) const;
};

/// Every quantity of `dyad analyze` per step, named like its CSV columns without the unit:
/// step, status, problem, the motion coordinates (by actuator name), L.x, L.y, L.theta,
/// L.vx, L.vy, L.omega, L.ax, L.ay, L.alpha per moving link, p_X.x … a_X.y per point, and
/// per actuator set S (its actuators A when it has several: S.A.…): S.status, S.effort,
/// S.rate_ratio (1 DOF) or S.A.rate[D] and S.rate_conditioning (n DOF), S.converted_effort
/// and S.virtual_power_residual (every set but the motion's), S.J.fx, S.J.fy, S.J.fn
/// (prismatic, slot), S.J.m (prismatic).
Table analysisTable(const Mechanism& mechanism, const Analysis& analysis);

/// The kinematic columns of a sweep (step, status, problem, coordinates, links, points).
Table sweepTable(const Mechanism& mechanism, const Plan& plan, const SweepResult& sweep);

/// Configurations evaluated one by one by a plan (no continuation between them): the
/// kinematics and, unless the mechanism's analysis is kinematic, the plan's efforts and
/// every joint's reaction under them. `x`, `xd`, `xdd` hold `rows` × plan.actuators.size()
/// values, row-major; they must be finite (checked by the caller). Columns: index,
/// status, problem, the coordinates, links, points, A.effort per plan actuator, J.fx, J.fy
/// (J.fn, J.m) per joint.
Table evaluateTable(const Mechanism& mechanism, const Plan& plan, std::span<const double> x, std::span<const double> xd,
                    std::span<const double> xdd, std::size_t rows);

/// Configurations evaluated one by one by a compiled program, one ProgramState for the call
/// (numeric groups start from the previous configuration solved, as evaluateTable): the
/// columns of evaluateTable for what the program's outputs compute, the others absent.
/// index, status, problem and the coordinates always; every link and point with
/// Outputs::allMotion (L.theta only with angles); else the motion of `points` only; with
/// forces, A.effort when Outputs::efforts and J.fx, J.fy (J.fn, J.m) for every joint with
/// allReactions, else for Outputs::reactionsAt (in the mechanism's order).
Table programTable(const Program& program, std::span<const PointId> points, std::span<const double> x,
                   std::span<const double> xd, std::span<const double> xdd, std::size_t rows);

/// A pair of actuator sets compared over the sweep (dyad::PairComparison by names).
struct PairRow {
    std::string first, second;           ///< actuator set names
    std::vector<std::string> predicted;  ///< joints the pair rule predicts to differ
    std::vector<std::string> joints;     ///< every joint, with its measured difference below
    std::vector<double> maxDifference;   ///< max over solved steps of |ΔF| + |ΔM|/L [N]
    double scale = 1.0;                  ///< the largest reaction (tolerances are relative to it)
};
std::vector<PairRow> pairRows(const Mechanism& mechanism, const Analysis& analysis);

/// What a design study keeps of an analysis.
struct Summary {
    std::size_t steps = 0;
    std::size_t failedSteps = 0;     ///< steps whose kinematics did not solve
    std::string status;              ///< "ok" or the first problem's status
    std::string problem;             ///< the first problem, described ("" when ok)
    std::vector<std::string> names;  ///< "peak_effort.A", "dead_points.A", "peak_reaction.J"
    std::vector<double> values;      ///< by name (NaN: nothing solved)
};

/// Per actuator (of every set) the peak |effort| over the solved steps and the number of
/// dead-point steps; per joint the peak |force| over the solved steps and every actuator set.
Summary summarize(const Mechanism& mechanism, const Analysis& analysis);

}  // namespace dyad::python
