#pragma once

#include <chrono>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace avp::sim {

// The lockstep rendezvous (docs/design.md, Time). A process registers by
// acknowledging any tick; the world advances past tick k only when every
// registered process has acknowledged k and every car that has ever been
// commanded has its command for k (an acknowledgement and a command travel
// on different topics, so either may arrive first). A process or car silent
// for longer than the timeout is reported and dropped from the wait; it
// rejoins with its next message.
class TickBarrier {
 public:
  using Clock = std::chrono::steady_clock;

  explicit TickBarrier(std::chrono::milliseconds timeout) : timeout_(timeout) {}

  void acknowledge(const std::string& process_id, std::uint64_t tick);
  void commandReceived(const std::string& car_id, std::uint64_t tick);

  // The world has just published `tick`.
  void opened(std::uint64_t tick, Clock::time_point now);
  bool complete() const;
  // Drops those silent since the tick opened longer than the timeout; returns them.
  std::vector<std::string> dropSilent(Clock::time_point now);
  // A car that has left the world (retrieved and driven away), and the
  // process of the same id: no longer waited for, and what they still send
  // is ignored (the agent acknowledges a tick or two before it ends, which
  // would bring it back into the wait and cost a timeout each). Pinned by
  // TickBarrier.ARetiredCarAndItsAgentAreNotWaitedFor.
  void retire(const std::string& id);

  std::size_t registeredProcesses() const { return processes_.size(); }
  bool knows(const std::string& process_id) const { return processes_.contains(process_id); }
  bool retired(const std::string& id) const { return retired_.contains(id); }
  std::uint64_t tick() const { return tick_; }

 private:
  std::chrono::milliseconds timeout_;
  std::uint64_t tick_ = 0;
  Clock::time_point opened_at_{};
  std::map<std::string, std::uint64_t> processes_;  // last tick acknowledged
  std::map<std::string, std::uint64_t> cars_;       // last tick commanded
  std::set<std::string> retired_;
};

}  // namespace avp::sim
