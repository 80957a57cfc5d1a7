#pragma once

#include <chrono>
#include <string>
#include <vector>

#include <sys/types.h>

namespace avp {

// A process started by a test, a benchmark or a launcher: SIGTERM then, if it
// lingers, SIGKILL on destruction, so that nothing is left behind; and SIGTERM
// from the kernel if this process dies first (PR_SET_PDEATHSIG; note that
// the signal follows the *thread* that started the child, so start children
// from a thread that lives as long as they should). A program that cannot be
// executed exits 127.
class ChildProcess {
 public:
  explicit ChildProcess(std::vector<std::string> argv);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool running() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  void signal(int sig) const;
  // Waits for the exit; returns its status code, or -1 on timeout or a signal death.
  int wait(std::chrono::milliseconds timeout);
  // SIGTERM, a grace period, then SIGKILL.
  void stop();

 private:
  pid_t pid_ = -1;
};

}  // namespace avp
