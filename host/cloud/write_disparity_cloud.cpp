// Clouds written straight from the disparity into binary PCD / PLY: one counting pass for the
// header (the pixels only, no reprojection), then the points go through a fixed 1 MiB buffer, so no
// PCL cloud (32 bytes and a possible reallocation per point) is built. Points and their order are
// makeClassifiedCloud's / makeRgbCloud's (the same forEachPoint), so PCL reads back the same cloud.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cloud/reproject.hpp"
#include "io/atomic_file.hpp"
#include "msstereo/cloud.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

// Appends bytes to a file through a buffer; every failure is an InputError naming final_path.
class ChunkWriter {
 public:
  ChunkWriter(const std::string& path, std::string what, std::string final_path)
      : what_(std::move(what)), final_(std::move(final_path)) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) fail("create file", errno);
    buffer_.resize(kChunk);
  }
  ~ChunkWriter() {
    if (fd_ >= 0) ::close(fd_);
  }
  ChunkWriter(const ChunkWriter&) = delete;
  ChunkWriter& operator=(const ChunkWriter&) = delete;

  void append(const void* data, std::size_t n) {
    if (used_ + n > kChunk) flush();
    if (n > kChunk) return write(data, n);
    std::memcpy(buffer_.data() + used_, data, n);
    used_ += n;
  }
  /// One point's record of kBytes, copied into the buffer in one piece (a copy per field with its
  /// own room check was a third of a cloud's user time).
  template <std::size_t kBytes>
  void appendRecord(const std::uint8_t (&record)[kBytes]) {
    static_assert(kBytes <= kChunk);
    if (used_ + kBytes > kChunk) flush();
    std::memcpy(buffer_.data() + used_, record, kBytes);
    used_ += kBytes;
  }
  // Flushes to disk as the other atomic writers do (io/atomic_write.cpp says why) and closes.
  void finish() {
    flush();
    if (::fsync(fd_) != 0) fail("flush to disk", errno);
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("close file", errno);
  }

 private:
  static constexpr std::size_t kChunk = 1 << 20;
  void flush() {
    write(buffer_.data(), used_);
    used_ = 0;
  }
  void write(const void* data, std::size_t size) {
    const char* p = static_cast<const char*>(data);
    std::size_t left = size;
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        fail("write", errno);
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
  }
  [[noreturn]] void fail(const std::string& action, int err) const {
    throw InputError(what_ + " '" + final_ + "': cannot " + action + " (" + std::strerror(err) +
                     ")");
  }
  std::string what_, final_;
  int fd_ = -1;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
};

void checkCloud(const char* fn, const DisparityCloud& c) {
  detail::checkCloudInputs(fn, c.disparity, c.sky, c.geometry);
  if ((c.colour.type() != CV_8UC1 && c.colour.type() != CV_8UC3) ||
      c.colour.size() != c.disparity.size())
    throw InputError(std::string(fn) +
                     ": colour must be a CV_8UC1 class map or a CV_8UC3 BGR image of the "
                     "disparity's size " +
                     detail::sizeText(c.disparity) + ", got " + detail::sizeText(c.colour));
  if (!c.confidence.empty() &&
      (c.confidence.type() != CV_32FC1 || c.confidence.size() != c.disparity.size()))
    throw InputError(std::string(fn) +
                     ": confidence must be empty or CV_32FC1 of the disparity's size " +
                     detail::sizeText(c.disparity) + ", got " + detail::sizeText(c.confidence));
}

// The number of points of the cloud (checking every class value on the way).
std::size_t pointCount(const DisparityCloud& c, const char* fn) {
  if (c.colour.type() == CV_8UC1)
    return detail::countPoints(c.disparity, c.sky, [&](int u, int v) {
      return detail::classColour(c.colour, u, v, fn).has_value();
    });
  return detail::countPoints(c.disparity, c.sky, [](int, int) { return true; });
}

