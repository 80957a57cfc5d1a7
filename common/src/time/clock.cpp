#include "avp/time/clock.hpp"

#include <fmt/format.h>

namespace avp {

std::expected<ClockMode, std::string> parseClockMode(std::string_view text) {
  if (text == "real") return ClockMode::kReal;
  if (text == "lockstep") return ClockMode::kLockstep;
  return std::unexpected(fmt::format("unknown clock mode '{}': expected 'real' or 'lockstep'", text));
}

std::string_view toString(ClockMode mode) { return mode == ClockMode::kReal ? "real" : "lockstep"; }

TimeNs RealClock::now() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

bool LockstepClock::advanceTo(TimeNs t) {
  TimeNs current = now_.load(std::memory_order_acquire);
  while (t >= current) {
    if (now_.compare_exchange_weak(current, t, std::memory_order_acq_rel)) return true;
  }
  return false;
}

std::unique_ptr<Clock> makeClock(ClockMode mode) {
  if (mode == ClockMode::kReal) return std::make_unique<RealClock>();
  return std::make_unique<LockstepClock>();
}

}  // namespace avp
