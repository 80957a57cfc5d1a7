#include "avp/sim/tick_barrier.hpp"

#include <algorithm>

namespace avp::sim {

void TickBarrier::acknowledge(const std::string& process_id, std::uint64_t tick) {
  if (retired_.contains(process_id)) return;
  auto [it, fresh] = processes_.emplace(process_id, tick);
  if (!fresh) it->second = std::max(it->second, tick);
}

void TickBarrier::commandReceived(const std::string& car_id, std::uint64_t tick) {
  if (retired_.contains(car_id)) return;
  auto [it, fresh] = cars_.emplace(car_id, tick);
  if (!fresh) it->second = std::max(it->second, tick);
}

void TickBarrier::opened(std::uint64_t tick, Clock::time_point now) {
  tick_ = tick;
  opened_at_ = now;
}

bool TickBarrier::complete() const {
  const auto done = [&](const auto& entry) { return entry.second >= tick_; };
  return std::all_of(processes_.begin(), processes_.end(), done) && std::all_of(cars_.begin(), cars_.end(), done);
}

std::vector<std::string> TickBarrier::dropSilent(Clock::time_point now) {
  std::vector<std::string> dropped;
  if (now - opened_at_ < timeout_) return dropped;
  for (auto* table : {&processes_, &cars_}) {
    for (auto it = table->begin(); it != table->end();) {
      if (it->second < tick_) {
        dropped.push_back(table == &cars_ ? "car " + it->first : it->first);
        it = table->erase(it);
      } else {
        ++it;
      }
    }
  }
  return dropped;
}

void TickBarrier::retire(const std::string& id) {
  retired_.insert(id);
  processes_.erase(id);
  cars_.erase(id);
}

}  // namespace avp::sim
