// The topic table and the Fast DDS QoS made from it.
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "avp/dds/qos.hpp"
#include "avp/dds/topics.hpp"

namespace avp::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

TEST(Topics, NamesAreUniqueAndProfilesAsDesigned) {
  std::set<std::string_view> names;
  for (const TopicSpec& t : topics::kAll) EXPECT_TRUE(names.insert(t.name).second) << t.name;
  EXPECT_EQ(names.size(), std::size(topics::kAll));
  for (const TopicSpec* t : {&topics::kPremises, &topics::kPlaces, &topics::kAssignment, &topics::kCommand}) {
    EXPECT_EQ(t->qos.durability, Durability::kTransientLocal) << t->name;
    EXPECT_EQ(t->qos.depth, 1) << t->name;
  }
  EXPECT_GT(topics::kRequest.qos.depth, 1) << "requests need a deep history";
  EXPECT_GT(topics::kCarStatus.qos.deadline.count(), 0);
  EXPECT_GT(topics::kCarStatus.qos.liveliness_lease.count(), topics::kCarStatus.qos.deadline.count());
  EXPECT_EQ(topics::kSimGroundTruth.qos.partition, kGroundTruthPartition);
  for (const TopicSpec& t : topics::kAll) {
    if (t.name != topics::kSimGroundTruth.name) {
      EXPECT_TRUE(t.qos.partition.empty()) << t.name;
    }
  }
}

TEST(Qos, CarStatusGetsDeadlineAndFiniteLease) {
  const fdds::DataWriterQos w = writerQos(topics::kCarStatus.qos);
  const fdds::DataReaderQos r = readerQos(topics::kCarStatus.qos);
  EXPECT_EQ(w.reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(r.durability().kind, fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(w.deadline().period, eprosima::fastrtps::Duration_t(0, 500'000'000));
  EXPECT_EQ(r.deadline().period, eprosima::fastrtps::Duration_t(0, 500'000'000));
  EXPECT_EQ(w.liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS);
  EXPECT_EQ(w.liveliness().lease_duration, eprosima::fastrtps::Duration_t(2, 0));
  EXPECT_LT(w.liveliness().announcement_period, w.liveliness().lease_duration);
  EXPECT_EQ(w.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.history().depth, 1);
}

TEST(Qos, CommandIsTransientLocalWithoutDeadline) {
  const fdds::DataReaderQos r = readerQos(topics::kCommand.qos);
  EXPECT_EQ(r.durability().kind, fdds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(r.deadline().period, eprosima::fastrtps::c_TimeInfinite);
  EXPECT_EQ(r.liveliness().lease_duration, eprosima::fastrtps::c_TimeInfinite);
  // Enough instances for every place the protocol allows.
  EXPECT_GE(readerQos(topics::kPlaces.qos).resource_limits().max_instances, 4096);
}

TEST(Topics, ProtocolDocListsEveryTopicWithItsQos) {
  std::ifstream in(AVP_PROTOCOL_DOC);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string readme = ss.str();
  for (const TopicSpec& t : topics::kAll) {
    const auto row = readme.find(fmt::format("| `{}` |", t.name));
    ASSERT_NE(row, std::string::npos) << t.name << " is missing from docs/protocol.md's topic table";
    const std::string line = readme.substr(row, readme.find('\n', row) - row);
    const std::string qos = fmt::format(
        "{}, {}", t.qos.durability == Durability::kTransientLocal ? "TRANSIENT_LOCAL" : "VOLATILE", t.qos.depth);
    EXPECT_NE(line.find(qos), std::string::npos) << t.name << ": docs/protocol.md says " << line << ", the code " << qos;
  }
}

}  // namespace
}  // namespace avp::dds
