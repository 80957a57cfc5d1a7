#pragma once

#include <expected>
#include <memory>
#include <string>

#include <gtest/gtest.h>

namespace avp::test {

// A DDS entity a test needs: a failure to create it fails the test, with why.
template <typename T>
std::unique_ptr<T> made(std::expected<std::unique_ptr<T>, std::string> v) {
  EXPECT_TRUE(v.has_value()) << (v.has_value() ? "" : v.error());
  return std::move(*v);
}

}  // namespace avp::test
