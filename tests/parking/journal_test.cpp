#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "avp/parking/group_commit.hpp"
#include "avp/parking/journal.hpp"

namespace avp::parking {
namespace {

std::filesystem::path freshDir(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / fmt::format("journal_{}", name);
  std::filesystem::remove_all(dir);
  return dir;
}

proto::JournalEntry placeEntry(std::uint64_t seq, const std::string& place) {
  proto::JournalEntry e;
  e.set_sequence(seq);
  e.mutable_place()->set_place_id(place);
  e.mutable_place()->set_state(1);
  e.mutable_place()->set_car_id(fmt::format("car-{}", seq));
  return e;
}

TEST(FileJournal, RestoresWhatWasSynced) {
  const auto dir = freshDir("restore");
  {
    auto j = FileJournal::open(dir, nullptr);
    ASSERT_TRUE(j.has_value()) << j.error();
    for (int i = 1; i <= 5; ++i) (*j)->append(placeEntry(i, fmt::format("P{}", i)));
    (*j)->sync();
    EXPECT_EQ((*j)->syncs(), 1u) << "five entries, one sync";
  }
  RestoredState restored;
  auto j = FileJournal::open(dir, &restored);
  ASSERT_TRUE(j.has_value());
  ASSERT_EQ(restored.entries.size(), 5u);
  EXPECT_EQ(restored.entries[4].place().place_id(), "P5");
  EXPECT_FALSE(restored.torn_tail_dropped);
}

TEST(FileJournal, DropsATornLastRecordAndKeepsTheRest) {
  const auto dir = freshDir("torn");
  {
    auto j = FileJournal::open(dir, nullptr);
    for (int i = 1; i <= 3; ++i) (*j)->append(placeEntry(i, "P"));
    (*j)->sync();
  }
  // Power loss during the fourth write: half of its frame reached the disk.
  const std::string frame = encodeFrame(placeEntry(4, "P"));
  {
    std::ofstream out(dir / "journal.log", std::ios::binary | std::ios::app);
    out.write(frame.data(), static_cast<std::streamsize>(frame.size() / 2));
  }
  RestoredState restored;
  auto j = FileJournal::open(dir, &restored);
  ASSERT_TRUE(j.has_value()) << j.error();
  EXPECT_TRUE(restored.torn_tail_dropped);
  EXPECT_EQ(restored.entries.size(), 3u);
  // The torn bytes are gone: new records follow the good ones.
  (*j)->append(placeEntry(4, "Q"));
  (*j)->sync();
  j->reset();
  RestoredState again;
  ASSERT_TRUE(FileJournal::open(dir, &again).has_value());
  EXPECT_FALSE(again.torn_tail_dropped);
  ASSERT_EQ(again.entries.size(), 4u);
  EXPECT_EQ(again.entries[3].place().place_id(), "Q");
}

TEST(FileJournal, CorruptionBeforeTheEndStopsTheStartWithAClearMessage) {
  const auto dir = freshDir("corrupt");
  {
    auto j = FileJournal::open(dir, nullptr);
    for (int i = 1; i <= 3; ++i) (*j)->append(placeEntry(i, "P"));
    (*j)->sync();
  }
  {
    std::fstream f(dir / "journal.log", std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(12);  // inside the first record's payload
    f.put('\x7f');
  }
  auto j = FileJournal::open(dir, nullptr);
  ASSERT_FALSE(j.has_value());
  EXPECT_NE(j.error().find("corrupt at byte 0"), std::string::npos) << j.error();
  EXPECT_NE(j.error().find("refusing to start"), std::string::npos);
}

TEST(FileJournal, SnapshotCompactsTheJournal) {
  const auto dir = freshDir("snapshot");
  {
    auto j = FileJournal::open(dir, nullptr);
    for (int i = 1; i <= 3; ++i) (*j)->append(placeEntry(i, "P"));
    proto::Snapshot s;
    s.set_last_sequence(3);
    s.add_place()->set_place_id("P");
    ASSERT_TRUE((*j)->writeSnapshot(s).has_value());
    (*j)->append(placeEntry(4, "R"));
    (*j)->sync();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "snapshot.pb.tmp"));
  RestoredState restored;
  ASSERT_TRUE(FileJournal::open(dir, &restored).has_value());
  ASSERT_TRUE(restored.snapshot.has_value());
  EXPECT_EQ(restored.snapshot->last_sequence(), 3u);
  ASSERT_EQ(restored.entries.size(), 1u);
  EXPECT_EQ(restored.entries[0].sequence(), 4u);
}

// A journal whose appends and syncs land in the same log as the publications.
class SpyJournal final : public Journal {
 public:
  explicit SpyJournal(std::vector<std::string>& log) : log_(log) {}
  void append(const proto::JournalEntry& e) override { log_.push_back(fmt::format("append {}", e.sequence())); }
  void sync() override { log_.push_back("sync"); }

 private:
  std::vector<std::string>& log_;
};

TEST(GroupCommit, PublishesOnlyAfterTheSyncThatMadeItDurable) {
  std::vector<std::string> log;
  SpyJournal journal(log);
  GroupCommit commit(journal, [&](const Effects& fx) { log.push_back(fmt::format("publish {}", fx.places.size())); });
  journal.append(placeEntry(1, "A"));
  commit.add(Effects{{}, {PlaceStatus{1, "A", PlaceState::kReserved, "car-1"}}, {}});
  journal.append(placeEntry(2, "B"));
  commit.add(Effects{{}, {PlaceStatus{1, "B", PlaceState::kReserved, "car-2"}}, {}});
  EXPECT_EQ(log.size(), 2u) << "nothing published before the commit";
  EXPECT_EQ(commit.commit(), 2u);
  EXPECT_EQ(log, (std::vector<std::string>{"append 1", "append 2", "sync", "publish 2"}));
}

}  // namespace
}  // namespace avp::parking
