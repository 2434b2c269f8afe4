#include "progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace dyad::cli {

namespace {
constexpr std::size_t kBarWidth = 30;
}

ProgressBar::ProgressBar(bool enabled, double delay, double interval)
    : enabled_(enabled), delay_(delay), interval_(interval)
{
}

std::string ProgressBar::line(const std::string& label, std::size_t done, std::size_t total)
{
    const std::size_t shown = std::min(done, total);
    const double fraction = total == 0 ? 1.0 : static_cast<double>(shown) / static_cast<double>(total);
    const auto filled = static_cast<std::size_t>(fraction * static_cast<double>(kBarWidth));
    return fmt::format("dyad: {} [{}{}] {:3}% {}/{}", label, std::string(filled, '#'),
                       std::string(kBarWidth - filled, '.'), static_cast<int>(fraction * 100.0), shown, total);
}

std::string ProgressBar::update(const std::string& label, std::size_t done, std::size_t total, double elapsed)
{
    if (!enabled_ || elapsed < delay_) return {};
    // Redraw at most every `interval` seconds, and once more when the phase is complete.
    if (lastDrawn_ >= 0.0 && elapsed - lastDrawn_ < interval_ && done < total) return {};
    lastDrawn_ = elapsed;
    std::string text = line(label, done, total);
    const std::size_t width = text.size();
    if (width < drawnWidth_) text.append(drawnWidth_ - width, ' ');  // the rest of a longer line
    drawnWidth_ = width;
    return "\r" + text;
}

std::string ProgressBar::finish()
{
    if (drawnWidth_ == 0) return {};
    std::string text = "\r" + std::string(drawnWidth_, ' ') + "\r";
    drawnWidth_ = 0;
    lastDrawn_ = -1.0;
    return text;
}

TerminalProgress::TerminalProgress(bool quiet)
    : bar_(!quiet && ::isatty(STDERR_FILENO) == 1), start_(std::chrono::steady_clock::now())
{
}

TerminalProgress::~TerminalProgress() { finish(); }

void TerminalProgress::update(const std::string& label, std::size_t done, std::size_t total)
{
    if (!bar_.enabled()) return;
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
    const std::string text = bar_.update(label, done, total, elapsed.count());
    if (text.empty()) return;
    std::fputs(text.c_str(), stderr);
    std::fflush(stderr);
}

void TerminalProgress::finish()
{
    const std::string text = bar_.finish();
    if (text.empty()) return;
    std::fputs(text.c_str(), stderr);
    std::fflush(stderr);
}

}  // namespace dyad::cli
