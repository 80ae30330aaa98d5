// Target specs, globbing and target detection for `msstereo calibrate`.
#include <glob.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "calib/calibrate.hpp"
#include "msstereo/io.hpp"

namespace msstereo::calib {
namespace {

std::string sizeText(cv::Size s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}

// Natural order: digit runs compare by value, so image_2 sorts before image_10 and the report
// lists the pairs in capture order.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      const std::string da = a.substr(i, ie - i), db = b.substr(j, je - j);
      const std::string na = da.substr(std::min(da.find_first_not_of('0'), da.size()));
      const std::string nb = db.substr(std::min(db.find_first_not_of('0'), db.size()));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = ie, j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

// A blob detector for dark circles whose size limits follow the image: OpenCV's defaults
// (25..5000 px area) miss the circles of a target that fills a large image and accept specks in
// a small one.
// More blob candidates than this per target point: not a view of the target worth searching.
constexpr std::size_t kMaxCandidatesPerPoint = 8;

cv::Ptr<cv::SimpleBlobDetector> blobDetectorFor(cv::Size size) {
  const double area = static_cast<double>(size.area());
  cv::SimpleBlobDetector::Params p;
  p.minThreshold = 10;
  p.maxThreshold = 230;
  p.thresholdStep = 10;
  p.filterByColor = true;
  p.blobColor = 0;
  p.filterByArea = true;
  // A circle of ~5 px diameter in a 1 MP image is the smallest one worth trusting; a circle
  // covering 2 % of the image means a target far too close to hold a whole grid.
  p.minArea = static_cast<float>(std::max(12.0, area * 1.5e-5));
  p.maxArea = static_cast<float>(area * 0.02);
  p.minDistBetweenBlobs = static_cast<float>(std::max(3.0, std::sqrt(area) * 0.004));
  // Perspective turns circles into ellipses; these limits still reject elongated blobs (text,
  // edges of the board).
  p.filterByCircularity = false;
  p.filterByInertia = true;
  p.minInertiaRatio = 0.2f;
  p.filterByConvexity = true;
  p.minConvexity = 0.85f;
  return cv::SimpleBlobDetector::create(p);
}

// Hands already detected blobs to findCirclesGrid (OpenCV 4.6 takes blobs only from a detector).
class KnownBlobs : public cv::Feature2D {
 public:
  explicit KnownBlobs(std::vector<cv::KeyPoint> blobs) : blobs_(std::move(blobs)) {}
  void detect(cv::InputArray, std::vector<cv::KeyPoint>& keypoints, cv::InputArray) override {
    keypoints = blobs_;
  }

