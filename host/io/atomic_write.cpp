#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "io/atomic_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

namespace {

std::string errnoText(int err) {
  return std::strerror(err);
}

}  // namespace

std::string temporaryPathFor(const std::string& final_path) {
  namespace fs = std::filesystem;
  const fs::path target(final_path);
  if (!target.has_filename()) {
    throw InputError("output path '" + final_path + "': does not name a file");
  }
  // The counter makes names unique inside this process, the pid across processes writing into the
  // same folder. The leading dot hides the file from casual listings while it is incomplete.
  static std::atomic<unsigned long> counter{0};
  const unsigned long n = ++counter;
  // The extension stays last because encoders (OpenCV's imwrite, for one) choose the format from
  // it.
  const std::string name = "." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) +
                           "-" + std::to_string(n) + target.extension().string();
  return (target.parent_path() / name).string();
}

void commitFile(const std::string& tmp, const std::string& final_path) {
  // rename(2) replaces the target atomically within one file system, which is why temporaries
  // live in the target's folder.
  if (std::rename(tmp.c_str(), final_path.c_str()) != 0) {
    const int err = errno;
    throw InputError("output file '" + final_path + "': cannot move temporary '" + tmp +
                     "' into place (" + errnoText(err) + ")");
  }
}

void writeTextAtomic(const std::string& path, const std::string& text) {
  detail::writeBytesAtomic(path, text.data(), text.size(), "text file");
}

namespace detail {

void writeViaTemporary(const std::string& final_path,
                       const std::function<void(const std::string& tmp)>& write) {
  const std::string tmp = temporaryPathFor(final_path);
  try {
    write(tmp);
    commitFile(tmp, final_path);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
}

void writeBytesToFile(const std::string& path, const void* data, std::size_t size,
                      const std::string& what, const std::string& final_path) {
  const auto fail = [&](const std::string& action, int err) {
    throw InputError(what + " '" + final_path + "': cannot " + action + " (" + errnoText(err) +
                     ")");
  };
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) fail("create file", errno);
  const char* p = static_cast<const char*>(data);
  std::size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      fail("write", err);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // Without fsync a crash shortly after the rename can leave the final name pointing at an empty
  // file on some file systems, which defeats the point of writing atomically.
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail("flush to disk", err);
  }
  if (::close(fd) != 0) fail("close file", errno);
}

void writeBytesAtomic(const std::string& final_path, const void* data, std::size_t size,
                      const std::string& what) {
  writeViaTemporary(final_path, [&](const std::string& tmp) {
    writeBytesToFile(tmp, data, size, what, final_path);
  });
}

}  // namespace detail

}  // namespace msstereo