// Calls emit(point fields) for every point of the cloud, in makeXCloud's order.
template <typename EmitFn>
void eachPoint(const DisparityCloud& c, const char* fn, EmitFn emit) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Asked once: cv::Mat::empty() is a call into OpenCV, which per point was a tenth of the time.
  const bool has_confidence = !c.confidence.empty();
  auto confidence = [&](int u, int v) {
    return has_confidence ? c.confidence.ptr<float>(v)[u] : nan;
  };
  auto forward = [&](int u, int v, float x, float y, float z, const detail::Rgb& rgb) {
    emit(x, y, z, rgb, confidence(u, v));
  };
  if (c.colour.type() == CV_8UC1) {
    detail::forEachPoint(
        c.disparity, c.sky, c.geometry,
        [&](int u, int v) { return detail::classColour(c.colour, u, v, fn); }, forward);
  } else {
    detail::forEachPoint(
        c.disparity, c.sky, c.geometry,
        [&](int u, int v) -> std::optional<detail::Rgb> {
          const uchar* bgr = c.colour.ptr<uchar>(v) + 3 * u;
          return detail::Rgb{bgr[2], bgr[1], bgr[0]};
        },
        forward);
  }
}

// Counts first (which also checks every class value) so a bad input fails before any file
// exists, then writes header and points via a temporary.
template <typename HeaderFn, typename PointFn>
void writeCloudFile(const std::string& path, const DisparityCloud& c, const char* fn,
                    const char* what, HeaderFn header, PointFn point) {
  checkCloud(fn, c);
  const std::size_t count = pointCount(c, fn);
  detail::writeViaTemporary(path, [&](const std::string& tmp) {
    ChunkWriter out(tmp, what, path);
    const std::string h = header(count);
    out.append(h.data(), h.size());
    eachPoint(c, fn, [&](float x, float y, float z, const detail::Rgb& rgb, float conf) {
      point(out, x, y, z, rgb, conf);
    });
    out.finish();
  });
}

}  // namespace

void writeCloudPcd(const std::string& path, const DisparityCloud& cloud) {
  writeCloudFile(
      path, cloud, "writeCloudPcd", "PCD file",
      [](std::size_t n) {
        const std::string count = std::to_string(n);
        return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
               "FIELDS x y z rgb confidence\nSIZE 4 4 4 4 4\nTYPE F F F U F\nCOUNT 1 1 1 1 1\n"
               "WIDTH " +
               count + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + count + "\nDATA binary\n";
      },
      [](ChunkWriter& out, float x, float y, float z, const detail::Rgb& c, float conf) {
        // x y z, PCL's packed rgb (a little-endian uint32 0x00RRGGBB, i.e. bytes b, g, r, 0),
        // confidence.
        std::uint8_t record[20];
        const float xyz[3] = {x, y, z};
        std::memcpy(record, xyz, sizeof xyz);
        record[12] = c.b, record[13] = c.g, record[14] = c.r, record[15] = 0;
        std::memcpy(record + 16, &conf, sizeof conf);
        out.appendRecord(record);
      });
}

void writeCloudPly(const std::string& path, const DisparityCloud& cloud) {
  writeCloudFile(
      path, cloud, "writeCloudPly", "PLY file",
      [](std::size_t n) {
        // red, green, blue in this order: PCL's reader assembles the colour when it reads blue.
        return "ply\nformat binary_little_endian 1.0\ncomment msstereo\nelement vertex " +
               std::to_string(n) +
               "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
               "property uchar green\nproperty uchar blue\nproperty float confidence\n"
               "end_header\n";
      },
      [](ChunkWriter& out, float x, float y, float z, const detail::Rgb& c, float conf) {
        std::uint8_t record[19];
        const float xyz[3] = {x, y, z};
        std::memcpy(record, xyz, sizeof xyz);
        record[12] = c.r, record[13] = c.g, record[14] = c.b;
        std::memcpy(record + 15, &conf, sizeof conf);
        out.appendRecord(record);
      });
}

}  // namespace msstereo
