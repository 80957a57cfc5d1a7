#pragma once

#include <chrono>

namespace avp::dds {

// SIGINT and SIGTERM request a clean shutdown: the process's main loop waits
// on this, returns, and its destructors close the DDS entities (so that peers
// see the writers go instead of waiting for a lease to expire).
class ShutdownSignal {
 public:
  // Installs the handlers; call once, early in main.
  static void install();
  static bool requested();
  // Asks for shutdown from inside the process.
  static void request();
  // Sleeps until shutdown is requested or `timeout` passes; true if requested.
  static bool waitFor(std::chrono::nanoseconds timeout);
};

}  // namespace avp::dds
