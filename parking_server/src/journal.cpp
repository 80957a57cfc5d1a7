#include "avp/parking/journal.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <boost/crc.hpp>
#include <fcntl.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/statfs.h>
#include <unistd.h>

#include "avp/parking/durable_file.hpp"

namespace avp::parking {

namespace {

constexpr std::uint32_t kMaxFrame = 64u << 20;  // a frame larger than this is corruption, not data

std::uint32_t crc32(std::string_view data) {
  boost::crc_32_type crc;
  crc.process_bytes(data.data(), data.size());
  return crc.checksum();
}

void putU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint32_t getU32(const std::string& in, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

}  // namespace

std::string encodeFrame(const google::protobuf::Message& message) {
  const std::string payload = message.SerializeAsString();
  std::string frame;
  putU32(frame, static_cast<std::uint32_t>(payload.size()));
  putU32(frame, crc32(payload));
  return frame + payload;
}

std::string filesystemType(const std::filesystem::path& path) {
  struct statfs s {};
  if (::statfs(path.c_str(), &s) != 0) return "unknown";
  switch (static_cast<unsigned long>(s.f_type)) {
    case 0xEF53: return "ext4";
    case 0x01021994: return "tmpfs";
    case 0x9123683E: return "btrfs";
    case 0x58465342: return "xfs";
    case 0x794c7630: return "overlayfs";
    default: return fmt::format("0x{:x}", static_cast<unsigned long>(s.f_type));
  }
}

std::expected<std::unique_ptr<FileJournal>, std::string> FileJournal::open(const std::filesystem::path& dir,
                                                                           RestoredState* restored) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return std::unexpected(fmt::format("cannot create the state directory {}: {}", dir.string(), ec.message()));
  RestoredState state;
  const auto snapshot_path = dir / "snapshot.pb";
  if (std::filesystem::exists(snapshot_path)) {
    auto data = readAll(snapshot_path);
    if (!data) return std::unexpected(data.error());
    proto::Snapshot snapshot;
    if (data->size() < 8 || getU32(*data, 0) != data->size() - 8 || getU32(*data, 4) != crc32(data->substr(8)) ||
        !snapshot.ParseFromString(data->substr(8))) {
      return std::unexpected(fmt::format("the snapshot {} is corrupt; refusing to start rather than forget the car park "
                                         "(restore it from a backup, or move the state directory away to start empty)",
                                         snapshot_path.string()));
    }
    state.snapshot = std::move(snapshot);
  }
  const auto journal_path = dir / "journal.log";
  std::size_t good_size = 0;
  if (std::filesystem::exists(journal_path)) {
    auto data = readAll(journal_path);
    if (!data) return std::unexpected(data.error());
    const std::uint64_t after = state.snapshot ? state.snapshot->last_sequence() : 0;
    std::size_t at = 0;
    while (at < data->size()) {
      const std::size_t left = data->size() - at;
      const bool last_frame_torn = [&] {
        if (left < 8) return true;
        const std::uint32_t length = getU32(*data, at);
        return length <= kMaxFrame && length > left - 8;
      }();
      if (last_frame_torn) {
        spdlog::warn("{}: the last record ({} bytes at offset {}) is incomplete (power loss during a write?): dropped",
                     journal_path.string(), left, at);
        state.torn_tail_dropped = true;
        break;
      }
      const std::uint32_t length = getU32(*data, at);
      const std::string payload = data->substr(at + 8, length);
      proto::JournalEntry entry;
      const bool valid = length <= kMaxFrame && getU32(*data, at + 4) == crc32(payload) && entry.ParseFromString(payload);
      if (!valid) {
        if (at + 8 + length == data->size() && length <= kMaxFrame) {
          spdlog::warn("{}: the last record (offset {}) fails its checksum (torn write): dropped", journal_path.string(), at);
          state.torn_tail_dropped = true;
          break;
        }
        return std::unexpected(fmt::format(
            "the journal {} is corrupt at byte {} (bad record before the end); refusing to start rather than forget "
            "the car park (restore it from a backup, or move the state directory away to start empty)",
            journal_path.string(), at));
      }
      if (entry.sequence() > after) state.entries.push_back(std::move(entry));
      at += 8 + length;
      good_size = at;
    }
  }
  const int fd = ::open(journal_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return std::unexpected(fmt::format("cannot open {}: {}", journal_path.string(), std::strerror(errno)));
  if (state.torn_tail_dropped && ::ftruncate(fd, static_cast<off_t>(good_size)) != 0) {
    ::close(fd);
    return std::unexpected(fmt::format("cannot cut the torn record off {}: {}", journal_path.string(), std::strerror(errno)));
  }
  if (restored != nullptr) *restored = std::move(state);
  return std::unique_ptr<FileJournal>(new FileJournal(dir, fd));
}

FileJournal::~FileJournal() {
  sync();
  ::close(fd_);
}

void FileJournal::append(const proto::JournalEntry& entry) { buffer_ += encodeFrame(entry); }

void FileJournal::sync() {
  if (buffer_.empty()) return;
  const auto start = std::chrono::steady_clock::now();
  std::size_t written = 0;
  while (written < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + written, buffer_.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      // Without a durable journal the server must not answer: stop loudly.
      throw std::runtime_error(fmt::format("journal write failed: {}", std::strerror(errno)));
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd_) != 0) throw std::runtime_error(fmt::format("journal sync failed: {}", std::strerror(errno)));
  buffer_.clear();
  last_sync_ = std::chrono::steady_clock::now() - start;
  constexpr std::size_t kRing = 1024;
  if (recent_syncs_.size() < kRing) {
    recent_syncs_.push_back(last_sync_);
  } else {
    recent_syncs_[syncs_ % kRing] = last_sync_;
  }
  ++syncs_;
}

std::chrono::nanoseconds FileJournal::syncP99() const {
  if (recent_syncs_.empty()) return std::chrono::nanoseconds(0);
  std::vector<std::chrono::nanoseconds> sorted = recent_syncs_;
  const std::size_t k = (sorted.size() - 1) * 99 / 100;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  return sorted[k];
}

std::expected<void, std::string> FileJournal::writeSnapshot(const proto::Snapshot& snapshot) {
  sync();
  if (auto ok = writeDurably(dir_ / "snapshot.pb", encodeFrame(snapshot)); !ok) {
    return std::unexpected(fmt::format("cannot install the snapshot: {}", ok.error()));
  }
  // Everything in the journal is now in the snapshot.
  if (::ftruncate(fd_, 0) != 0 || ::fdatasync(fd_) != 0) {
    return std::unexpected(fmt::format("cannot empty the journal: {}", std::strerror(errno)));
  }
  return {};
}

}  // namespace avp::parking