 private:
  std::vector<cv::KeyPoint> blobs_;
};

bool findOnce(const cv::Mat& gray, const TargetSpec& spec, std::vector<cv::Point2f>& points) {
  points.clear();
  if (spec.kind == TargetKind::kChessboard) {
    return cv::findChessboardCornersSB(gray, spec.grid, points,
                                       cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_ACCURACY);
  }
  // Blobs are found once and handed to findCirclesGrid as points: an image without the target
  // fails here at once, and a cluttered one (foliage in NIR) is kept from the grid search, whose
  // cost grows steeply with the number of candidates (a minute on a noise image).
  std::vector<cv::KeyPoint> blobs;
  blobDetectorFor(gray.size())->detect(gray, blobs);
  const std::size_t needed = static_cast<std::size_t>(spec.grid.area());
  if (blobs.size() < needed || blobs.size() > kMaxCandidatesPerPoint * needed) return false;
  const cv::Ptr<cv::Feature2D> found = cv::makePtr<KnownBlobs>(std::move(blobs));
  if (cv::findCirclesGrid(gray, spec.grid, points, cv::CALIB_CB_ASYMMETRIC_GRID, found)) {
    return true;
  }
  // The clustering variant copes better with strong perspective and lens distortion, at the cost
  // of more false groupings in clutter, hence second.
  return cv::findCirclesGrid(gray, spec.grid, points,
                             cv::CALIB_CB_ASYMMETRIC_GRID | cv::CALIB_CB_CLUSTERING, found);
}

}  // namespace

std::string TargetSpec::text() const {
  std::ostringstream s;
  s << (kind == TargetKind::kChessboard ? "chessboard" : "acircles") << ":" << grid.width << "x"
    << grid.height << ":" << spacing_m;
  return s.str();
}

void validateTargetSpec(const TargetSpec& spec, const std::string& what) {
  if (spec.grid.width < 2 || spec.grid.height < 2 || spec.grid.width > 200 ||
      spec.grid.height > 200) {
    throw InputError(what + ": grid " + sizeText(spec.grid) +
                     " is not a usable target size (2..200 points per side)");
  }
  if (spec.kind == TargetKind::kAsymmetricCircles && spec.grid.height < 3) {
    throw InputError(what + ": an asymmetric circle grid needs at least 3 rows");
  }
  if (!(spec.spacing_m > 0) || !std::isfinite(spec.spacing_m) || spec.spacing_m > 10) {
    throw InputError(what + ": spacing must be a positive length in metres (at most 10)");
  }
}

TargetSpec parseTargetSpec(const std::string& text, const std::string& what) {
  const std::string where = what + " '" + text + "'";
  const std::size_t c1 = text.find(':');
  const std::size_t c2 = c1 == std::string::npos ? c1 : text.find(':', c1 + 1);
  if (c2 == std::string::npos || text.find(':', c2 + 1) != std::string::npos) {
    throw InputError(where + ": expected KIND:COLSxROWS:SPACING, e.g. acircles:4x11:0.02");
  }
  TargetSpec spec;
  const std::string kind = text.substr(0, c1);
  if (kind == "acircles") {
    spec.kind = TargetKind::kAsymmetricCircles;
  } else if (kind == "chessboard") {
    spec.kind = TargetKind::kChessboard;
  } else {
    throw InputError(where + ": kind must be 'acircles' or 'chessboard', got '" + kind + "'");
  }
  const std::string grid = text.substr(c1 + 1, c2 - c1 - 1);
  const std::size_t x = grid.find('x');
  char* end = nullptr;
  const std::string cols = x == std::string::npos ? "" : grid.substr(0, x);
  const std::string rows = x == std::string::npos ? "" : grid.substr(x + 1);
  const long c = std::strtol(cols.c_str(), &end, 10);
  const bool cols_ok = !cols.empty() && *end == '\0';
  const long r = std::strtol(rows.c_str(), &end, 10);
  const bool rows_ok = !rows.empty() && *end == '\0';
  if (!cols_ok || !rows_ok || c < 2 || r < 2 || c > 200 || r > 200) {
    throw InputError(where + ": grid '" + grid +
                     "' must be COLSxROWS with 2..200 points per side, e.g. 4x11");
  }
  spec.grid = cv::Size(static_cast<int>(std::clamp(c, 0L, 100000L)),
                       static_cast<int>(std::clamp(r, 0L, 100000L)));
  const std::string spacing = text.substr(c2 + 1);
  spec.spacing_m = std::strtod(spacing.c_str(), &end);
  if (spacing.empty() || *end != '\0') {
    throw InputError(where + ": spacing '" + spacing + "' is not a number (metres)");
  }
  validateTargetSpec(spec, where);
  return spec;
}

std::vector<cv::Point3f> targetObjectPoints(const TargetSpec& spec) {
  std::vector<cv::Point3f> pts;
  const float s = static_cast<float>(spec.spacing_m);
  for (int i = 0; i < spec.grid.height; ++i) {
    for (int j = 0; j < spec.grid.width; ++j) {
      const float x = spec.kind == TargetKind::kChessboard ? j * s : (2 * j + i % 2) * s;
      pts.emplace_back(x, i * s, 0.0f);
    }
  }
  return pts;
}

cv::Mat toGray8(const cv::Mat& image) {
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  } else {
    gray = image;
  }
  if (gray.depth() != CV_8U) {
    // Stretch to the used range: 16-bit NIR cameras rarely fill 16 bits, and a plain /256 would
    // leave a dark, low-contrast target.
    double lo = 0, hi = 0;
    cv::minMaxLoc(gray, &lo, &hi);
    cv::Mat out;
    gray.convertTo(out, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0,
                   hi > lo ? -lo * 255.0 / (hi - lo) : 0);
    return out;
  }
  return gray;
}

