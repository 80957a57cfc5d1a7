#include "avp/protocol/rejection.hpp"

#include <fmt/format.h>

namespace avp {

std::string_view toString(RejectReason reason) {
  switch (reason) {
    case RejectReason::kUnknownVersion: return "unknown_version";
    case RejectReason::kNonFinite: return "non_finite";
    case RejectReason::kOversized: return "oversized";
    case RejectReason::kUnknownEnum: return "unknown_enum";
    case RejectReason::kMissingId: return "missing_id";
    case RejectReason::kUnknownId: return "unknown_id";
    case RejectReason::kOutOfMap: return "out_of_map";
    case RejectReason::kInvalidValue: return "invalid_value";
  }
  return "unknown";
}

std::string Rejection::describe() const { return fmt::format("{}: {}", toString(reason), detail); }

std::uint64_t RejectionCounters::total() const {
  std::uint64_t sum = 0;
  for (const auto& c : counts_) sum += c.load(std::memory_order_relaxed);
  return sum;
}

void RejectionCounters::addTo(std::map<std::string, std::uint64_t>& counters) const {
  for (std::size_t r = 0; r < kRejectReasonCount; ++r) {
    const auto reason = static_cast<RejectReason>(r);
    if (get(reason) > 0) counters["rejected." + std::string(toString(reason))] = get(reason);
  }
}

}  // namespace avp
