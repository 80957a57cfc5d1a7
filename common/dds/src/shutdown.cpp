#include "avp/dds/shutdown.hpp"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <ctime>

#include <semaphore.h>

namespace avp::dds {

namespace {

std::atomic<bool> g_requested{false};
sem_t g_wakeup;
std::atomic<bool> g_installed{false};

void onSignal(int) {
  g_requested.store(true);
  sem_post(&g_wakeup);  // async-signal-safe
}

void ensureSemaphore() {
  bool expected = false;
  if (g_installed.compare_exchange_strong(expected, true)) sem_init(&g_wakeup, 0, 0);
}

}  // namespace

void ShutdownSignal::install() {
  ensureSemaphore();
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool ShutdownSignal::requested() { return g_requested.load(); }

void ShutdownSignal::request() {
  ensureSemaphore();
  g_requested.store(true);
  sem_post(&g_wakeup);
}

bool ShutdownSignal::waitFor(std::chrono::nanoseconds timeout) {
  ensureSemaphore();
  if (requested()) return true;
  timespec deadline{};
  clock_gettime(CLOCK_REALTIME, &deadline);
  const auto total = std::chrono::nanoseconds(deadline.tv_nsec) + timeout;
  deadline.tv_sec += static_cast<time_t>(std::chrono::duration_cast<std::chrono::seconds>(total).count());
  deadline.tv_nsec = static_cast<long>((total % std::chrono::seconds(1)).count());
  while (!requested()) {
    if (sem_timedwait(&g_wakeup, &deadline) != 0) {
      if (errno == EINTR) continue;
      break;  // timed out
    }
  }
  if (requested()) sem_post(&g_wakeup);  // let other waiters see it too
  return requested();
}

}  // namespace avp::dds
