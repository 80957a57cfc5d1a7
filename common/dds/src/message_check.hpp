#pragma once

// Field-by-field validation of a received message. The first failed check is
// kept (with the field's name and value); later checks are skipped, so a
// caller can chain them and test once at the end.

#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "avp/dds/conversion.hpp"

namespace avp::dds {

class MessageCheck {
 public:
  MessageCheck(std::string_view type, const ValidationContext& context) : type_(type), context_(context) {}

  bool ok() const { return !rejection_; }
  Rejection rejection() const { return *rejection_; }
  const ValidationContext& context() const { return context_; }

  MessageCheck& fail(RejectReason reason, std::string detail) {
    if (ok()) rejection_ = Rejection{reason, fmt::format("{}.{}", type_, detail)};
    return *this;
  }

  MessageCheck& version(const avp_msg::MessageHeader& header) {
    if (ok() && header.protocol_version() != avp_msg::AVP_PROTOCOL_VERSION) {
      fail(RejectReason::kUnknownVersion, fmt::format("header.protocol_version is {}, this build speaks {}",
                                                      header.protocol_version(), avp_msg::AVP_PROTOCOL_VERSION));
    }
    return *this;
  }

  MessageCheck& finite(std::string_view field, double value) {
    if (ok() && !std::isfinite(value)) fail(RejectReason::kNonFinite, fmt::format("{} is {}", field, value));
    return *this;
  }

  MessageCheck& positive(std::string_view field, double value) {
    finite(field, value);
    if (ok() && !(value > 0.0)) fail(RejectReason::kInvalidValue, fmt::format("{} is {}, must be > 0", field, value));
    return *this;
  }

  MessageCheck& nonNegative(std::string_view field, double value) {
    finite(field, value);
    if (ok() && value < 0.0) fail(RejectReason::kInvalidValue, fmt::format("{} is {}, must be >= 0", field, value));
    return *this;
  }

  MessageCheck& probability(std::string_view field, double value) {
    finite(field, value);
    if (ok() && (value < 0.0 || value > 1.0)) {
      fail(RejectReason::kInvalidValue, fmt::format("{} is {}, must be in [0, 1]", field, value));
    }
    return *this;
  }

  MessageCheck& id(std::string_view field, const std::string& value, bool required = true) {
    if (!ok()) return *this;
    if (required && value.empty()) return fail(RejectReason::kMissingId, fmt::format("{} is empty", field));
    if (value.size() > avp_msg::MAX_ID_LENGTH) {
      fail(RejectReason::kOversized,
           fmt::format("{} has {} characters, at most {}", field, value.size(), avp_msg::MAX_ID_LENGTH));
    }
    return *this;
  }

  MessageCheck& text(std::string_view field, const std::string& value) {
    if (ok() && value.size() > avp_msg::MAX_TEXT_LENGTH) {
      fail(RejectReason::kOversized,
           fmt::format("{} has {} characters, at most {}", field, value.size(), avp_msg::MAX_TEXT_LENGTH));
    }
    return *this;
  }

  MessageCheck& size(std::string_view field, std::size_t count, std::size_t max) {
    if (ok() && count > max) {
      fail(RejectReason::kOversized, fmt::format("{} has {} elements, at most {}", field, count, max));
    }
    return *this;
  }

  // `last` is the highest enumerator the protocol defines.
  template <typename Enum>
  MessageCheck& enumeration(std::string_view field, Enum value, Enum last) {
    if (ok() && static_cast<std::uint32_t>(value) > static_cast<std::uint32_t>(last)) {
      fail(RejectReason::kUnknownEnum,
           fmt::format("{} is {}, not a known value (0..{})", field, static_cast<std::uint32_t>(value),
                       static_cast<std::uint32_t>(last)));
    }
    return *this;
  }

  MessageCheck& point(std::string_view field, const avp_msg::Vec2& p) {
    finite(fmt::format("{}.x", field), p.x()).finite(fmt::format("{}.y", field), p.y());
    return inMap(field, p.x(), p.y());
  }

  MessageCheck& pose(std::string_view field, const avp_msg::Pose2& p) {
    finite(fmt::format("{}.x", field), p.x())
        .finite(fmt::format("{}.y", field), p.y())
        .finite(fmt::format("{}.heading", field), p.heading());
    return inMap(field, p.x(), p.y());
  }

  MessageCheck& timedState(std::string_view field, const avp_msg::TimedState& s) {
    finite(fmt::format("{}.x", field), s.x())
        .finite(fmt::format("{}.y", field), s.y())
        .finite(fmt::format("{}.heading", field), s.heading())
        .finite(fmt::format("{}.speed", field), s.speed())
        .finite(fmt::format("{}.steering", field), s.steering());
    return inMap(field, s.x(), s.y());
  }

  // Finite entries and a non-negative diagonal (a variance).
  template <std::size_t N>
  MessageCheck& covariance(std::string_view field, const std::array<double, N>& c) {
    for (std::size_t i = 0; i < N && ok(); ++i) finite(fmt::format("{}[{}]", field, i), c[i]);
    const std::size_t n = N == 9 ? 3 : 2;
    for (std::size_t i = 0; i < n && ok(); ++i) {
      if (c[i * n + i] < 0.0) {
        fail(RejectReason::kInvalidValue, fmt::format("{}[{}] is a negative variance ({})", field, i * n + i, c[i * n + i]));
      }
    }
    return *this;
  }

  // With premises in the context, the point must lie inside its bounds.
  MessageCheck& inMap(std::string_view field, double x, double y) {
    if (ok() && context_.premises != nullptr && !context_.premises->bounds.contains(Vec2(x, y))) {
      const auto& b = context_.premises->bounds;
      fail(RejectReason::kOutOfMap, fmt::format("{} ({:.2f}, {:.2f}) is outside the premises [{}, {}] x [{}, {}]",
                                                field, x, y, b.min().x(), b.max().x(), b.min().y(), b.max().y()));
    }
    return *this;
  }

  // With premises in the context, a non-empty place id must name one of its places.
  MessageCheck& placeId(std::string_view field, const std::string& value, bool required) {
    id(field, value, required);
    if (ok() && !value.empty() && context_.premises != nullptr && context_.premises->findPlace(value) == nullptr) {
      fail(RejectReason::kUnknownId, fmt::format("{} '{}' is not a place of premises '{}'", field, value,
                                                 context_.premises->id));
    }
    return *this;
  }

 private:
  std::string type_;
  ValidationContext context_;
  std::optional<Rejection> rejection_;
};

}  // namespace avp::dds
