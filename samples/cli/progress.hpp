// The progress bar of the tool on standard error: for runs that last more than about a
// second, only on a terminal, never with --quiet.
#pragma once

#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <string>

namespace dyad::cli {

/// When and what to draw, given the elapsed time: no clock and no terminal of its own, so
/// that tests can drive it.
class ProgressBar {
public:
    /// Shown only when `enabled` (standard error is a terminal and no --quiet), and only
    /// from `delay` seconds on; redrawn at most every `interval` seconds.
    explicit ProgressBar(bool enabled, double delay = 1.0, double interval = 0.1);

    /// The text to write after `done` of `total` items of the phase `label` (e.g.
    /// "analyze", "write"), `elapsed` seconds after the start: "\r" and the line, or empty
    /// when nothing is to be drawn now.
    std::string update(const std::string& label, std::size_t done, std::size_t total, double elapsed);
    /// The text that clears the bar's line (empty if the bar was never drawn).
    std::string finish();
    [[nodiscard]] bool enabled() const { return enabled_; }

    /// The bar's line: "dyad: analyze [#####...............]  25% 5000/20000".
    static std::string line(const std::string& label, std::size_t done, std::size_t total);

private:
    bool enabled_;
    double delay_, interval_;
    double lastDrawn_ = -1.0;
    std::size_t drawnWidth_ = 0;  ///< characters of the last line drawn (0: none)
};

/// A ProgressBar on standard error, timed from its construction by the steady clock.
class TerminalProgress {
public:
    /// Enabled when standard error is a terminal and not `quiet`.
    explicit TerminalProgress(bool quiet);
    ~TerminalProgress();
    TerminalProgress(const TerminalProgress&) = delete;
    TerminalProgress& operator=(const TerminalProgress&) = delete;

    void update(const std::string& label, std::size_t done, std::size_t total);
    /// Clears the bar (before other messages are written to standard error).
    void finish();

private:
    ProgressBar bar_;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace dyad::cli
