#pragma once

#include <chrono>
#include <cstdlib>
#include <string>

namespace avp::test {

// How much longer than its own wall-clock limits a test may wait: 1 unless
// AVP_TEST_TIME_SCALE says more (an instrumented build runs its processes
// several times slower; tests/CMakeLists.txt sets it with the ctest timeouts).
inline double timeScale() {
  const char* text = std::getenv("AVP_TEST_TIME_SCALE");
  if (text == nullptr) return 1.0;
  const double scale = std::strtod(text, nullptr);
  return scale >= 1.0 ? scale : 1.0;
}

template <typename Rep, typename Period>
std::chrono::milliseconds scaled(std::chrono::duration<Rep, Period> d) {
  return std::chrono::milliseconds(static_cast<long long>(
      timeScale() * static_cast<double>(std::chrono::duration_cast<std::chrono::milliseconds>(d).count())));
}

}  // namespace avp::test
