// The outputs of `dyad analyze`: every step as CSV or JSON (docs/cli.md). Numbers are
// formatted into a memory buffer that is written out in blocks of about a megabyte, step
// by step, so that the output never needs more memory than one block beside the Analysis.
#pragma once

#include <cstddef>
#include <functional>
#include <iosfwd>

#include "dyad/dynamics/analysis.hpp"

namespace dyad::cli {

/// Called while writing with the steps written and the steps there are.
using WriteProgress = std::function<void(std::size_t done, std::size_t total)>;

/// `value` as fmt's `{:.12g}` (and printf's `%.12g`) writes it: 12 significant digits,
/// trailing zeros dropped, an exponent below 1e-4 and from 1e12 on. `out` has room for 32
/// characters; returns the end.
char* formatGeneral12(char* out, double value);

/// One row per step: `step,status,` then the columns of docs/cli.md; numbers as
/// `{:.12g}`, an empty cell for a value not solved (never NaN or inf).
void writeCsv(std::ostream& out, const Mechanism& m, const Analysis& analysis, const WriteProgress& progress = {});

/// `{model, file, analysis, warnings, actuators, steps: [...], dead_points: [...]}`, each
/// step indented as nlohmann's dump(1) would, numbers as nlohmann writes them (shortest
/// round trip, `null` for a value not solved).
void writeJson(std::ostream& out, const Mechanism& m, const Analysis& analysis, const WriteProgress& progress = {});

}  // namespace dyad::cli
