// enhanceImage of Algorithm 2. The paper says "contrast enhancement and filtering" without
// naming them; we use CLAHE (local contrast, so both bands get edges of similar strength
// despite different global exposure) and a small median filter (sensor noise would otherwise
// dominate the Laplace image).
#include <opencv2/imgproc.hpp>

#include "msstereo/preprocess.hpp"

namespace msstereo {

cv::Mat enhanceContrast(const cv::Mat& image8, const EnhanceConfig& config) {
  CV_Assert(image8.depth() == CV_8U && (image8.channels() == 1 || image8.channels() == 3));
  const int tiles = std::max(1, config.clahe_tiles);
  cv::Ptr<cv::CLAHE> clahe = cv::createCLAHE(config.clahe_clip, cv::Size(tiles, tiles));
  cv::Mat out;
  if (image8.channels() == 1) {
    clahe->apply(image8, out);
  } else {
    cv::Mat lab;
    cv::cvtColor(image8, lab, cv::COLOR_BGR2Lab);
    std::vector<cv::Mat> planes;
    cv::split(lab, planes);
    clahe->apply(planes[0], planes[0]);
    cv::merge(planes, lab);
    cv::cvtColor(lab, out, cv::COLOR_Lab2BGR);
  }
  return out;
}

cv::Mat medianFilter(const cv::Mat& image8, int ksize) {
  CV_Assert(image8.depth() == CV_8U && (image8.channels() == 1 || image8.channels() == 3));
  CV_Assert(ksize >= 0 && ksize <= 7 && (ksize <= 1 || ksize % 2 == 1));
  if (ksize <= 1) return image8;
  cv::Mat out;
  cv::medianBlur(image8, out, ksize);
  return out;
}

cv::Mat enhanceImage(const cv::Mat& image8, const EnhanceConfig& config) {
  const cv::Mat out = enhanceContrast(image8, config);
  return config.median_kernel > 1 ? medianFilter(out, config.median_kernel | 1) : out;
}

cv::Mat to8Bit(const cv::Mat& image) {
  cv::Mat out;
  if (image.depth() == CV_8U) {
    out = image;
  } else if (image.depth() == CV_16U) {
    image.convertTo(out, CV_8U, 255.0 / 65535.0);
  } else {
    throw std::invalid_argument("to8Bit: only 8- and 16-bit images are supported");
  }
  if (out.channels() == 4) cv::cvtColor(out, out, cv::COLOR_BGRA2BGR);
  return out;
}

cv::Mat toGray(const cv::Mat& image8) {
  if (image8.channels() == 1) return image8;
  cv::Mat gray;
  cv::cvtColor(image8, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

}  // namespace msstereo
