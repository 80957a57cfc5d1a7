#pragma once

// The baseline: the same round trip written directly against Fast DDS, in
// the style of its examples, with the QoS of avp/car_status set by hand.

#include <memory>

#include "avp/dds/participant.hpp"
#include "ping_path.hpp"

namespace avp::bench {

std::unique_ptr<PingPath> makePlainPinger(int domain, dds::TransportProfile transport);
std::shared_ptr<void> startPlainEcho(int domain, dds::TransportProfile transport);

}  // namespace avp::bench
