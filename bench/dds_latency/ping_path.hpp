#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>

namespace avp::bench {

// Topics of the benchmark: pings go out on one, the echo process answers on
// the other. Same type and QoS as avp/car_status.
inline constexpr const char* kWrappedPing = "bench/wrapped_ping";
inline constexpr const char* kWrappedPong = "bench/wrapped_pong";
inline constexpr const char* kPlainPing = "bench/plain_ping";
inline constexpr const char* kPlainPong = "bench/plain_pong";

// Hands the sequence number of the latest pong from the DDS listener thread
// to the thread that sent the ping.
class PongMailbox {
 public:
  void deliver(std::int64_t seq) {
    {
      std::lock_guard lock(mutex_);
      last_ = seq;
    }
    cv_.notify_one();
  }
  bool waitFor(std::int64_t seq, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return last_ >= seq; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::int64_t last_ = -1;
};

// One way of doing a round trip: send ping `seq`, wait for its pong.
class PingPath {
 public:
  virtual ~PingPath() = default;
  // Microseconds, or nothing if the pong did not come back in time.
  virtual std::optional<double> roundTrip(std::int64_t seq) = 0;
};

}  // namespace avp::bench
