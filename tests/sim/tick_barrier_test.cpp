#include <gtest/gtest.h>

#include "avp/sim/tick_barrier.hpp"

namespace avp::sim {
namespace {

using namespace std::chrono_literals;

TEST(TickBarrier, WaitsForEveryProcessAndEveryCommandedCar) {
  TickBarrier barrier(100ms);
  const auto t0 = TickBarrier::Clock::time_point{};
  barrier.acknowledge("server", 0);
  barrier.acknowledge("car-agent-1", 0);
  barrier.opened(1, t0);
  EXPECT_FALSE(barrier.complete());
  barrier.acknowledge("server", 1);
  EXPECT_FALSE(barrier.complete());
  barrier.acknowledge("car-agent-1", 1);
  EXPECT_TRUE(barrier.complete());
  // Once a car has been commanded, its command for the tick is awaited too
  // (it may arrive after its agent's acknowledgement).
  barrier.commandReceived("car-1", 1);
  barrier.opened(2, t0);
  barrier.acknowledge("server", 2);
  barrier.acknowledge("car-agent-1", 2);
  EXPECT_FALSE(barrier.complete());
  barrier.commandReceived("car-1", 2);
  EXPECT_TRUE(barrier.complete());
}

TEST(TickBarrier, DropsTheSilentAfterTheTimeout) {
  TickBarrier barrier(100ms);
  const auto t0 = TickBarrier::Clock::time_point{};
  barrier.acknowledge("server", 0);
  barrier.acknowledge("stuck", 0);
  barrier.opened(1, t0);
  barrier.acknowledge("server", 1);
  EXPECT_TRUE(barrier.dropSilent(t0 + 50ms).empty()) << "not yet";
  EXPECT_EQ(barrier.dropSilent(t0 + 150ms), std::vector<std::string>{"stuck"});
  EXPECT_TRUE(barrier.complete());
  EXPECT_EQ(barrier.registeredProcesses(), 1u);
  // It rejoins with its next acknowledgement.
  barrier.acknowledge("stuck", 1);
  EXPECT_TRUE(barrier.knows("stuck"));
}

// A car driven away by its driver: neither it nor its agent is waited for
// any longer, and the agent's last acknowledgements do not bring it back.
TEST(TickBarrier, ARetiredCarAndItsAgentAreNotWaitedFor) {
  TickBarrier barrier(100ms);
  const auto t0 = TickBarrier::Clock::time_point{};
  barrier.acknowledge("server", 0);
  barrier.acknowledge("car-1", 0);
  barrier.commandReceived("car-1", 0);
  barrier.opened(1, t0);
  barrier.acknowledge("server", 1);
  EXPECT_FALSE(barrier.complete());
  barrier.retire("car-1");
  EXPECT_TRUE(barrier.complete());
  barrier.acknowledge("car-1", 1);
  barrier.commandReceived("car-1", 1);
  barrier.opened(2, t0);
  barrier.acknowledge("server", 2);
  EXPECT_TRUE(barrier.complete()) << "the agent's late acknowledgement of tick 1 brought it back";
  EXPECT_FALSE(barrier.knows("car-1"));
  EXPECT_TRUE(barrier.retired("car-1"));  // (the world does not log it as registering anew)
  EXPECT_FALSE(barrier.retired("server"));
  EXPECT_TRUE(barrier.dropSilent(t0 + 150ms).empty());
}

}  // namespace
}  // namespace avp::sim
