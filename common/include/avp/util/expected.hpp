#pragma once

#include <expected>
#include <stdexcept>
#include <string>

namespace avp {

// The value, or an `Error` (std::runtime_error unless told) carrying the
// reason: for mains and benchmarks, where a failed setup step ends the
// program with its message. Mains take a bad flag's value as
// std::invalid_argument, which they answer with the usage exit status 64.
template <typename Error = std::runtime_error, typename T>
T valueOrThrow(std::expected<T, std::string> value) {
  if (!value) throw Error(value.error());
  return std::move(*value);
}

}  // namespace avp
