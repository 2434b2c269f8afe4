// Captures the 'dyad' logger's debug messages while it lives, to count the closed forms that
// hand a group to the numeric solve (the plan's passes and the program's kernels log each).
#pragma once

#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <memory>
#include <string>

namespace dyad::test {

class FallbackLog {
public:
    FallbackLog()
    {
        log_->set_level(spdlog::level::debug);
        spdlog::register_logger(log_);
    }
    ~FallbackLog() { spdlog::drop("dyad"); }
    FallbackLog(const FallbackLog&) = delete;
    FallbackLog& operator=(const FallbackLog&) = delete;

    /// The messages so far that hand a group to the numeric solve.
    [[nodiscard]] int count() const
    {
        int found = 0;
        for (const std::string& line : sink_->last_formatted())
            if (line.find("solving it numerically") != std::string::npos ||
                line.find("solving numerically") != std::string::npos)
                ++found;
        return found;
    }

private:
    std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_ = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
    std::shared_ptr<spdlog::logger> log_ = std::make_shared<spdlog::logger>("dyad", sink_);
};

}  // namespace dyad::test
