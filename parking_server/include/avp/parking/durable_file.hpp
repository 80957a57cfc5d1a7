#pragma once

#include <expected>
#include <filesystem>
#include <string>

namespace avp::parking {

// A whole file's bytes.
std::expected<std::string, std::string> readAll(const std::filesystem::path& path);

// Replaces `path` with `bytes` so that a crash leaves the old file or the new
// one, never a mix: written to path.tmp, synced, renamed over, the directory
// synced.
std::expected<void, std::string> writeDurably(const std::filesystem::path& path, const std::string& bytes);

void syncDirectory(const std::filesystem::path& dir);

}  // namespace avp::parking
