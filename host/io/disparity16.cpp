#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/png_codec.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

namespace {

const char* const kWhat = "disparity file";
constexpr double kScale = 256.0;  // KITTI devkit: d = value / 256

}  // namespace

void writeDisparity16(const std::string& path, const cv::Mat& disparity) {
  if (disparity.empty() || disparity.type() != CV_32FC1) {
    throw InputError(
        std::string(kWhat) + " '" + path + "': can only write a non-empty CV_32FC1 " +
        "disparity as 16-bit PNG, got " +
        (disparity.empty() ? std::string("an empty image") : cv::typeToString(disparity.type())));
  }
  cv::Mat encoded(disparity.size(), CV_16UC1);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* src = disparity.ptr<float>(y);
    std::uint16_t* dst = encoded.ptr<std::uint16_t>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      // std::round for every value that can be valid (v > 0), without its libm call per pixel:
      // a float times 256 has at most 24 significant bits, so adding 0.5 below 2^29 is exact.
      const double v = std::floor(static_cast<double>(src[x]) * kScale + 0.5);
      // Out-of-range values become "invalid" rather than saturating: a clipped disparity would
      // be read back as a wrong but plausible-looking depth.
      dst[x] = (std::isfinite(v) && v > 0.0 && v <= 65535.0) ? static_cast<std::uint16_t>(v) : 0;
    }
  }
  const std::vector<std::uint8_t> bytes = detail::encodePng(encoded, kWhat, path);
  detail::writeBytesAtomic(path, bytes.data(), bytes.size(), kWhat);
}

cv::Mat readDisparity16(const std::string& path) {
  const cv::Mat encoded = readImageChecked(path, kWhat);
  if (encoded.type() != CV_16UC1) {
    throw InputError(std::string(kWhat) + " '" + path +
                     "': not a KITTI disparity (expected a 16-bit single-channel image, found " +
                     std::to_string(8 * encoded.elemSize1()) + "-bit with " +
                     std::to_string(encoded.channels()) + " channel(s))");
  }
  cv::Mat out(encoded.size(), CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < encoded.rows; ++y) {
    const std::uint16_t* src = encoded.ptr<std::uint16_t>(y);
    float* dst = out.ptr<float>(y);
    for (int x = 0; x < encoded.cols; ++x) {
      dst[x] = src[x] == 0 ? nan : static_cast<float>(src[x] / kScale);
    }
  }
  return out;
}

}  // namespace msstereo
