#pragma once

#include <chrono>
#include <expected>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "proto/journal.pb.h"

namespace avp::parking {

// Where state changes go before any answer about them leaves the server.
// append() buffers; sync() returns once everything appended is durable.
// Many changes share one sync (group commit).
class Journal {
 public:
  virtual ~Journal() = default;
  virtual void append(const proto::JournalEntry& entry) = 0;
  virtual void sync() = 0;
};

// What a state directory held at start.
struct RestoredState {
  std::optional<proto::Snapshot> snapshot;
  std::vector<proto::JournalEntry> entries;  // after the snapshot, in order
  bool torn_tail_dropped = false;            // a half-written last record was cut off
};

// The journal and snapshots in a state directory:
//   journal.log    frames [u32 length][u32 crc32][JournalEntry], little-endian
//   snapshot.pb    one frame holding a Snapshot, replaced by atomic rename
// sync() is fdatasync(); a snapshot is written to a temporary file, synced,
// renamed over the old one and the directory synced, and the journal is then
// emptied (entries up to the snapshot's sequence are in it).
class FileJournal final : public Journal {
 public:
  // Opens (creating the directory if needed) and reads what is there. A torn
  // last record is dropped with a warning; a corrupt one elsewhere is an error.
  static std::expected<std::unique_ptr<FileJournal>, std::string> open(const std::filesystem::path& dir,
                                                                       RestoredState* restored);
  ~FileJournal() override;

  void append(const proto::JournalEntry& entry) override;
  void sync() override;
  std::expected<void, std::string> writeSnapshot(const proto::Snapshot& snapshot);

  std::size_t syncs() const { return syncs_; }
  std::chrono::nanoseconds lastSyncDuration() const { return last_sync_; }
  // The 99th percentile of the last 1024 syncs' durations (write + fdatasync).
  std::chrono::nanoseconds syncP99() const;
  const std::filesystem::path& directory() const { return dir_; }

 private:
  FileJournal(std::filesystem::path dir, int fd) : dir_(std::move(dir)), fd_(fd) {}

  std::filesystem::path dir_;
  int fd_;
  std::string buffer_;
  std::size_t syncs_ = 0;
  std::chrono::nanoseconds last_sync_{0};
  std::vector<std::chrono::nanoseconds> recent_syncs_;  // ring of the last 1024
};

// Frames of the on-disk format, exposed for tests.
std::string encodeFrame(const google::protobuf::Message& message);

// The filesystem type of `path` (e.g. "ext4", "tmpfs"), for the benchmark.
std::string filesystemType(const std::filesystem::path& path);

}  // namespace avp::parking
