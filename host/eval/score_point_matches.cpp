// Sparse scores for pairs that only come with hand-marked correspondences (DASC): the points are
// turned into a one-row estimate / ground-truth pair and scored by scoreDisparity, so the sparse
// and dense numbers follow exactly the same rules.
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

std::vector<PointMatch> readPointMatches(const std::string& path, bool first_is_reference) {
  requireRegularFile(path, "points file");  // a FIFO would block the read forever
  std::ifstream in(path);
  if (!in) throw InputError("points file '" + path + "': cannot be opened");
  std::vector<PointMatch> points;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    double x1, y1, x2, y2;
    std::string rest;
    if (!(fields >> x1)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank line
      throw InputError("points file '" + path + "' line " + std::to_string(number) +
                       ": expected 'x1 y1 x2 y2'");
    }
    if (!(fields >> y1 >> x2 >> y2) || (fields >> rest) || !std::isfinite(x1 + y1 + x2 + y2))
      throw InputError("points file '" + path + "' line " + std::to_string(number) +
                       ": expected four numbers 'x1 y1 x2 y2'");
    const cv::Point2d a(x1, y1), b(x2, y2);
    points.push_back(first_is_reference ? PointMatch{a, b} : PointMatch{b, a});
  }
  if (points.empty()) throw InputError("points file '" + path + "': no points");
  return points;
}

PointScores scorePointMatches(const cv::Mat& estimate, const std::vector<PointMatch>& points,
                              bool reference_is_left) {
  if (estimate.type() != CV_32FC1) throw InputError("scorePointMatches: estimate must be CV_32FC1");
  PointScores out;
  std::vector<float> est, gt;
  double dy = 0;
  for (const PointMatch& p : points) {
    const long x = std::lround(p.reference.x), y = std::lround(p.reference.y);
    if (x < 0 || y < 0 || x >= estimate.cols || y >= estimate.rows) {
      ++out.outside;
      continue;
    }
    est.push_back(estimate.at<float>(int(y), int(x)));
    gt.push_back(float(reference_is_left ? p.reference.x - p.other.x : p.other.x - p.reference.x));
    dy += std::fabs(p.reference.y - p.other.y);
  }
  if (!est.empty()) {
    out.scores = scoreDisparity(cv::Mat(1, int(est.size()), CV_32FC1, est.data()),
                                cv::Mat(1, int(gt.size()), CV_32FC1, gt.data()));
    out.mean_abs_dy = dy / double(est.size());
  }
  return out;
}

}  // namespace msstereo
