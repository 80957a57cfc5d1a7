#include "avp/dds/qos.hpp"

namespace avp::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

// Enough instances for every place of the largest map the IDL allows.
constexpr std::int32_t kMaxInstances = 4096;
const eprosima::fastrtps::Duration_t kHeartbeatPeriod(0, 100'000'000);

eprosima::fastrtps::Duration_t toDuration(std::chrono::nanoseconds ns) {
  if (ns.count() <= 0) return eprosima::fastrtps::c_TimeInfinite;
  const auto seconds = std::chrono::duration_cast<std::chrono::seconds>(ns);
  return {static_cast<std::int32_t>(seconds.count()), static_cast<std::uint32_t>((ns - seconds).count())};
}

template <typename Qos>
void apply(const TopicQos& spec, Qos& qos) {
  qos.reliability().kind = spec.reliability == Reliability::kReliable ? fdds::RELIABLE_RELIABILITY_QOS
                                                                      : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = spec.durability == Durability::kTransientLocal ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                                         : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = spec.depth;
  qos.resource_limits().max_instances = kMaxInstances;
  qos.resource_limits().max_samples_per_instance = spec.depth;
  qos.resource_limits().max_samples = 0;  // unlimited: bounded by instances x depth
  // Payloads as large as each sample, kept for reuse. Fast DDS's default
  // preallocates 100 payloads of the type's largest size per endpoint, and
  // the IDL's bounds make a Premises tens of megabytes at most: gigabytes of
  // zeroed memory per process, all of it resident where the allocator
  // touches what it zeroes (the ThreadSanitizer build, docs/testing.md).
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  qos.deadline().period = toDuration(spec.deadline);
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = toDuration(spec.liveliness_lease);
  if (spec.liveliness_lease.count() > 0) {
    // Assert well within the lease so one lost announcement is not a loss.
    qos.liveliness().announcement_period = toDuration(spec.liveliness_lease / 4);
  }
}

}  // namespace

fdds::DataWriterQos writerQos(const TopicQos& spec) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  apply(spec, qos);
  // A lost datagram is repaired after the reader's NACK, which waits for a
  // heartbeat: Fast DDS's default period of 3 s puts 3 s into the tail of a
  // burst (bench/parking_bench: assignment p99 2.9 s with 50 simultaneous
  // requests).
  qos.reliable_writer_qos().times.heartbeatPeriod = kHeartbeatPeriod;
  return qos;
}

fdds::DataReaderQos readerQos(const TopicQos& spec) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  apply(spec, qos);
  return qos;
}

}  // namespace avp::dds
