#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "avp/dds/topics.hpp"

namespace avp::dds {

// The Fast DDS QoS of a topic profile; writer and reader get the same policies.
eprosima::fastdds::dds::DataWriterQos writerQos(const TopicQos& qos);
eprosima::fastdds::dds::DataReaderQos readerQos(const TopicQos& qos);

}  // namespace avp::dds
