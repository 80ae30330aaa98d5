// GenICam pixel formats -> OpenCV images (BGR or gray, 8 or 16 bit).
#include <cstring>
#include <map>
#include <opencv2/imgproc.hpp>

#include "msstereo/acquisition.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

struct Layout {
  int cv_type;     ///< type of the raw buffer as an image
  int bits;        ///< significant bits per sample (8, 10, 12, 16)
  int bayer_code;  ///< cv::COLOR_Bayer*2BGR, or -1
  bool rgb;        ///< 3 channels in R, G, B order
};

// OpenCV names Bayer patterns by the second row's first two pixels, the PFNC by the first row's:
// PFNC BayerRG (R G / G B) is OpenCV's BayerBG.
int bayerCode(const std::string& pattern) {
  if (pattern == "RG") return cv::COLOR_BayerBG2BGR;
  if (pattern == "GR") return cv::COLOR_BayerGB2BGR;
  if (pattern == "GB") return cv::COLOR_BayerGR2BGR;
  return cv::COLOR_BayerRG2BGR;  // BG
}

std::optional<Layout> layoutOf(const std::string& f) {
  if (f == "Mono8") return Layout{CV_8UC1, 8, -1, false};
  if (f == "Mono10") return Layout{CV_16UC1, 10, -1, false};
  if (f == "Mono12") return Layout{CV_16UC1, 12, -1, false};
  if (f == "Mono16") return Layout{CV_16UC1, 16, -1, false};
  if (f == "RGB8" || f == "RGB8Packed") return Layout{CV_8UC3, 8, -1, true};
  if (f == "BGR8" || f == "BGR8Packed") return Layout{CV_8UC3, 8, -1, false};
  if (f.size() >= 8 && f.rfind("Bayer", 0) == 0) {
    const std::string pattern = f.substr(5, 2);
    if (pattern != "RG" && pattern != "GR" && pattern != "GB" && pattern != "BG")
      return std::nullopt;
    const std::string depth = f.substr(7);
    static const std::map<std::string, int> bits = {{"8", 8}, {"10", 10}, {"12", 12}, {"16", 16}};
    const auto it = bits.find(depth);
    if (it == bits.end()) return std::nullopt;
    return Layout{it->second == 8 ? CV_8UC1 : CV_16UC1, it->second, bayerCode(pattern), false};
  }
  return std::nullopt;
}

}  // namespace

cv::Mat convertPixels(const std::string& pixel_format, const void* data, std::size_t size,
                      int width, int height) {
  const auto layout = layoutOf(pixel_format);
  if (!layout)
    throw InputError("pixel format '" + pixel_format +
                     "' is not supported (Mono8/10/12/16, RGB8, BGR8, Bayer**8/10/12/16)");
  if (width <= 0 || height <= 0)
    throw InputError("image of " + std::to_string(width) + "x" + std::to_string(height) +
                     " pixels in pixel format " + pixel_format);
  const cv::Mat raw(height, width, layout->cv_type, const_cast<void*>(data));
  const std::size_t needed = raw.total() * raw.elemSize();
  if (!data || size < needed)
    throw InputError("image buffer of " + std::to_string(size) + " bytes is shorter than " +
                     std::to_string(needed) + " for " + std::to_string(width) + "x" +
                     std::to_string(height) + " " + pixel_format);
  cv::Mat image;
  if (layout->bits > 8 && layout->bits < 16)
    raw.convertTo(image, CV_16U, double(1 << (16 - layout->bits)));  // full 16-bit scale
  else
    image = raw.clone();  // the buffer goes back to the camera's stream
  if (layout->bayer_code >= 0) {
    cv::Mat bgr;
    cv::cvtColor(image, bgr, layout->bayer_code);
    return bgr;
  }
  if (layout->rgb) cv::cvtColor(image, image, cv::COLOR_RGB2BGR);
  return image;
}

}  // namespace msstereo
