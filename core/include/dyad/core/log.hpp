// The library logs only through the spdlog logger named "dyad" and never configures
// sinks: an application that wants the messages registers a logger of that name
// (the dyad tool does); otherwise a null logger swallows them.
#pragma once

#include <memory>
#include <spdlog/logger.h>

namespace dyad {

/// The "dyad" logger if the application registered one, else a logger without sinks.
std::shared_ptr<spdlog::logger> logger();

}  // namespace dyad
