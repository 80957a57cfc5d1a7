#pragma once

#include <atomic>
#include <expected>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "avp/dds/conversion.hpp"
#include "avp/dds/inbox.hpp"
#include "avp/dds/participant.hpp"
#include "avp/dds/qos.hpp"
#include "avp/dds/shared_validation_context.hpp"
#include "avp/dds/type_support.hpp"

namespace avp::dds {

struct SampleMeta {
  TimeNs source_stamp = 0;  // the writer's time stamp (host clock)
};

struct LivelinessChange {
  int alive_writers;
  int not_alive_writers;
  int alive_change;      // +1: a writer became alive, -1: one lost its liveliness
  int not_alive_change;
};

template <typename Idl>
struct ReaderCallbacks {
  std::function<void(const Idl&, const SampleMeta&)> on_sample{};
  std::function<void(int matched_writers)> on_matched{};
  std::function<void(int total_missed)> on_deadline_missed{};  // an instance was not updated in time
  std::function<void(const LivelinessChange&)> on_liveliness_changed{};
};

// What a process keeps to hold readers of any type alive.
class AnyReader {
 public:
  virtual ~AnyReader() = default;
};

// A typed DataReader on one topic, with the topic's QoS profile. Callbacks
// run on a Fast DDS thread, one sample at a time.
template <typename Idl>
class Reader final : public AnyReader {
 public:
  static std::expected<std::unique_ptr<Reader>, std::string> create(Participant& participant, const TopicSpec& spec,
                                                                    ReaderCallbacks<Idl> callbacks) {
    auto topic = participant.topic(spec, makeTypeSupport<Idl>());
    if (!topic) return std::unexpected(topic.error());
    std::unique_ptr<Reader> reader(new Reader(participant, spec, std::move(callbacks)));
    reader->reader_ = participant.subscriber(spec.qos.partition)
                          ->create_datareader(*topic, readerQos(spec.qos), &reader->listener_,
                                              eprosima::fastdds::dds::StatusMask::all());
    if (reader->reader_ == nullptr) return std::unexpected(fmt::format("cannot create a reader on {}", spec.name));
    return reader;
  }

  ~Reader() override {
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      participant_.subscriber(spec_.qos.partition)->delete_datareader(reader_);
    }
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  int matchedWriters() const { return listener_.matched.load(); }
  const TopicSpec& spec() const { return spec_; }

 private:
  struct Listener final : eprosima::fastdds::dds::DataReaderListener {
    explicit Listener(ReaderCallbacks<Idl> cb) : callbacks(std::move(cb)) {}

    void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
      eprosima::fastdds::dds::SampleInfo info;
      while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || !callbacks.on_sample) continue;  // dispose / unregister notices
        const SampleMeta meta{static_cast<TimeNs>(info.source_timestamp.to_ns())};
        callbacks.on_sample(sample, meta);
      }
    }
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
      matched = status.current_count;
      if (callbacks.on_matched) callbacks.on_matched(status.current_count);
    }
    void on_requested_deadline_missed(eprosima::fastdds::dds::DataReader*,
                                      const eprosima::fastdds::dds::RequestedDeadlineMissedStatus& status) override {
      if (callbacks.on_deadline_missed) callbacks.on_deadline_missed(status.total_count);
    }
    void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::LivelinessChangedStatus& status) override {
      if (callbacks.on_liveliness_changed) {
        callbacks.on_liveliness_changed({status.alive_count, status.not_alive_count, status.alive_count_change,
                                         status.not_alive_count_change});
      }
    }

    ReaderCallbacks<Idl> callbacks;
    Idl sample;  // reused: the listener thread is the only user
    std::atomic<int> matched{0};
  };

  Reader(Participant& participant, const TopicSpec& spec, ReaderCallbacks<Idl> callbacks)
      : participant_(participant), spec_(spec), listener_(std::move(callbacks)) {}

  Participant& participant_;
  TopicSpec spec_;
  Listener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

// Wraps a callback on domain values: each sample goes through fromIdl(); a
// rejected one is counted by reason and logged (then handed to `on_rejected`,
// if given, e.g. to tell its sender), and never reaches `on_valid`.
// `context` (none: no premises) is read at each sample, so it may gain the
// premises later.
struct IgnoreRejection {
  template <typename Idl>
  void operator()(const Idl&, const Rejection&) const {}
};

template <typename Idl, typename OnValid, typename OnRejected = IgnoreRejection>
std::function<void(const Idl&, const SampleMeta&)> validated(std::string_view topic, RejectionCounters& counters,
                                                             const SharedValidationContext* context, OnValid on_valid,
                                                             OnRejected on_rejected = {}) {
  return [topic = std::string(topic), &counters, context, on_valid = std::move(on_valid),
          on_rejected = std::move(on_rejected)](const Idl& sample, const SampleMeta& meta) {
    const std::shared_ptr<const Premises> premises = context != nullptr ? context->premises() : nullptr;
    auto value = fromIdl(sample, ValidationContext{premises.get()});
    if (!value) {
      counters.count(value.error().reason);
      spdlog::warn("rejected a sample on {}: {}", topic, value.error().describe());
      on_rejected(sample, value.error());
      return;
    }
    on_valid(*value, meta);
  };
}

// The domain type that fromIdl() makes of an IDL type.
template <typename Idl>
using DomainOf = typename decltype(fromIdl(std::declval<const Idl&>(), ValidationContext{}))::value_type;

// A reader of `spec` whose valid samples are pushed into `inbox` (those for
// which `keep` holds), validated against `context`: what every process's
// main does with most topics. Rejections are counted in `counters`.
template <typename Idl, typename Message, typename Keep>
std::expected<std::unique_ptr<Reader<Idl>>, std::string> subscribe(Participant& participant, const TopicSpec& spec,
                                                                  Inbox<Message>& inbox, RejectionCounters& counters,
                                                                  const SharedValidationContext& context, Keep keep) {
  return Reader<Idl>::create(participant, spec,
                             {.on_sample = validated<Idl>(spec.name, counters, &context,
                                                          [&inbox, keep = std::move(keep)](const DomainOf<Idl>& m,
                                                                                           const SampleMeta&) {
                                                            if (keep(m)) inbox.push(m);
                                                          })});
}
template <typename Idl, typename Message>
std::expected<std::unique_ptr<Reader<Idl>>, std::string> subscribe(Participant& participant, const TopicSpec& spec,
                                                                  Inbox<Message>& inbox, RejectionCounters& counters,
                                                                  const SharedValidationContext& context) {
  return subscribe<Idl>(participant, spec, inbox, counters, context, [](const DomainOf<Idl>&) { return true; });
}

}  // namespace avp::dds
