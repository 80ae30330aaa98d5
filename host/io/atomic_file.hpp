// Internal helpers shared by the atomic writers of host/io and host/cloud (not public API).
#pragma once

#include <cstddef>
#include <functional>
#include <string>

namespace msstereo::detail {

/// Calls `write(tmp)` with a fresh temporary path from temporaryPathFor(final_path), then commits
/// it onto `final_path`. If `write` throws or commitFile fails, the temporary file is removed and
/// the exception propagates, so neither a partial final file nor a stray temporary remains.
void writeViaTemporary(const std::string& final_path,
                       const std::function<void(const std::string& tmp)>& write);

/// Writes `size` bytes to `path` (created or truncated) and flushes them to disk; throws
/// InputError naming `what` and `final_path` on any failure.
void writeBytesToFile(const std::string& path, const void* data, std::size_t size,
                      const std::string& what, const std::string& final_path);

/// writeViaTemporary + writeBytesToFile: the bytes appear under `final_path` all at once or not at
/// all.
void writeBytesAtomic(const std::string& final_path, const void* data, std::size_t size,
                      const std::string& what);

}  // namespace msstereo::detail
