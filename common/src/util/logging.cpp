#include "avp/util/logging.hpp"

#include <cstdlib>
#include <fmt/format.h>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace avp {

std::expected<spdlog::level::level_enum, std::string> parseLogLevel(std::string_view text) {
  static constexpr std::pair<std::string_view, spdlog::level::level_enum> kLevels[] = {
      {"trace", spdlog::level::trace}, {"debug", spdlog::level::debug}, {"info", spdlog::level::info},
      {"warn", spdlog::level::warn},   {"error", spdlog::level::err},   {"critical", spdlog::level::critical},
      {"off", spdlog::level::off}};
  for (const auto& [name, level] : kLevels) {
    if (text == name) return level;
  }
  return std::unexpected(
      fmt::format("unknown log level '{}': expected trace, debug, info, warn, error, critical or off", text));
}

std::expected<void, std::string> setupLogging(std::string_view process_name, std::string_view level) {
  std::string_view chosen = level;
  std::string source = "--log-level";
  if (chosen.empty()) {
    if (const char* env = std::getenv("AVP_LOG_LEVEL"); env != nullptr && *env != '\0') {
      chosen = env;
      source = "AVP_LOG_LEVEL";
    } else {
      chosen = "info";
    }
  }
  auto parsed = parseLogLevel(chosen);
  if (!parsed) return std::unexpected(fmt::format("{}: {}", source, parsed.error()));

  spdlog::drop(std::string(process_name));  // set up again: replace, do not throw
  auto logger = spdlog::stderr_color_mt(std::string(process_name));
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %n %^%l%$ %v");
  logger->set_level(*parsed);
  spdlog::set_default_logger(std::move(logger));
  return {};
}

}  // namespace avp
