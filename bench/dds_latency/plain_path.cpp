#include "plain_path.hpp"

#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include "avp_protocolPubSubTypes.h"

namespace avp::bench {

namespace fdds = eprosima::fastdds::dds;

namespace {

// The QoS of avp/car_status, written out by hand.
template <typename Qos>
void carStatusQos(Qos& qos) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
  qos.deadline().period = eprosima::fastrtps::Duration_t(0, 500'000'000);
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = eprosima::fastrtps::Duration_t(2, 0);
  qos.liveliness().announcement_period = eprosima::fastrtps::Duration_t(0, 500'000'000);
}

// Participant, topics and endpoints of one side of the plain ping-pong.
class PlainSide {
 public:
  PlainSide(int domain, dds::TransportProfile transport, const char* out_topic, const char* in_topic,
            fdds::DataReaderListener* listener) {
    fdds::DomainParticipantQos pqos = fdds::PARTICIPANT_QOS_DEFAULT;
    if (transport != dds::TransportProfile::kDefault) {
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      if (transport == dds::TransportProfile::kUdpLoopback) udp->interfaceWhiteList.emplace_back("127.0.0.1");
      pqos.transport().use_builtin_transports = false;
      pqos.transport().user_transports.push_back(udp);
    }
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, pqos);
    if (participant_ == nullptr) throw std::runtime_error("plain: cannot create participant");
    fdds::TypeSupport type(new avp_msg::CarStatusPubSubType());
    type.register_type(participant_);
    auto* out = participant_->create_topic(out_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* in = participant_->create_topic(in_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos wqos = fdds::DATAWRITER_QOS_DEFAULT;
    carStatusQos(wqos);
    writer_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(out, wqos);
    fdds::DataReaderQos rqos = fdds::DATAREADER_QOS_DEFAULT;
    carStatusQos(rqos);
    reader_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(in, rqos, listener);
    if (writer_ == nullptr || reader_ == nullptr) throw std::runtime_error("plain: cannot create endpoints");
  }

  ~PlainSide() {
    reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  fdds::DataWriter* writer() const { return writer_; }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

class PlainPinger final : public PingPath, public fdds::DataReaderListener {
 public:
  PlainPinger(int domain, dds::TransportProfile transport) : side_(domain, transport, kPlainPing, kPlainPong, this) {
    ping_.car_id("bench-car");
    ping_.header().protocol_version(avp_msg::AVP_PROTOCOL_VERSION);
  }

  std::optional<double> roundTrip(std::int64_t seq) override {
    const auto start = std::chrono::steady_clock::now();
    ping_.header().stamp_ns(seq);
    side_.writer()->write(&ping_);
    if (!mailbox_.waitFor(seq, std::chrono::milliseconds(500))) return std::nullopt;
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  }

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&pong_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) mailbox_.deliver(pong_.header().stamp_ns());
    }
  }

 private:
  avp_msg::CarStatus ping_;
  avp_msg::CarStatus pong_;
  PongMailbox mailbox_;
  PlainSide side_;  // last: its listener (this) must be complete first
};

class PlainEcho final : public fdds::DataReaderListener {
 public:
  PlainEcho(int domain, dds::TransportProfile transport) : side_(domain, transport, kPlainPong, kPlainPing, this) {}

  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) side_.writer()->write(&sample_);
    }
  }

 private:
  avp_msg::CarStatus sample_;
  PlainSide side_;
};

}  // namespace

std::unique_ptr<PingPath> makePlainPinger(int domain, dds::TransportProfile transport) {
  return std::make_unique<PlainPinger>(domain, transport);
}

std::shared_ptr<void> startPlainEcho(int domain, dds::TransportProfile transport) {
  return std::make_shared<PlainEcho>(domain, transport);
}

}  // namespace avp::bench
