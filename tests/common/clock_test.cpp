#include <chrono>

#include <gtest/gtest.h>

#include "avp/time/clock.hpp"

namespace avp {
namespace {

TEST(ClockMode, ParsesBothModesAndRejectsOthers) {
  EXPECT_EQ(parseClockMode("real").value(), ClockMode::kReal);
  EXPECT_EQ(parseClockMode("lockstep").value(), ClockMode::kLockstep);
  const auto bad = parseClockMode("fast");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().find("'fast'"), std::string::npos);
  EXPECT_EQ(toString(ClockMode::kLockstep), "lockstep");
}

TEST(LockstepClock, MovesOnlyForward) {
  LockstepClock clock(100);
  EXPECT_EQ(clock.now(), 100);
  EXPECT_TRUE(clock.advanceTo(fromSeconds(0.1) + 100));
  EXPECT_EQ(clock.now(), 100'000'100);
  EXPECT_FALSE(clock.advanceTo(5));
  EXPECT_EQ(clock.now(), 100'000'100);
  EXPECT_TRUE(clock.advanceTo(100'000'100));  // the same tick again is harmless
}

TEST(RealClock, FollowsTheSystemClock) {
  const auto clock = makeClock(ClockMode::kReal);
  EXPECT_EQ(clock->mode(), ClockMode::kReal);
  const TimeNs system =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  EXPECT_LT(std::abs(clock->now() - system), fromSeconds(1.0));
}

TEST(Time, SecondsRoundTrip) {
  EXPECT_DOUBLE_EQ(toSeconds(fromSeconds(2.5)), 2.5);
  EXPECT_EQ(fromSeconds(1e-9), 1);
}

}  // namespace
}  // namespace avp
