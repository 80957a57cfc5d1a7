#include "avp/util/expected.hpp"
#include "wrapped_path.hpp"

#include <stdexcept>

#include "avp/dds/reader.hpp"
#include "avp/dds/writer.hpp"

namespace avp::bench {

namespace {

constexpr dds::TopicSpec kPing{kWrappedPing, "avp_msg::CarStatus", dds::topics::kCarStatus.qos};
constexpr dds::TopicSpec kPong{kWrappedPong, "avp_msg::CarStatus", dds::topics::kCarStatus.qos};


CarStatus makeStatus(std::int64_t seq) {
  CarStatus s;
  s.stamp = seq;
  s.car_id = "bench-car";
  s.state = {seq, {12.0, 8.0, 0.4, 1.5, 0.05}};
  s.mission = MissionState::kDriving;
  s.place_id = "A01";
  return s;
}

class WrappedPinger final : public PingPath {
 public:
  explicit WrappedPinger(dds::Participant& participant) {
    reader_ = valueOrThrow(dds::Reader<avp_msg::CarStatus>::create(
        participant, kPong,
        {.on_sample = dds::validated<avp_msg::CarStatus>(kPong.name, rejected_, nullptr,
                                                         [this](const CarStatus& s, const dds::SampleMeta&) {
                                                           mailbox_.deliver(s.stamp);
                                                         })}));
    writer_ = valueOrThrow(dds::Writer<avp_msg::CarStatus>::create(participant, kPing));
  }

  std::optional<double> roundTrip(std::int64_t seq) override {
    const auto start = std::chrono::steady_clock::now();
    writer_->write(dds::toIdl(makeStatus(seq)));
    if (!mailbox_.waitFor(seq, std::chrono::milliseconds(500))) return std::nullopt;
    return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  }

 private:
  RejectionCounters rejected_;
  PongMailbox mailbox_;
  std::unique_ptr<dds::Reader<avp_msg::CarStatus>> reader_;
  std::unique_ptr<dds::Writer<avp_msg::CarStatus>> writer_;
};

struct WrappedEcho {
  RejectionCounters rejected;
  std::unique_ptr<dds::Writer<avp_msg::CarStatus>> writer;
  std::unique_ptr<dds::Reader<avp_msg::CarStatus>> reader;
};

}  // namespace

std::unique_ptr<PingPath> makeWrappedPinger(dds::Participant& participant) {
  return std::make_unique<WrappedPinger>(participant);
}

std::shared_ptr<void> startWrappedEcho(dds::Participant& participant) {
  auto echo = std::make_shared<WrappedEcho>();
  echo->writer = valueOrThrow(dds::Writer<avp_msg::CarStatus>::create(participant, kPong));
  auto* writer = echo->writer.get();
  echo->reader = valueOrThrow(dds::Reader<avp_msg::CarStatus>::create(
      participant, kPing,
      {.on_sample = dds::validated<avp_msg::CarStatus>(
           kPing.name, echo->rejected, nullptr,
           [writer](const CarStatus& s, const dds::SampleMeta&) { writer->write(dds::toIdl(s)); })}));
  return echo;
}

}  // namespace avp::bench
