#pragma once

#include <atomic>
#include <chrono>
#include <expected>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fmt/format.h>

#include "avp/dds/participant.hpp"
#include "avp/dds/qos.hpp"
#include "avp/dds/type_support.hpp"

namespace avp::dds {

struct WriterCallbacks {
  std::function<void(int matched_readers)> on_matched{};
  std::function<void()> on_deadline_missed{};  // this writer did not write in time
  std::function<void()> on_liveliness_lost{};
};

// A typed DataWriter on one topic, with the topic's QoS profile.
template <typename Idl>
class Writer {
 public:
  static std::expected<std::unique_ptr<Writer>, std::string> create(Participant& participant, const TopicSpec& spec,
                                                                    WriterCallbacks callbacks = {}) {
    auto topic = participant.topic(spec, makeTypeSupport<Idl>());
    if (!topic) return std::unexpected(topic.error());
    std::unique_ptr<Writer> writer(new Writer(participant, spec, std::move(callbacks)));
    writer->writer_ = participant.publisher(spec.qos.partition)
                          ->create_datawriter(*topic, writerQos(spec.qos), &writer->listener_,
                                              eprosima::fastdds::dds::StatusMask::all());
    if (writer->writer_ == nullptr) return std::unexpected(fmt::format("cannot create a writer on {}", spec.name));
    return writer;
  }

  ~Writer() {
    if (writer_ != nullptr) participant_.publisher(spec_.qos.partition)->delete_datawriter(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // False when the middleware refused the sample (history full of
  // unacknowledged samples past the blocking time, or shutting down).
  bool write(const Idl& sample) { return writer_->write(const_cast<Idl*>(&sample)); }

  int matchedReaders() const { return listener_.matched.load(); }

  // Waits until at least `count` readers have matched (discovery is not instant).
  bool waitForReaders(int count, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (matchedReaders() < count) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  // Blocks until every matched reader has acknowledged what was written.
  bool waitForAcknowledgments(std::chrono::milliseconds timeout) {
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
    return writer_->wait_for_acknowledgments({static_cast<std::int32_t>(s.count()),
                                              static_cast<std::uint32_t>((timeout - s).count() * 1'000'000)}) ==
           ReturnCode_t::RETCODE_OK;
  }

  const TopicSpec& spec() const { return spec_; }

 private:
  struct Listener final : eprosima::fastdds::dds::DataWriterListener {
    explicit Listener(WriterCallbacks cb) : callbacks(std::move(cb)) {}
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& status) override {
      matched = status.current_count;
      if (callbacks.on_matched) callbacks.on_matched(status.current_count);
    }
    void on_offered_deadline_missed(eprosima::fastdds::dds::DataWriter*,
                                    const eprosima::fastdds::dds::OfferedDeadlineMissedStatus&) override {
      if (callbacks.on_deadline_missed) callbacks.on_deadline_missed();
    }
    void on_liveliness_lost(eprosima::fastdds::dds::DataWriter*,
                            const eprosima::fastdds::dds::LivelinessLostStatus&) override {
      if (callbacks.on_liveliness_lost) callbacks.on_liveliness_lost();
    }
    WriterCallbacks callbacks;
    std::atomic<int> matched{0};
  };

  Writer(Participant& participant, const TopicSpec& spec, WriterCallbacks callbacks)
      : participant_(participant), spec_(spec), listener_(std::move(callbacks)) {}

  Participant& participant_;
  TopicSpec spec_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace avp::dds
