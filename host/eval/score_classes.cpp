// Vegetation classification scores against a label mask. A pixel the pipeline left unknown is a
// miss for its label (it lowers recall), never a free pass, for the same reason a missing
// disparity counts as bad.
#include <string>

#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

namespace {

// The colours renderClasses draws (host/vis/render_classes.cpp), BGR.
struct ClassColour {
  cv::Vec3b bgr;
  PixelClass value;
};
const ClassColour kColours[] = {{{0, 255, 0}, kClassVegetation},
                                {{0, 0, 255}, kClassNonVegetation},
                                {{235, 206, 135}, kClassSky},
                                {{0, 0, 0}, kClassUnknown}};

cv::Mat decodeRendered(const cv::Mat& bgr, const std::string& name) {
  cv::Mat classes(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
      bool found = false;
      for (const ClassColour& k : kColours)
        if (k.bgr == c) classes.at<std::uint8_t>(y, x) = k.value, found = true;
      if (!found)
        throw InputError(name + ": colour (" + std::to_string(c[2]) + ", " + std::to_string(c[1]) +
                         ", " + std::to_string(c[0]) + ") at pixel (" + std::to_string(x) + ", " +
                         std::to_string(y) + ") is not a class colour of classes.png");
    }
  return classes;
}

ClassScores::PerClass perClass(const cv::Mat& predicted, const cv::Mat& labels,
                               const cv::Mat& known, PixelClass c) {
  ClassScores::PerClass s;
  const cv::Mat t = (labels == c) & known, p = (predicted == c) & known;
  s.truth = cv::countNonZero(t);
  s.predicted = cv::countNonZero(p);
  s.both = cv::countNonZero(t & p);
  const long uni = s.truth + s.predicted - s.both;
  s.iou = uni > 0 ? 100.0 * s.both / uni : 0;
  s.precision = s.predicted > 0 ? 100.0 * s.both / s.predicted : 0;
  s.recall = s.truth > 0 ? 100.0 * s.both / s.truth : 0;
  return s;
}

}  // namespace

cv::Mat readClassMap(const std::string& path, const std::string& what, cv::Size expected_size) {
  const std::string name = what + " '" + path + "'";
  cv::Mat img = readImageChecked(path, what);
  if (img.depth() != CV_8U) throw InputError(name + ": must be an 8-bit image");
  if (!expected_size.empty()) {
    // classes.png carries its legend strip below the map: keep the top rows.
    if (img.cols != expected_size.width || img.rows < expected_size.height)
      throw InputError(name + ": size " + std::to_string(img.cols) + "x" +
                       std::to_string(img.rows) + " does not match " +
                       std::to_string(expected_size.width) + "x" +
                       std::to_string(expected_size.height));
    img = img.rowRange(0, expected_size.height).clone();
  }
  if (img.channels() == 3) return decodeRendered(img, name);
  if (img.channels() != 1) throw InputError(name + ": must have 1 or 3 channels");
  double lo = 0, hi = 0;
  cv::minMaxLoc(img, &lo, &hi);
  if (hi <= kClassSky) return img;
  if (cv::countNonZero((img != 0) & (img != 255)) == 0) {
    cv::Mat classes(img.size(), CV_8UC1, cv::Scalar(kClassNonVegetation));
    classes.setTo(kClassVegetation, img == 255);
    return classes;
  }
  throw InputError(name +
                   ": values must be PixelClass labels 0..3 or a 0/255 vegetation mask "
                   "(largest value " +
                   std::to_string(int(hi)) + ")");
}

ClassScores scoreClasses(const cv::Mat& predicted, const cv::Mat& labels) {
  if (predicted.type() != CV_8UC1 || labels.type() != CV_8UC1 || predicted.size() != labels.size())
    throw InputError("scoreClasses: predicted and label maps must be CV_8UC1 of the same size");
  ClassScores s;
  const cv::Mat known = labels != kClassUnknown;
  s.labelled = cv::countNonZero(known);
  s.classified = cv::countNonZero(known & (predicted != kClassUnknown));
  s.accuracy =
      s.labelled > 0 ? 100.0 * cv::countNonZero(known & (predicted == labels)) / s.labelled : 0;
  s.vegetation = perClass(predicted, labels, known, kClassVegetation);
  s.non_vegetation = perClass(predicted, labels, known, kClassNonVegetation);
  s.sky = perClass(predicted, labels, known, kClassSky);
  return s;
}

}  // namespace msstereo
