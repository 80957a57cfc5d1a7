#pragma once

// Which fastddsgen PubSubType serialises each IDL message type.

#include <mutex>

#include <fastdds/dds/topic/TypeSupport.hpp>

#include "avp_protocolPubSubTypes.h"
#include "avp_simPubSubTypes.h"

namespace avp::dds {

template <typename Idl>
struct PubSubTypeOf;

#define AVP_DDS_PUBSUB_TYPE(Name)                  \
  template <>                                      \
  struct PubSubTypeOf<avp_msg::Name> {             \
    using type = avp_msg::Name##PubSubType;        \
  };

AVP_DDS_PUBSUB_TYPE(Premises)
AVP_DDS_PUBSUB_TYPE(PlaceStatus)
AVP_DDS_PUBSUB_TYPE(ParkingRequest)
AVP_DDS_PUBSUB_TYPE(Assignment)
AVP_DDS_PUBSUB_TYPE(CarStatus)
AVP_DDS_PUBSUB_TYPE(LocalisationFix)
AVP_DDS_PUBSUB_TYPE(MovingObjects)
AVP_DDS_PUBSUB_TYPE(CarCommand)
AVP_DDS_PUBSUB_TYPE(OperatorRequest)
AVP_DDS_PUBSUB_TYPE(Diagnostics)
AVP_DDS_PUBSUB_TYPE(LaserScan)
AVP_DDS_PUBSUB_TYPE(Odometry)
AVP_DDS_PUBSUB_TYPE(Detections)
AVP_DDS_PUBSUB_TYPE(VehicleCommand)
AVP_DDS_PUBSUB_TYPE(CollisionEvent)
AVP_DDS_PUBSUB_TYPE(ClockTick)
AVP_DDS_PUBSUB_TYPE(TickAck)
AVP_DDS_PUBSUB_TYPE(GroundTruth)

#undef AVP_DDS_PUBSUB_TYPE

// fastddsgen's getKey() serialises the key into one buffer of the type
// object, which a participant shares between its writers and readers of a
// topic: a process that both writes and reads a keyed topic (a car agent:
// avp/car_status, avp/diagnostics) would compute two keys in it at once, on
// its main thread and a listener's, and may file a sample under another
// instance. One lock per type object serialises them (found by the
// ThreadSanitizer run, docs/testing.md).
template <typename PubSubType>
class KeyLockedPubSubType final : public PubSubType {
 public:
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override {
    std::lock_guard lock(key_mutex_);
    return PubSubType::getKey(data, handle, force_md5);
  }

 private:
  std::mutex key_mutex_;
};

template <typename Idl>
eprosima::fastdds::dds::TypeSupport makeTypeSupport() {
  return eprosima::fastdds::dds::TypeSupport(new KeyLockedPubSubType<typename PubSubTypeOf<Idl>::type>());
}

}  // namespace avp::dds
