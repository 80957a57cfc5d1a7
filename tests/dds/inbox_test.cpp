// dds::Inbox and dds::SharedValidationContext: what the listener threads and
// a process's main loop share.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "avp/dds/inbox.hpp"
#include "avp/dds/shared_validation_context.hpp"
#include "avp/premises/premises_loader.hpp"

namespace avp::dds {
namespace {

using namespace std::chrono_literals;

TEST(Inbox, TakesEverythingQueuedInOrderOfArrivalAndOnlyOnce) {
  Inbox<int> inbox;
  for (int i = 1; i <= 3; ++i) inbox.push(i);
  EXPECT_EQ(inbox.take(0ns), (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(inbox.take(0ns).empty());
}

TEST(Inbox, ATakeWaitsUntilWhatItIsReadyForHasComeFromAnotherThread) {
  Inbox<int> inbox;
  std::thread producer([&] {
    for (int i = 1; i <= 5; ++i) {
      std::this_thread::sleep_for(2ms);
      inbox.push(i);
    }
  });
  // Ready only once 5 has come: everything before it comes with it.
  const auto taken = inbox.take(60s, [](const std::vector<int>& q) { return !q.empty() && q.back() == 5; });
  producer.join();
  EXPECT_EQ(taken, (std::vector<int>{1, 2, 3, 4, 5}));
}

TEST(Inbox, ATakeWhoseWaitEndsReturnsWhatIsQueued) {
  Inbox<int> inbox;
  inbox.push(7);
  EXPECT_EQ(inbox.take(1ms, [](const std::vector<int>&) { return false; }), std::vector<int>{7});
}

// Listeners validate against the premises while the main thread gives them:
// each sample is judged with no premises or with the whole of them.
TEST(SharedValidationContext, PremisesGivenWhileSamplesAreValidatedAreSeenWholeOrNotAtAll) {
  SharedValidationContext context;
  const avp_msg::PlaceStatus unknown =
      toIdl(PlaceStatus{.stamp = 1, .place_id = "no-such-place", .state = PlaceState::kFree, .car_id = ""});
  std::atomic<bool> given{false}, stop{false};
  std::atomic<int> accepted_without{0}, rejected_with{0}, wrong{0};
  std::vector<std::thread> listeners;
  for (int n = 0; n < 2; ++n) {
    listeners.emplace_back([&] {
      while (!stop) {
        const bool was_given = given;
        const auto premises = context.premises();
        const bool rejected = !fromIdl(unknown, ValidationContext{premises.get()}).has_value();
        if (premises == nullptr && !rejected) ++accepted_without;
        if (premises != nullptr && rejected) ++rejected_with;
        if ((premises == nullptr && rejected) || (was_given && premises == nullptr)) ++wrong;
      }
    });
  }
  std::this_thread::sleep_for(5ms);
  context.setPremises(std::make_shared<const Premises>(*loadPremisesFile(AVP_MAPS_DIR "/small.textproto")));
  given = true;
  std::this_thread::sleep_for(5ms);
  stop = true;
  for (auto& l : listeners) l.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_GT(rejected_with.load(), 0) << "an unknown place is rejected once the premises are known";
}

}  // namespace
}  // namespace avp::dds
