#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "msstereo/types.hpp"
#include "msstereo/visualize.hpp"
#include "vis/annotation.hpp"

namespace msstereo {

namespace {

struct ClassStyle {
  PixelClass value;
  cv::Vec3b bgr;
  const char* label;
};

// Legend order: the classes a reader looks for first come first.
const ClassStyle kStyles[] = {
    {kClassVegetation, {0, 255, 0}, "vegetation"},
    {kClassNonVegetation, {0, 0, 255}, "non-vegetation"},
    {kClassSky, {235, 206, 135}, "sky"},
    {kClassUnknown, {0, 0, 0}, "unknown"},
};

cv::Vec3b colourOf(uchar value, int x, int y) {
  for (const ClassStyle& s : kStyles) {
    if (s.value == value) return s.bgr;
  }
  throw InputError("renderClasses: value " + std::to_string(value) + " at pixel (" +
                   std::to_string(x) + ", " + std::to_string(y) + ") is not a PixelClass (0 to 3)");
}

// Lays the entries out left to right and wraps when the image is too narrow, so the legend never
// needs more width than the class map has.
cv::Mat legendStrip(int width) {
  const double scale = detail::annotationFontScale(width);
  int baseline = 0;
  const int text_h =
      cv::getTextSize("Xg", detail::kAnnotationFont, scale, detail::kAnnotationThickness, &baseline)
          .height;
  const int pad = std::max(3, text_h / 3);
  const int swatch = text_h + baseline;
  const int line_h = swatch + pad;
  const int gap = 2 * pad;

  struct Placed {
    const ClassStyle* style;
    cv::Point origin;  // top-left of the swatch
  };
  std::vector<Placed> placed;
  int x = pad;
  int line = 0;
  for (const ClassStyle& s : kStyles) {
    const int label_w = cv::getTextSize(s.label, detail::kAnnotationFont, scale,
                                        detail::kAnnotationThickness, &baseline)
                            .width;
    const int entry_w = swatch + pad + label_w;
    if (x > pad && x + entry_w > width - pad) {
      x = pad;
      ++line;
    }
    placed.push_back({&s, {x, pad + line * line_h}});
    x += entry_w + gap;
  }
  const int height = pad + (line + 1) * line_h;
  cv::Mat strip(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (const Placed& p : placed) {
    const cv::Rect box(p.origin, cv::Size(swatch, swatch));
    const cv::Vec3b c = p.style->bgr;
    cv::rectangle(strip, box, cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    // The outline keeps the black "unknown" and pale "sky" swatches visible on white.
    cv::rectangle(strip, box, cv::Scalar(96, 96, 96), 1);
    cv::putText(strip, p.style->label, {p.origin.x + swatch + pad, p.origin.y + text_h},
                detail::kAnnotationFont, scale, cv::Scalar(0, 0, 0), detail::kAnnotationThickness,
                cv::LINE_AA);
  }
  return strip;
}

}  // namespace

cv::Mat renderClasses(const cv::Mat& classes) {
  if (classes.empty() || classes.type() != CV_8UC1) {
    throw InputError("renderClasses: class map must be a non-empty CV_8UC1 image");
  }
  cv::Mat picture(classes.size(), CV_8UC3);
  for (int y = 0; y < classes.rows; ++y) {
    const uchar* c = classes.ptr<uchar>(y);
    cv::Vec3b* out = picture.ptr<cv::Vec3b>(y);
    for (int x = 0; x < classes.cols; ++x) out[x] = colourOf(c[x], x, y);
  }
  cv::Mat result;
  cv::vconcat(picture, legendStrip(classes.cols), result);
  return result;
}

}  // namespace msstereo
