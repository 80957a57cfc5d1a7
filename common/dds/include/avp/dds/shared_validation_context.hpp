#pragma once

#include <memory>
#include <mutex>

#include "avp/dds/conversion.hpp"

namespace avp::dds {

// The validation context that DDS listener threads read at every sample
// while the main thread may give it the premises later (a car agent learns
// them from the server). Each sample is validated against a snapshot that
// keeps the premises alive until it is done; setting them is safe from any
// thread (tests/dds: SharedValidationContext.*).
class SharedValidationContext {
 public:
  SharedValidationContext() = default;
  explicit SharedValidationContext(std::shared_ptr<const Premises> premises) : premises_(std::move(premises)) {}

  void setPremises(std::shared_ptr<const Premises> premises) {
    std::lock_guard lock(mutex_);
    premises_ = std::move(premises);
  }
  std::shared_ptr<const Premises> premises() const {
    std::lock_guard lock(mutex_);
    return premises_;
  }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const Premises> premises_;
};

}  // namespace avp::dds
