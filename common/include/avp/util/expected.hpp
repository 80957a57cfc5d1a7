#pragma once

#include <expected>
#include <stdexcept>
#include <string>

namespace avp {

// The value, or a std::runtime_error carrying the reason: for mains and
// benchmarks, where a failed setup step ends the program with its message.
template <typename T>
T valueOrThrow(std::expected<T, std::string> value) {
  if (!value) throw std::runtime_error(value.error());
  return std::move(*value);
}

}  // namespace avp
