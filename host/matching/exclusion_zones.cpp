// Exclusion zones of the paper: the gray card at the top, the border where descriptors would
// sample outside the image, and the band of the reference view that the other camera does not
// see at every disparity.
#include "msstereo/matching.hpp"

namespace msstereo {

cv::Mat exclusionMask(cv::Size size, int gray_card_rows, int border, int no_overlap_columns,
                      bool rgb_is_left) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  const int w = size.width, h = size.height;
  auto band = [&](int x0, int y0, int x1, int y1) {
    x0 = std::max(0, x0), y0 = std::max(0, y0), x1 = std::min(w, x1), y1 = std::min(h, y1);
    if (x1 > x0 && y1 > y0) mask(cv::Rect(x0, y0, x1 - x0, y1 - y0)).setTo(255);
  };
  band(0, 0, w, gray_card_rows);
  band(0, 0, w, border);
  band(0, h - border, w, h);
  band(0, 0, border, h);
  band(w - border, 0, w, h);
  // The NIR camera sits right of a left RGB camera: RGB pixels near the left edge have their
  // match outside the NIR image for large disparities.
  if (rgb_is_left)
    band(0, 0, no_overlap_columns, h);
  else
    band(w - no_overlap_columns, 0, w, h);
  return mask;
}

}  // namespace msstereo
