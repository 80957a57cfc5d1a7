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

// The name of a field, e.g. objects[3].prediction[0].spread, as a chain of
// parts that is only spelt out when a check fails: valid messages (nearly
// all) cost no string building. A part refers to its parent, so a chain made
// with then() must not outlive the expression that made it (pass it on as an
// argument; keep only roots in variables).
class FieldName {
 public:
  FieldName(const char* name) : name_(name) {}  // NOLINT: implicit on purpose
  FieldName(std::string_view name, std::size_t index) : name_(name), index_(static_cast<long>(index)) {}

  FieldName then(std::string_view name) const { return FieldName(this, name, -1); }
  FieldName then(std::string_view name, std::size_t index) const {
    return FieldName(this, name, static_cast<long>(index));
  }
  // The same field, element `index` of it: covariance -> covariance[4].
  FieldName at(std::size_t index) const { return FieldName(parent_, name_, static_cast<long>(index)); }

  std::string str() const {
    std::string out = parent_ != nullptr ? parent_->str() + "." : std::string();
    out += name_;
    if (index_ >= 0) out += fmt::format("[{}]", index_);
    return out;
  }

 private:
  FieldName(const FieldName* parent, std::string_view name, long index) : parent_(parent), name_(name), index_(index) {}

  const FieldName* parent_ = nullptr;
  std::string_view name_;
  long index_ = -1;
};

class MessageCheck {
 public:
  MessageCheck(std::string_view type, const ValidationContext& context) : type_(type), context_(context) {}

  bool ok() const { return !rejection_; }
  Rejection rejection() const { return *rejection_; }
  const ValidationContext& context() const { return context_; }

  MessageCheck& fail(RejectReason reason, const std::string& detail) {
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

  MessageCheck& finite(const FieldName& field, double value) {
    if (ok() && !std::isfinite(value)) fail(RejectReason::kNonFinite, fmt::format("{} is {}", field.str(), value));
    return *this;
  }

  MessageCheck& positive(const FieldName& field, double value) {
    finite(field, value);
    if (ok() && !(value > 0.0)) fail(RejectReason::kInvalidValue, fmt::format("{} is {}, must be > 0", field.str(), value));
    return *this;
  }

  MessageCheck& nonNegative(const FieldName& field, double value) {
    finite(field, value);
    if (ok() && value < 0.0) fail(RejectReason::kInvalidValue, fmt::format("{} is {}, must be >= 0", field.str(), value));
    return *this;
  }

  MessageCheck& probability(const FieldName& field, double value) {
    finite(field, value);
    if (ok() && (value < 0.0 || value > 1.0)) {
      fail(RejectReason::kInvalidValue, fmt::format("{} is {}, must be in [0, 1]", field.str(), value));
    }
    return *this;
  }

  MessageCheck& id(const FieldName& field, const std::string& value, bool required = true) {
    if (!ok()) return *this;
    if (required && value.empty()) return fail(RejectReason::kMissingId, fmt::format("{} is empty", field.str()));
    if (value.size() > avp_msg::MAX_ID_LENGTH) {
      fail(RejectReason::kOversized,
           fmt::format("{} has {} characters, at most {}", field.str(), value.size(), avp_msg::MAX_ID_LENGTH));
    }
    return *this;
  }

  MessageCheck& text(const FieldName& field, const std::string& value) {
    if (ok() && value.size() > avp_msg::MAX_TEXT_LENGTH) {
      fail(RejectReason::kOversized,
           fmt::format("{} has {} characters, at most {}", field.str(), value.size(), avp_msg::MAX_TEXT_LENGTH));
    }
    return *this;
  }

  MessageCheck& size(const FieldName& field, std::size_t count, std::size_t max) {
    if (ok() && count > max) {
      fail(RejectReason::kOversized, fmt::format("{} has {} elements, at most {}", field.str(), count, max));
    }
    return *this;
  }

  // `last` is the highest enumerator the protocol defines.
  template <typename Enum>
  MessageCheck& enumeration(const FieldName& field, Enum value, Enum last) {
    if (ok() && static_cast<std::uint32_t>(value) > static_cast<std::uint32_t>(last)) {
      fail(RejectReason::kUnknownEnum,
           fmt::format("{} is {}, not a known value (0..{})", field.str(), static_cast<std::uint32_t>(value),
                       static_cast<std::uint32_t>(last)));
    }
    return *this;
  }

  MessageCheck& point(const FieldName& field, const avp_msg::Vec2& p) {
    finite(field.then("x"), p.x()).finite(field.then("y"), p.y());
    return inMap(field, p.x(), p.y());
  }

  MessageCheck& pose(const FieldName& field, const avp_msg::Pose2& p) {
    finite(field.then("x"), p.x())
        .finite(field.then("y"), p.y())
        .finite(field.then("heading"), p.heading());
    return inMap(field, p.x(), p.y());
  }

  MessageCheck& timedState(const FieldName& field, const avp_msg::TimedState& s) {
    finite(field.then("x"), s.x())
        .finite(field.then("y"), s.y())
        .finite(field.then("heading"), s.heading())
        .finite(field.then("speed"), s.speed())
        .finite(field.then("steering"), s.steering());
    return inMap(field, s.x(), s.y());
  }

  // Finite entries and a non-negative diagonal (a variance).
  template <std::size_t N>
  MessageCheck& covariance(const FieldName& field, const std::array<double, N>& c) {
    for (std::size_t i = 0; i < N && ok(); ++i) finite(field.at(i), c[i]);
    const std::size_t n = N == 9 ? 3 : 2;
    for (std::size_t i = 0; i < n && ok(); ++i) {
      if (c[i * n + i] < 0.0) {
        fail(RejectReason::kInvalidValue, fmt::format("{}[{}] is a negative variance ({})", field.str(), i * n + i, c[i * n + i]));
      }
    }
    return *this;
  }

  // With premises in the context, the point must lie inside its bounds.
  MessageCheck& inMap(const FieldName& field, double x, double y) {
    if (ok() && context_.premises != nullptr && !context_.premises->bounds.contains(Vec2(x, y))) {
      const auto& b = context_.premises->bounds;
      fail(RejectReason::kOutOfMap, fmt::format("{} ({:.2f}, {:.2f}) is outside the premises [{}, {}] x [{}, {}]",
                                                field.str(), x, y, b.min().x(), b.max().x(), b.min().y(), b.max().y()));
    }
    return *this;
  }

  // With premises in the context, a non-empty place id must name one of its places.
  MessageCheck& placeId(const FieldName& field, const std::string& value, bool required) {
    id(field, value, required);
    if (ok() && !value.empty() && context_.premises != nullptr && context_.premises->findPlace(value) == nullptr) {
      fail(RejectReason::kUnknownId, fmt::format("{} '{}' is not a place of premises '{}'", field.str(), value,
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
