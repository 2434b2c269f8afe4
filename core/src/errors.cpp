#include "dyad/core/errors.hpp"

#include <fmt/format.h>

#include "dyad/core/log.hpp"
#include "dyad/core/status.hpp"

#include <spdlog/spdlog.h>

namespace dyad {

std::string toString(const SourceLocation& where)
{
    std::string text = where.file.empty() ? std::string("<model>") : where.file;
    if (where.line > 0) {
        text += fmt::format(":{}", where.line);
        if (where.column > 0) text += fmt::format(":{}", where.column);
    }
    return text;
}

std::string echoed(std::string_view text)
{
    constexpr std::size_t kLongest = 80;  // characters, quotes and ellipsis included
    std::size_t characters = 0;
    std::size_t cut = 0;  // byte offset after the 77th character
    for (std::size_t i = 0; i < text.size(); ++i)
        if ((static_cast<unsigned char>(text[i]) & 0xc0) != 0x80) {
            ++characters;
            if (characters == kLongest - 2) cut = i;
        }
    if (characters + 2 <= kLongest) return fmt::format("'{}'", text);
    // 77 characters, the ellipsis and the two quotes: 80.
    std::string count = std::to_string(characters);
    for (int i = static_cast<int>(count.size()) - 3; i > 0; i -= 3) count.insert(static_cast<std::size_t>(i), " ");
    return fmt::format("'{}…' ({} characters)", text.substr(0, cut), count);
}

namespace {
std::string composeMessage(const SourceLocation& where, const std::string& element, const std::string& problem)
{
    if (element.empty()) return fmt::format("{}: {}", toString(where), problem);
    return fmt::format("{}: {}: {}", toString(where), element, problem);
}
}  // namespace

std::string toString(const Warning& warning) { return composeMessage(warning.where, warning.element, warning.message); }

ModelError::ModelError(SourceLocation where, std::string element, std::string problem)
    : std::runtime_error(composeMessage(where, element, problem)),
      where_(std::move(where)),
      element_(std::move(element)),
      problem_(std::move(problem))
{
}

std::string_view toString(StepStatus status)
{
    switch (status) {
    case StepStatus::ok: return "ok";
    case StepStatus::cannotAssemble: return "cannot-assemble";
    case StepStatus::singular: return "singular";
    case StepStatus::deadPoint: return "dead-point";
    case StepStatus::noConvergence: return "no-convergence";
    case StepStatus::branchJump: return "branch-jump";
    }
    return "unknown";
}

std::string describe(const Outcome& outcome)
{
    if (outcome.ok()) return "ok";
    std::string text = fmt::format("{} in {}", toString(outcome.status), outcome.group);
    if (!outcome.stage.empty()) text += fmt::format(" ({})", outcome.stage);
    if (!outcome.measureName.empty()) text += fmt::format(": {} = {:.3g}", outcome.measureName, outcome.measure);
    return text;
}

std::shared_ptr<spdlog::logger> logger()
{
    static const std::shared_ptr<spdlog::logger> silent = std::make_shared<spdlog::logger>("dyad");
    if (auto registered = spdlog::get("dyad")) return registered;
    return silent;
}

}  // namespace dyad