Detection detectTarget(const cv::Mat& gray, const TargetSpec& spec) {
  Detection d;
  cv::Mat clahe;
  cv::createCLAHE(3.0, cv::Size(8, 8))->apply(gray, clahe);
  cv::Mat inverted, clahe_inverted;
  cv::bitwise_not(gray, inverted);
  cv::bitwise_not(clahe, clahe_inverted);
  const std::vector<std::pair<const char*, const cv::Mat*>> attempts = {
      {"plain", &gray},
      {"clahe", &clahe},
      {"inverted", &inverted},
      {"clahe+inverted", &clahe_inverted}};
  for (const auto& [name, img] : attempts) {
    if (findOnce(*img, spec, d.points)) {
      d.found = true;
      d.method = name;
      return d;
    }
  }
  d.points.clear();
  return d;
}

std::vector<std::string> expandGlob(const std::string& pattern, const std::string& option) {
  glob_t g{};
  const int rc = ::glob(pattern.c_str(), GLOB_ERR, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i) files.emplace_back(g.gl_pathv[i]);
  }
  ::globfree(&g);
  if (rc != 0 && rc != GLOB_NOMATCH) {
    throw InputError(option + " '" + pattern + "': cannot read the folder it names");
  }
  if (files.empty()) throw InputError(option + " '" + pattern + "' matches no file");
  std::sort(files.begin(), files.end(), naturalLess);
  return files;
}

DetectionSet detectPairs(const std::vector<std::string>& left_files,
                         const std::vector<std::string>& right_files,
                         const std::vector<TargetSpec>& targets) {
  if (left_files.size() != right_files.size()) {
    throw InputError("--left matches " + std::to_string(left_files.size()) + " files but --right " +
                     std::to_string(right_files.size()) +
                     "; the i-th left image is paired with "
                     "the i-th right image, so the counts must be equal");
  }
  DetectionSet set;
  std::string first_file;
  auto read = [&](const std::string& file, const char* which) {
    const cv::Mat img = readImageChecked(file, std::string(which) + " image");
    if (set.image_size.empty()) {
      set.image_size = img.size();
      first_file = file;
    } else if (img.size() != set.image_size) {
      throw InputError(std::string(which) + " image '" + file + "' is " + sizeText(img.size()) +
                       " but '" + first_file + "' is " + sizeText(set.image_size) +
                       "; all calibration images must have one size");
    }
    return toGray8(img);
  };
  for (std::size_t i = 0; i < left_files.size(); ++i) {
    const cv::Mat l = read(left_files[i], "left");
    const cv::Mat r = read(right_files[i], "right");
    bool used = false;
    std::string reason;
    for (std::size_t t = 0; t < targets.size() && !used; ++t) {
      const Detection dl = detectTarget(l, targets[t]);
      const Detection dr = dl.found ? detectTarget(r, targets[t]) : Detection{};
      if (dl.found && dr.found) {
        set.pairs.push_back({left_files[i], right_files[i], static_cast<int>(t), dl.points,
                             dr.points, dl.method, dr.method});
        used = true;
      } else if (t == 0 || reason.empty()) {
        reason =
            dl.found ? "target not found in the right image" : "target not found in the left image";
      }
    }
    if (!used) {
      if (targets.size() > 1) reason = "no target found in both images";
      set.rejected.push_back({left_files[i], right_files[i], reason});
    }
  }
  return set;
}

}  // namespace msstereo::calib
