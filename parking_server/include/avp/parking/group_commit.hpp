#pragma once

#include <functional>

#include "avp/parking/journal.hpp"
#include "avp/parking/parking_service.hpp"

namespace avp::parking {

// Collects the effects of a batch of inputs, makes the journal durable with
// one sync for all of them, and only then hands them to `publish`: no answer
// leaves the server before the change it reports is on disk.
class GroupCommit {
 public:
  GroupCommit(Journal& journal, std::function<void(const Effects&)> publish)
      : journal_(journal), publish_(std::move(publish)) {}

  void add(Effects effects) { pending_.merge(std::move(effects)); }
  // Returns the number of changes published.
  std::size_t commit() {
    journal_.sync();
    const std::size_t n = pending_.assignments.size() + pending_.places.size() + pending_.commands.size();
    if (n > 0) publish_(pending_);
    pending_ = {};
    return n;
  }

 private:
  Journal& journal_;
  std::function<void(const Effects&)> publish_;
  Effects pending_;
};

}  // namespace avp::parking
