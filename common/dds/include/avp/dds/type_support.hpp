#pragma once

// Which fastddsgen PubSubType serialises each IDL message type.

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

template <typename Idl>
eprosima::fastdds::dds::TypeSupport makeTypeSupport() {
  return eprosima::fastdds::dds::TypeSupport(new typename PubSubTypeOf<Idl>::type());
}

}  // namespace avp::dds
