#pragma once
/// Files that are either whole or absent: written beside their final name, synced to the disk and
/// renamed over it, so a run killed or a disk filled while writing leaves the earlier file.
#include <filesystem>
#include <string>
#include <system_error>

#include "core/error.hpp"

namespace sinter {

/// Forces a written file (or a folder's entries) to the disk; throws IoError if that fails (for a
/// folder a failed fsync is not an error: some file systems refuse it).
void sync_to_disk(const std::string& path, bool directory);

/// Writes `path` through `tmp`: write(tmp), sync it, rename it over path, sync the folder. On any
/// failure tmp is removed and path is left as it was (the earlier output survives).
template <class Write>
void replace_atomically(const std::string& path, const std::string& tmp, Write&& write) {
  namespace fs = std::filesystem;
  try {
    write();
    sync_to_disk(tmp, false);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    SINTER_VERIFY(!ec, IoError, "cannot rename " << tmp << " to " << path << ": " << ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  const fs::path dir = fs::path(path).parent_path();
  sync_to_disk(dir.empty() ? std::string(".") : dir.string(), true);  // the rename itself (best effort)
}

/// Throws IoError naming `what` when the file system holding `dir` has less than `bytes` free
/// (statvfs, space available to this user); a failed statvfs is not an error.
void require_free_space(const std::string& dir, double bytes, const std::string& what);

/// Writes text to path atomically (path.tmp, then rename).
void write_text_atomic(const std::string& path, const std::string& text);

}  // namespace sinter
