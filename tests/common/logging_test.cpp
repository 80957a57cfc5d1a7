#include <cstdlib>

#include <gtest/gtest.h>

#include "avp/util/logging.hpp"

namespace avp {
namespace {

TEST(Logging, ParsesEveryLevelName) {
  EXPECT_EQ(parseLogLevel("debug").value(), spdlog::level::debug);
  EXPECT_EQ(parseLogLevel("error").value(), spdlog::level::err);
  EXPECT_EQ(parseLogLevel("off").value(), spdlog::level::off);
  EXPECT_FALSE(parseLogLevel("loud").has_value());
}

TEST(Logging, FlagWinsOverEnvironmentWhichWinsOverDefault) {
  ::unsetenv("AVP_LOG_LEVEL");
  ASSERT_TRUE(setupLogging("test").has_value());
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::info);

  ::setenv("AVP_LOG_LEVEL", "warn", 1);
  ASSERT_TRUE(setupLogging("test").has_value());
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::warn);

  ASSERT_TRUE(setupLogging("test", "trace").has_value());
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::trace);
  EXPECT_EQ(spdlog::default_logger()->name(), "test");

  ::setenv("AVP_LOG_LEVEL", "chatty", 1);
  const auto bad = setupLogging("test");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().find("AVP_LOG_LEVEL"), std::string::npos);
  ::unsetenv("AVP_LOG_LEVEL");
}

}  // namespace
}  // namespace avp
