#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <expected>
#include <map>
#include <string>
#include <string_view>

namespace avp {

// Why a message from the network (or a file) was not accepted.
enum class RejectReason : std::uint8_t {
  kUnknownVersion,  // protocol_version is not ours
  kNonFinite,       // NaN or infinity where a number must be finite
  kOversized,       // a sequence or string longer than the protocol allows
  kUnknownEnum,     // an enumerator the protocol does not define
  kMissingId,       // an empty id where one is required
  kUnknownId,       // an id that names nothing we know (place, car, node)
  kOutOfMap,        // coordinates outside the premises
  kInvalidValue,    // out of its physical range (negative size, probability > 1...)
};
inline constexpr std::size_t kRejectReasonCount = 8;

std::string_view toString(RejectReason reason);

struct Rejection {
  RejectReason reason;
  std::string detail;  // which field, and its value

  std::string describe() const;
};

template <typename T>
using Validated = std::expected<T, Rejection>;

// Counts rejections by reason; thread-safe (DDS listeners run on their own
// threads). Published in diagnostics as "rejected.<reason>".
class RejectionCounters {
 public:
  void count(RejectReason reason) { counts_[static_cast<std::size_t>(reason)].fetch_add(1, std::memory_order_relaxed); }
  std::uint64_t get(RejectReason reason) const {
    return counts_[static_cast<std::size_t>(reason)].load(std::memory_order_relaxed);
  }
  std::uint64_t total() const;
  // The non-zero counts into a diagnostics counter map, as "rejected.<reason>".
  void addTo(std::map<std::string, std::uint64_t>& counters) const;

 private:
  std::array<std::atomic<std::uint64_t>, kRejectReasonCount> counts_{};
};

}  // namespace avp
