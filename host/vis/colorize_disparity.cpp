#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "msstereo/types.hpp"
#include "msstereo/visualize.hpp"
#include "vis/annotation.hpp"

namespace msstereo {

namespace {

// One colour per 8-bit level, used for both the picture and the scale bar so the bar is an exact
// key to the picture.
cv::Mat turboLut() {
  cv::Mat ramp(1, 256, CV_8UC1);
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(0, i) = static_cast<uchar>(i);
  cv::Mat lut;
  cv::applyColorMap(ramp, lut, cv::COLORMAP_TURBO);
  return lut;
}

int levelOf(double value, double max_disparity) {
  const double t = std::clamp(value / max_disparity, 0.0, 1.0);
  return static_cast<int>(std::lround(t * 255.0));
}

std::string formatTick(double value, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

// Fewest decimals (at least `min_decimals`, at most 3 more) that print `value` without visible
// rounding.
std::string formatShortest(double value, int min_decimals) {
  for (int d = min_decimals; d < min_decimals + 3; ++d) {
    const std::string s = formatTick(value, d);
    if (std::abs(std::stod(s) - value) <= 1e-9 * std::abs(value)) return s;
  }
  return formatTick(value, min_decimals + 3);
}

int decimalsFor(double step) {
  return step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
}

struct TickLayout {
  double step = 0.0;  // 0 = no labels fit
  int decimals = 0;
  int margin = 0;  // bar inset on each side, so the end labels are not clipped
};

int textWidth(const std::string& s, double scale) {
  int baseline = 0;
  return cv::getTextSize(s, detail::kAnnotationFont, scale, detail::kAnnotationThickness, &baseline)
      .width;
}

// Finest "nice" step (1, 2, 5 x 10^k) whose labels do not overlap on a bar of this width.
TickLayout chooseTicks(int width, double max_disparity, double scale) {
  const int first_exp = static_cast<int>(std::floor(std::log10(max_disparity / 1000.0)));
  for (int e = first_exp; e <= first_exp + 5; ++e) {
    for (const double m : {1.0, 2.0, 5.0}) {
      const double step = m * std::pow(10.0, e);
      const int decimals = decimalsFor(step);
      int widest = 0;
      for (int i = 0; i * step <= max_disparity * (1 + 1e-9); ++i) {
        widest = std::max(widest, textWidth(formatTick(i * step, decimals), scale));
      }
      const int margin = widest / 2 + 2;
      const int bar_width = width - 2 * margin;
      if (bar_width < 2) continue;
      const double step_px = step / max_disparity * (bar_width - 1);
      if (step_px >= widest + 6) return {step, decimals, margin};
    }
  }
  return {};
}

}  // namespace

cv::Mat colorizeDisparity(const cv::Mat& disparity, double max_disparity) {
  if (disparity.empty() || disparity.type() != CV_32FC1) {
    throw InputError("colorizeDisparity: disparity must be a non-empty CV_32FC1 image");
  }
  if (!std::isfinite(max_disparity) || max_disparity <= 0.0) {
    throw InputError("colorizeDisparity: max_disparity must be a positive number, got " +
                     std::to_string(max_disparity));
  }
  const cv::Mat lut = turboLut();
  const auto colour = [&](int level) { return lut.at<cv::Vec3b>(0, level); };

  cv::Mat picture(disparity.size(), CV_8UC3);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    cv::Vec3b* out = picture.ptr<cv::Vec3b>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      out[x] = std::isfinite(d[x]) ? colour(levelOf(d[x], max_disparity)) : cv::Vec3b(0, 0, 0);
    }
  }

  const int width = disparity.cols;
  const double scale = detail::annotationFontScale(width);
  int baseline = 0;
  const cv::Size digit = cv::getTextSize("0123456789", detail::kAnnotationFont, scale,
                                         detail::kAnnotationThickness, &baseline);
  const int text_h = digit.height;
  const int pad = std::max(3, text_h / 3);
  const cv::Scalar ink(0, 0, 0);

  std::string title = "disparity [px], black = no estimate";
  if (textWidth(title, scale) > width - 4) title = "disparity [px]";
  if (textWidth(title, scale) > width - 4) title.clear();

  const int title_baseline = pad + text_h;
  const int bar_top = title.empty() ? pad : title_baseline + baseline + pad;
  const int bar_h = std::max(8, text_h);
  const int tick_len = 4;
  const TickLayout ticks = chooseTicks(width, max_disparity, scale);
  const int label_baseline = bar_top + bar_h + tick_len + 2 + text_h;
  const int strip_h = (ticks.step > 0 ? label_baseline + baseline : bar_top + bar_h) + pad;

  cv::Mat strip(strip_h, width, CV_8UC3, cv::Scalar(255, 255, 255));
  if (!title.empty()) {
    cv::putText(strip, title, {2, title_baseline}, detail::kAnnotationFont, scale, ink,
                detail::kAnnotationThickness, cv::LINE_AA);
  }
  const int x0 = ticks.margin;
  const int x1 = width - 1 - ticks.margin;
  for (int x = x0; x <= x1; ++x) {
    const double t = x1 > x0 ? static_cast<double>(x - x0) / (x1 - x0) : 0.0;
    const cv::Vec3b c = colour(levelOf(t * max_disparity, max_disparity));
    cv::line(strip, {x, bar_top}, {x, bar_top + bar_h - 1}, cv::Scalar(c[0], c[1], c[2]));
  }
  if (ticks.step > 0) {
    const auto columnOf = [&](double v) {
      return x0 + static_cast<int>(std::lround(v / max_disparity * (x1 - x0)));
    };
    const auto drawTick = [&](double v, const std::string& label) {
      const int x = columnOf(v);
      cv::line(strip, {x, bar_top + bar_h}, {x, bar_top + bar_h + tick_len - 1}, ink);
      const int w = textWidth(label, scale);
      cv::putText(strip, label, {x - w / 2, label_baseline}, detail::kAnnotationFont, scale, ink,
                  detail::kAnnotationThickness, cv::LINE_AA);
    };
    int last_right = 0;  // right edge of the last label drawn
    double last_value = 0.0;
    for (int i = 0; i * ticks.step <= max_disparity * (1 + 1e-9); ++i) {
      last_value = i * ticks.step;
      const std::string label = formatTick(last_value, ticks.decimals);
      drawTick(last_value, label);
      last_right = columnOf(last_value) + textWidth(label, scale) / 2;
    }
    // Labelling the end of the range as well tells the reader where the colours saturate, when
    // the steps do not land on it and there is room.
    const std::string end_text = formatShortest(max_disparity, ticks.decimals);
    if (max_disparity - last_value > 1e-9 * max_disparity &&
        columnOf(max_disparity) - textWidth(end_text, scale) / 2 > last_right + 6) {
      drawTick(max_disparity, end_text);
    }
  }

  cv::Mat result;
  cv::vconcat(picture, strip, result);
  return result;
}

}  // namespace msstereo
