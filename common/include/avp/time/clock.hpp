#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <expected>
#include <memory>
#include <string>
#include <string_view>

namespace avp {

// Nanoseconds: every time stamp of the protocol (docs/design.md, Time).
using TimeNs = std::int64_t;

constexpr double toSeconds(TimeNs t) { return static_cast<double>(t) * 1e-9; }
constexpr TimeNs fromSeconds(double seconds) { return static_cast<TimeNs>(seconds * 1e9); }

// `real`: the host's clock (deployment; hosts synchronised by NTP or PTP).
// `lockstep`: the simulator owns time and every process follows its ticks.
enum class ClockMode { kReal, kLockstep };

std::expected<ClockMode, std::string> parseClockMode(std::string_view text);
std::string_view toString(ClockMode mode);

class Clock {
 public:
  virtual ~Clock() = default;
  virtual ClockMode mode() const = 0;
  virtual TimeNs now() const = 0;
};

// Nanoseconds since the Unix epoch, from the system clock: comparable across
// synchronised hosts, unlike steady_clock.
class RealClock final : public Clock {
 public:
  ClockMode mode() const override { return ClockMode::kReal; }
  TimeNs now() const override;
};

// Time stands still until the simulator's next tick moves it forward.
class LockstepClock final : public Clock {
 public:
  explicit LockstepClock(TimeNs start = 0) : now_(start) {}
  ClockMode mode() const override { return ClockMode::kLockstep; }
  TimeNs now() const override { return now_.load(std::memory_order_acquire); }
  // Returns false (and keeps the current time) if `t` is in the past: a tick
  // that goes backwards is a fault of the sender, not a time to adopt.
  bool advanceTo(TimeNs t);

 private:
  std::atomic<TimeNs> now_;
};

std::unique_ptr<Clock> makeClock(ClockMode mode);

}  // namespace avp
