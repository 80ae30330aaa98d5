// One reader for every disparity format eval meets, so estimates and ground truths from
// Middlebury, KITTI, the Pandora packaging and our own outputs are scored by the same rules.
#include <cmath>
#include <limits>

#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

cv::Mat readDisparityMap(const std::string& path, const DisparityFileOptions& options,
                         const std::string& what) {
  const std::string name = what + " '" + path + "'";
  if (options.scale < 0) throw InputError(name + ": scale must be > 0");
  cv::Mat out;
  if (endsWith(lower(path), ".pfm")) {
    out = readPfm(path, what);
  } else {
    const cv::Mat img = readImageChecked(path, what);
    if (img.channels() != 1)
      throw InputError(name + ": must have one channel, has " + std::to_string(img.channels()));
    const float nan = std::numeric_limits<float>::quiet_NaN();
    if (img.depth() == CV_32F || img.depth() == CV_64F) {
      img.convertTo(out, CV_32F);
      // Both NaN and inf mean "unknown" in float files.
      out.forEach<float>([nan](float& v, const int*) {
        if (!std::isfinite(v)) v = nan;
      });
    } else if (img.depth() == CV_8U || img.depth() == CV_16U) {
      const double scale =
          options.scale > 0 ? options.scale : (img.depth() == CV_16U ? 256.0 : 1.0);
      img.convertTo(out, CV_32F, 1.0 / scale);
      out.setTo(nan, img == 0);
    } else {
      throw InputError(name + ": unsupported pixel type " + cv::typeToString(img.type()) +
                       " (expected 8/16-bit integer or 32-bit float)");
    }
  }
  if (options.zero_is_unknown) out.setTo(std::numeric_limits<float>::quiet_NaN(), out == 0);
  if (options.negate) out = -out;   // NaN stays NaN
  long negative = 0, positive = 0;  // NaN compares false: only known values count
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols; ++x) {
      const float v = out.at<float>(y, x);
      if (v < 0) ++negative;
      if (v > 0) ++positive;
    }
  if (negative > 0) {
    std::string hint = positive == 0 && !options.negate
                           ? " (all known values are negative: if the file stores -d, pass "
                             "--gt-negate / --disparity-negate)"
                           : "";
    throw InputError(name + ": " + std::to_string(negative) + " negative disparities" + hint);
  }
  return out;
}

}  // namespace msstereo
