#pragma once

#include <expected>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

namespace avp {

// Parses trace, debug, info, warn, error, critical or off.
std::expected<spdlog::level::level_enum, std::string> parseLogLevel(std::string_view text);

// Makes spdlog's default logger write to stderr, tagged with the process name.
// The level is `level` when not empty (a --log-level flag), otherwise the
// AVP_LOG_LEVEL environment variable, otherwise info.
std::expected<void, std::string> setupLogging(std::string_view process_name, std::string_view level = {});

}  // namespace avp
