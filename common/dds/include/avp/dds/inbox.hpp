#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <utility>
#include <vector>

namespace avp::dds {

// What the DDS listener threads hand to a process's main loop: messages in
// order of arrival, pushed from any thread and taken all at once by the one
// thread that handles them, so that nothing the main loop owns is touched
// by a listener.
template <typename Message>
class Inbox {
 public:
  void push(Message message) {
    {
      std::lock_guard lock(mutex_);
      queued_.push_back(std::move(message));
    }
    changed_.notify_all();
  }

  // Waits at most `wait` until `ready(queued)` holds for what is queued,
  // then takes everything queued (which may be nothing).
  template <typename Ready>
  std::vector<Message> take(std::chrono::nanoseconds wait, Ready ready) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, wait, [&] { return ready(std::as_const(queued_)); });
    std::vector<Message> taken;
    taken.swap(queued_);
    return taken;
  }
  // Waits at most `wait` for a message, then takes everything queued.
  std::vector<Message> take(std::chrono::nanoseconds wait) {
    return take(wait, [](const std::vector<Message>& queued) { return !queued.empty(); });
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Message> queued_;
};

}  // namespace avp::dds
