#pragma once

#include "avp/dds/topics.hpp"

namespace avp::test {

// The way back of the round-trip tests: same type and QoS as avp/car_status.
inline constexpr dds::TopicSpec kCarStatusEcho{"test/car_status_echo", "avp_msg::CarStatus",
                                               dds::topics::kCarStatus.qos};

}  // namespace avp::test
