// Parity of the compute backends with the CPU reference stages, in the style of libSGM's tests:
// every output element of every kernel must equal the reference (all outputs are integers, so
// there is no tolerance), on random images of odd sizes (widths that are not a multiple of any
// work-group size, 1x1, a single row of three), on real pairs from ../shared/data, for max
// disparities 1, 64, 100 and 256 and both RGB sides. Then the whole `process` command with
// --backend opencl / vulkan must write the same disparity map as --backend cpu, bit for bit.
//
// The drivers are pinned before any backend exists (a static initialiser below): PoCL and Mesa
// caches inside the build folder, the lavapipe ICD, and the Vulkan validation layer on, whose
// errors make the backend call throw and so fail the test. Values already set in the environment
// win. Outside CI a missing driver skips these tests with its reason; with CI set it fails them.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>

#include "msstereo/backend.hpp"
#include "msstereo/config.hpp"
#include "msstereo/matching.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/preprocess.hpp"
#include "msstereo/types.hpp"

namespace fs = std::filesystem;
using namespace msstereo;

namespace {

const bool kDriverEnvironment = [] {
  const fs::path cache = MSSTEREO_TEST_CACHE_DIR;
  std::error_code ec;
  fs::create_directories(cache / "pocl", ec);
  fs::create_directories(cache / "mesa", ec);
  setenv("POCL_CACHE_DIR", (cache / "pocl").c_str(), 0);
  setenv("MESA_SHADER_CACHE_DIR", (cache / "mesa").c_str(), 0);
  setenv("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json", 0);
  setenv("MSSTEREO_VULKAN_VALIDATION", "1", 0);
  return true;
}();

const fs::path kDataDir = MSSTEREO_DATA_DIR;
const fs::path kRepoRoot = fs::path(__FILE__).parent_path().parent_path();

// The backend, or nullptr after skipping (outside CI) or failing (CI) with the driver's reason.
// "opencl-copy" is the opencl backend with its zero-copy path off (device buffers and copies).
std::unique_ptr<ComputeBackend> backendOrReport(const std::string& name) {
  try {
    if (name == "opencl-copy") {
      setenv("MSSTEREO_OPENCL_ZERO_COPY", "0", 1);
      std::unique_ptr<ComputeBackend> b;
      try {
        b = createBackend("opencl");
      } catch (...) {
        unsetenv("MSSTEREO_OPENCL_ZERO_COPY");
        throw;
      }
      unsetenv("MSSTEREO_OPENCL_ZERO_COPY");
      return b;
    }
    return createBackend(name);
  } catch (const InputError& e) {
    if (std::getenv("CI") != nullptr)
      ADD_FAILURE() << "backend '" << name
                    << "' unavailable (CI is set, so this is an error): " << e.what();
    else
      [&] { GTEST_SKIP() << "backend '" << name << "' unavailable: " << e.what(); }();
    return nullptr;
  }
}

#define BACKEND_OR_RETURN(var, name)                                 \
  const std::unique_ptr<ComputeBackend> var = backendOrReport(name); \
  if (!var) return

// Where two CV_16UC1 images first differ, or "" when equal.
std::string firstDifference(const cv::Mat& expected, const cv::Mat& actual) {
  if (expected.size() != actual.size() || expected.type() != actual.type())
    return "size or type differs";
  for (int y = 0; y < expected.rows; ++y)
    for (int x = 0; x < expected.cols; ++x)
      if (expected.at<std::uint16_t>(y, x) != actual.at<std::uint16_t>(y, x))
        return "(" + std::to_string(x) + "," + std::to_string(y) + "): expected " +
               std::to_string(expected.at<std::uint16_t>(y, x)) + ", got " +
               std::to_string(actual.at<std::uint16_t>(y, x));
  return "";
}

// Where two CV_16SC4 parabola-input images first differ, or "" when equal.
std::string firstParabolaDifference(const cv::Mat& expected, const cv::Mat& actual) {
  if (expected.size() != actual.size() || expected.type() != CV_16SC4 || actual.type() != CV_16SC4)
    return "size or type differs";
  for (int y = 0; y < expected.rows; ++y)
    for (int x = 0; x < expected.cols; ++x) {
      const cv::Vec4s e = expected.at<cv::Vec4s>(y, x), a = actual.at<cv::Vec4s>(y, x);
      if (e != a) {
        std::ostringstream s;
        s << "(" << x << "," << y << "): expected " << e << ", got " << a;
        return s.str();
      }
    }
  return "";
}

// A coarse disparity map for the subpixel search: values over -2..D+2 with exact halves, values
// a hair below a half, NaN and infinities, as the rounding and the clamping must match.
cv::Mat randomCoarse(int w, int h, int disparities, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(-2.f, disparities + 2.f);
  cv::Mat m(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float v = value(rng);
      switch (rng() % 8) {
        case 0:
          v = std::floor(v) + 0.5f;
          break;
        case 1:
          v = std::nextafter(std::floor(v) + 0.5f, -1e9f);
          break;
        case 2:
          v = std::numeric_limits<float>::quiet_NaN();
          break;
        case 3:
          v = (rng() % 2 ? 1.f : -1.f) * std::numeric_limits<float>::infinity();
          break;
        default:
          break;
      }
      m.at<float>(y, x) = v;
    }
  return m;
}

std::string firstDifference(const DescriptorImage& expected, const DescriptorImage& actual) {
  if (expected.width != actual.width || expected.height != actual.height ||
      expected.bits.size() != actual.bits.size())
    return "size differs";
  for (std::size_t i = 0; i < expected.bits.size(); ++i)
    if (expected.bits[i] != actual.bits[i]) {
      std::ostringstream s;
      s << "(" << i % expected.width << "," << i / expected.width << "): expected " << std::hex
        << expected.bits[i] << ", got " << actual.bits[i];
      return s.str();
    }
  return "";
}

std::string firstDifference(const CostVolume& expected, const CostVolume& actual) {
  if (expected.width != actual.width || expected.height != actual.height ||
      expected.disparities != actual.disparities || expected.cost.size() != actual.cost.size())
    return "size differs";
  for (std::size_t i = 0; i < expected.cost.size(); ++i)
    if (expected.cost[i] != actual.cost[i]) {
      const std::size_t p = i / expected.disparities;
      return "x " + std::to_string(p % expected.width) + " y " +
             std::to_string(p / expected.width) + " d " + std::to_string(i % expected.disparities) +
             ": expected " + std::to_string(expected.cost[i]) + ", got " +
             std::to_string(actual.cost[i]);
    }
  return "";
}

cv::Mat randomImage(int w, int h, int type, int max_value, unsigned seed) {
  cv::Mat m(h, w, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, max_value + 1);
  return m;
}

// Random descriptors, with the other view a noisy copy of the reference shifted by a few pixels,
// so costs cover the whole 0..255 range, not only the ~32-bit distances of unrelated bits.
void randomDescriptorPair(int w, int h, unsigned seed, DescriptorImage& ref,
                          DescriptorImage& other) {
  std::mt19937_64 rng(seed);
  ref.width = other.width = w;
  ref.height = other.height = h;
  ref.bits.resize(static_cast<std::size_t>(w) * h);
  other.bits.resize(ref.bits.size());
  for (auto& b : ref.bits) b = rng();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int xs = std::min(w - 1, x + 3);
      std::uint64_t noise = 0;
      for (int k = 0; k < static_cast<int>(rng() % 12); ++k)
        noise |= std::uint64_t{1} << (rng() % 64);
      other.bits[static_cast<std::size_t>(y) * w + x] =
          (rng() % 8 == 0 ? rng() : ref.bits[static_cast<std::size_t>(y) * w + xs]) ^ noise;
    }
}

const cv::Size kOddSizes[] = {{631, 479}, {1, 1}, {17, 3}, {33, 65}, {3, 1}, {1, 7}};
const int kDisparities[] = {1, 64, 100, 256};

std::vector<std::string> computeBackends() {
  std::vector<std::string> out;
  for (const std::string& b : builtBackends())
    if (b != "cpu" && b != "auto") out.push_back(b);
  if (out.empty()) out.push_back("none-built");  // keeps the suite instantiated; skips itself
  return out;
}

// The kernel suite's parameters: every API, and opencl once more with zero-copy off. On
// host-unified devices (PoCL) opencl works in the caller's memory; the copying path that
// discrete GPUs take is tested that way.
std::vector<std::string> kernelBackends() {
  std::vector<std::string> out = computeBackends();
  if (std::find(out.begin(), out.end(), "opencl") != out.end()) out.push_back("opencl-copy");
  return out;
}

class BackendParityKernels : public ::testing::TestWithParam<std::string> {};

// The enhancement's median filter against OpenCV's medianBlur (what the reference calls): 1 and 3
// channels, every window the config allows, odd sizes, a ROI, and a real image.
TEST_P(BackendParityKernels, MedianOfRandomOddSizedImages) {
  BACKEND_OR_RETURN(backend, GetParam());
  unsigned seed = 500;
  cv::Mat out;  // reused across sizes and types
  for (const cv::Size s : kOddSizes)
    for (const int type : {CV_8UC1, CV_8UC3})
      for (const int max_value : {255, 2}) {  // 2: many ties
        const cv::Mat image = randomImage(s.width, s.height, type, max_value, seed++);
        for (const int k : {3, 5, 7}) {
          backend->medianFilter(image, k, out);
          ASSERT_EQ(out.type(), image.type());
          ASSERT_EQ(cv::norm(medianFilter(image, k), out, cv::NORM_INF), 0.0)
              << s << " channels " << image.channels() << " ksize " << k;
        }
      }
  const cv::Mat wide = randomImage(640, 50, CV_8UC3, 255, 9);
  const cv::Mat roi = wide(cv::Rect(3, 2, 631, 45));
  backend->medianFilter(roi, 5, out);
  EXPECT_EQ(cv::norm(medianFilter(roi, 5), out, cv::NORM_INF), 0.0) << "ROI";
  backend->medianFilter(roi, 1, out);
  EXPECT_EQ(cv::norm(roi, out, cv::NORM_INF), 0.0) << "ksize 1 copies";
  const fs::path rgb = kDataDir / "xspectral-middlebury" / "teddy" / "rgb.png";
  if (fs::exists(rgb)) {
    const cv::Mat real = cv::imread(rgb.string(), cv::IMREAD_COLOR);
    backend->medianFilter(real, 3, out);
    EXPECT_EQ(cv::norm(medianFilter(real, 3), out, cv::NORM_INF), 0.0) << rgb;
  } else if (std::getenv("CI") != nullptr) {
    ADD_FAILURE() << rgb << " is missing";
  }
}

TEST_P(BackendParityKernels, EdgesOfRandomOddSizedImages) {
  BACKEND_OR_RETURN(backend, GetParam());
  unsigned seed = 1;
  for (const cv::Size s : kOddSizes) {
    const cv::Mat gray = randomImage(s.width, s.height, CV_8UC1, 255, seed++);
    cv::Mat lap, rob;
    backend->laplaceEdges(gray, lap);
    backend->robinsonEdges(gray, rob);
    EXPECT_EQ(firstDifference(laplaceEdges(gray), lap), "") << "laplace " << s;
    EXPECT_EQ(firstDifference(robinsonEdges(gray), rob), "") << "robinson " << s;
  }
  // Extremes: a checkerboard of 0 and 255 gives the largest responses (1020).
  cv::Mat board(37, 41, CV_8UC1);
  for (int y = 0; y < board.rows; ++y)
    for (int x = 0; x < board.cols; ++x) board.at<std::uint8_t>(y, x) = (x + y) % 2 ? 255 : 0;
  cv::Mat lap, rob;
  backend->laplaceEdges(board, lap);
  backend->robinsonEdges(board, rob);
  EXPECT_EQ(firstDifference(laplaceEdges(board), lap), "");
  EXPECT_EQ(firstDifference(robinsonEdges(board), rob), "");
}

TEST_P(BackendParityKernels, EdgesOfNonContinuousRoi) {
  BACKEND_OR_RETURN(backend, GetParam());
  const cv::Mat big = randomImage(640, 480, CV_8UC1, 255, 99);
  const cv::Mat roi = big(cv::Rect(3, 5, 631, 461));  // pitch 640, width 631, as in libSGM's tests
  cv::Mat lap, rob;
  backend->laplaceEdges(roi, lap);
  backend->robinsonEdges(roi, rob);
  EXPECT_EQ(firstDifference(laplaceEdges(roi), lap), "");
  EXPECT_EQ(firstDifference(robinsonEdges(roi), rob), "");
}

TEST_P(BackendParityKernels, DescriptorsOfRandomOddSizedImages) {
  BACKEND_OR_RETURN(backend, GetParam());
  const DescriptorConfig dc;
  const SamplingPattern patterns[] = {localPattern(dc.local_radius, dc.local_sigma),
                                      areaPattern(dc.area_radius, dc.area_sigma)};
  unsigned seed = 10;
  for (const cv::Size s : kOddSizes) {
    // Few distinct values: ties (which are "not greater") are frequent, as in real edge images.
    for (const int max_value : {1020, 3}) {
      const cv::Mat edges = randomImage(s.width, s.height, CV_16UC1, max_value, seed++);
      for (const SamplingPattern& p : patterns)
        EXPECT_EQ(
            firstDifference(computeDescriptors(edges, p), backend->computeDescriptors(edges, p)),
            "")
            << s << " values 0.." << max_value;
    }
  }
  // 16-bit values beyond the edge range: the kernels must compare all 16 bits.
  const cv::Mat wide = randomImage(45, 29, CV_16UC1, 65535, 77);
  EXPECT_EQ(firstDifference(computeDescriptors(wide, patterns[1]),
                            backend->computeDescriptors(wide, patterns[1])),
            "");
}

TEST_P(BackendParityKernels, PrematchOfRandomDescriptors) {
  BACKEND_OR_RETURN(backend, GetParam());
  unsigned seed = 100;
  CostVolume reused;  // one output across sizes: reallocation and reuse both happen
  for (const cv::Size s : kOddSizes) {
    DescriptorImage rl, ol, ra, oa;
    randomDescriptorPair(s.width, s.height, seed++, rl, ol);
    randomDescriptorPair(s.width, s.height, seed++, ra, oa);
    for (const int max_d : kDisparities) {
      if (max_d >= s.width && max_d != 1) continue;  // 1 everywhere: also "no match inside" cases
      for (const bool rgb_is_left : {true, false})
        for (const double weight : {0.4, 0.0, 1.0}) {
          const CostVolume expected = prematchCosts(rl, ra, ol, oa, max_d, weight, rgb_is_left);
          backend->prematchCosts(rl, ra, ol, oa, max_d, weight, rgb_is_left, reused);
          ASSERT_EQ(firstDifference(expected, reused), "")
              << s << " max disparity " << max_d << (rgb_is_left ? " rgb left" : " rgb right")
              << " weight " << weight;
        }
    }
  }
}

// Every `bits` the pipeline can pass to the fused pre-matching: census windows rx 0..4, ry 0..3
// (censusBits, where 1..64) and self-similarity's 64.
std::vector<int> secondCostBits() {
  std::vector<int> out{64};
  for (int rx = 0; rx <= 4; ++rx)
    for (int ry = 0; ry <= 3; ++ry) {
      const int b = censusBits(rx, ry);
      if (b >= 1 && b <= 64 && std::find(out.begin(), out.end(), b) == out.end()) out.push_back(b);
    }
  return out;
}

// A random second-cost pair with only its low `bits` bits set, as census and self-similarity
// descriptors are (Hamming distances then stay within 0..bits).
void randomSecondPair(int w, int h, int bits, unsigned seed, DescriptorImage& ref,
                      DescriptorImage& other) {
  randomDescriptorPair(w, h, seed, ref, other);
  const std::uint64_t mask = bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
  for (auto& b : ref.bits) b &= mask;
  for (auto& b : other.bits) b &= mask;
}

// fusedPrematchCosts against the CPU one-pass reference: every bits value, weights 0, 1 and in
// between, max disparity 0, 1, 64, 100 and beyond the width, both sides. Small sizes take every
// combination; the large one cycles through bits and weights to stay affordable.
TEST_P(BackendParityKernels, FusedPrematchOfRandomDescriptors) {
  BACKEND_OR_RETURN(backend, GetParam());
  const std::vector<int> all_bits = secondCostBits();
  const double weights[] = {0.5, 0.0, 1.0, 0.3};
  unsigned seed = 700;
  std::size_t cycle = 0;
  CostVolume expected, reused;  // one output across sizes: reallocation and reuse both happen
  for (const cv::Size s : kOddSizes) {
    DescriptorImage rl, ol, ra, oa;
    randomDescriptorPair(s.width, s.height, seed++, rl, ol);
    randomDescriptorPair(s.width, s.height, seed++, ra, oa);
    const bool large = s.area() > 10000;
    for (const int max_d : {0, 1, 64, 100, s.width + 3}) {
      // Beyond the width: width + 3 on the small sizes only (the large one would make a 190 MB
      // volume); 0 and 1 everywhere.
      if (max_d > 1 && max_d >= s.width && (large || max_d != s.width + 3)) continue;
      for (const bool rgb_is_left : {true, false}) {
        const std::size_t combinations = large ? 2 : std::size(weights) * all_bits.size();
        for (std::size_t c = 0; c < combinations; ++c, ++cycle) {
          const std::size_t k = large ? cycle : c;
          const double weight = weights[k % std::size(weights)];
          const int bits = all_bits[(k / (large ? 1 : std::size(weights))) % all_bits.size()];
          DescriptorImage rs, os;
          randomSecondPair(s.width, s.height, bits, seed++, rs, os);
          fusedPrematchCosts(rl, ra, ol, oa, rs, os, bits, weight, max_d, 0.4, rgb_is_left,
                             expected);
          backend->fusedPrematchCosts(rl, ra, ol, oa, rs, os, bits, weight, max_d, 0.4, rgb_is_left,
                                      reused);
          ASSERT_EQ(firstDifference(expected, reused), "")
              << s << " max disparity " << max_d << (rgb_is_left ? " rgb left" : " rgb right")
              << " weight " << weight << " bits " << bits;
        }
      }
    }
  }
  // Second descriptors with bits beyond `bits` (distances up to 64): the 32-bit blend must not
  // wrap on any backend either.
  DescriptorImage rl, ol, rs, os;
  randomDescriptorPair(45, 13, seed++, rl, ol);
  randomDescriptorPair(45, 13, seed++, rs, os);
  fusedPrematchCosts(rl, rl, ol, ol, rs, os, 1, 1.0, 50, 0.4, true, expected);
  backend->fusedPrematchCosts(rl, rl, ol, ol, rs, os, 1, 1.0, 50, 0.4, true, reused);
  EXPECT_EQ(firstDifference(expected, reused), "") << "unmasked second descriptors, bits 1";
}

// Bad arguments are refused as the reference refuses them (std::invalid_argument), before any
// device work.
TEST_P(BackendParityKernels, FusedPrematchRejectsWhatTheReferenceRejects) {
  BACKEND_OR_RETURN(backend, GetParam());
  DescriptorImage a, b, small, unused;
  randomDescriptorPair(21, 5, 1, a, b);
  randomDescriptorPair(20, 5, 2, small, unused);
  CostVolume out;
  for (const int bits : {0, 65})
    EXPECT_THROW(backend->fusedPrematchCosts(a, a, b, b, a, b, bits, 0.5, 8, 0.4, true, out),
                 std::invalid_argument)
        << "bits " << bits;
  EXPECT_THROW(backend->fusedPrematchCosts(a, a, b, b, a, b, 64, 0.5, -1, 0.4, true, out),
               std::invalid_argument);
  EXPECT_THROW(backend->fusedPrematchCosts(a, a, b, b, a, small, 64, 0.5, 8, 0.4, true, out),
               std::invalid_argument);
  EXPECT_THROW(backend->fusedPrematchCosts(a, a, b, b, small, b, 64, 0.5, 8, 0.4, true, out),
               std::invalid_argument);
}

TEST_P(BackendParityKernels, ParabolaInputsOfRandomVolumes) {
  BACKEND_OR_RETURN(backend, GetParam());
  unsigned seed = 300;
  cv::Mat reused;  // one output across sizes
  for (const cv::Size s : kOddSizes) {
    DescriptorImage rl, ol, ra, oa;
    randomDescriptorPair(s.width, s.height, seed++, rl, ol);
    randomDescriptorPair(s.width, s.height, seed++, ra, oa);
    for (const int max_d : kDisparities) {
      if (max_d >= s.width && max_d != 1) continue;
      const CostVolume v = prematchCosts(rl, ra, ol, oa, max_d, 0.4, true);
      const cv::Mat coarse = randomCoarse(s.width, s.height, v.disparities, seed++);
      for (const int radius : {0, 2, 7}) {
        cv::Mat expected;
        parabolaInputs(coarse, v, radius, expected);
        backend->parabolaInputs(coarse, v, radius, reused);
        ASSERT_EQ(firstParabolaDifference(expected, reused), "")
            << s << " max disparity " << max_d << " radius " << radius;
      }
    }
  }
  // A coarse map that is a view into a larger one (not continuous).
  DescriptorImage rl, ol;
  randomDescriptorPair(37, 23, seed, rl, ol);
  const CostVolume v = prematchCosts(rl, rl, ol, ol, 20, 0.4, false);
  const cv::Mat coarse = randomCoarse(50, 30, 21, seed)(cv::Rect(5, 4, 37, 23));
  ASSERT_FALSE(coarse.isContinuous());
  cv::Mat expected;
  parabolaInputs(coarse, v, 3, expected);
  backend->parabolaInputs(coarse, v, 3, reused);
  EXPECT_EQ(firstParabolaDifference(expected, reused), "") << "non-continuous coarse map";
}

// Frames of alternating sizes through one backend: buffers grown for a large frame must give
// the same results when a smaller one follows, and after it the large one again.
TEST_P(BackendParityKernels, BuffersReusedAcrossFrameSizes) {
  BACKEND_OR_RETURN(backend, GetParam());
  const SamplingPattern p = localPattern(4, 1.8);
  CostVolume out;
  for (const cv::Size s : {cv::Size(300, 200), cv::Size(17, 3), cv::Size(300, 200)}) {
    const cv::Mat gray = randomImage(s.width, s.height, CV_8UC1, 255, 5);
    cv::Mat lap, rob;
    backend->laplaceEdges(gray, lap);
    backend->robinsonEdges(gray, rob);
    ASSERT_EQ(firstDifference(laplaceEdges(gray), lap), "") << s;
    ASSERT_EQ(firstDifference(robinsonEdges(gray), rob), "") << s;
    const DescriptorImage d = backend->computeDescriptors(lap, p);
    ASSERT_EQ(firstDifference(computeDescriptors(lap, p), d), "") << s;
    const int max_d = std::min(64, s.width - 1);
    backend->prematchCosts(d, d, d, d, max_d, 0.4, true, out);
    ASSERT_EQ(firstDifference(prematchCosts(d, d, d, d, max_d, 0.4, true), out), "") << s;
  }
}

// The pipeline passes the same descriptor images and cost volume every frame, and host-unified
// OpenCL devices then work in that storage itself: results must not depend on what the storage
// held before, and a change the host makes in place between two calls must be seen.
TEST_P(BackendParityKernels, OutputsReusedInPlaceFollowHostChanges) {
  BACKEND_OR_RETURN(backend, GetParam());
  const SamplingPattern p = areaPattern(7, 3.5);
  DescriptorImage d;
  d.width = 40;
  d.height = 30;
  d.bits.assign(40 * 30, ~std::uint64_t{0});  // stale content of another size
  for (const cv::Size s : {cv::Size(61, 37), cv::Size(61, 37), cv::Size(23, 41)}) {
    const cv::Mat edges = randomImage(s.width, s.height, CV_16UC1, 1020, s.area());
    backend->computeDescriptors(edges, p, d);
    ASSERT_EQ(firstDifference(computeDescriptors(edges, p), d), "") << s;
  }
  DescriptorImage rl, ol, ra, oa;
  randomDescriptorPair(63, 21, 5, rl, ol);
  randomDescriptorPair(63, 21, 6, ra, oa);
  CostVolume out;
  for (int round = 0; round < 3; ++round) {
    backend->prematchCosts(rl, ra, ol, oa, 20, 0.4, true, out);
    ASSERT_EQ(firstDifference(prematchCosts(rl, ra, ol, oa, 20, 0.4, true), out), "") << round;
    for (std::size_t i = round; i < ol.bits.size(); i += 3) ol.bits[i] ^= 0x00ff00ff00ff00ffull;
    ra.bits[round] = ~ra.bits[round];
    std::fill(out.cost.begin(), out.cost.end(), std::uint8_t{7});
  }
  // The fused pre-matching reads two more images from the caller's storage.
  DescriptorImage rs, os;
  randomSecondPair(63, 21, 48, 9, rs, os);
  for (int round = 0; round < 3; ++round) {
    backend->fusedPrematchCosts(rl, ra, ol, oa, rs, os, 48, 0.5, 20, 0.4, false, out);
    CostVolume expected;
    fusedPrematchCosts(rl, ra, ol, oa, rs, os, 48, 0.5, 20, 0.4, false, expected);
    ASSERT_EQ(firstDifference(expected, out), "") << "fused, round " << round;
    for (std::size_t i = round; i < os.bits.size(); i += 3) os.bits[i] ^= 0x0000f0f0f0f0ull;
    rs.bits[round] = ~rs.bits[round] & 0xffffffffffffull;
    std::fill(out.cost.begin(), out.cost.end(), std::uint8_t{7});
  }
}

// The front of the pipeline on real pairs: enhance (CPU), then every backend stage compared.
TEST_P(BackendParityKernels, RealPairsEveryStage) {
  const fs::path folder = kDataDir / "xspectral-middlebury";
  if (!fs::is_directory(folder)) {
    if (std::getenv("CI") != nullptr) FAIL() << "data folder " << folder << " is missing";
    GTEST_SKIP() << "data folder missing: " << folder;
  }
  BACKEND_OR_RETURN(backend, GetParam());
  const Config config;
  const DescriptorConfig& dc = config.descriptor;
  const SamplingPattern lp = localPattern(dc.local_radius, dc.local_sigma);
  const SamplingPattern ap = areaPattern(dc.area_radius, dc.area_sigma);
  int scenes = 0;
  for (const char* scene : {"teddy", "cones"}) {
    const fs::path dir = folder / scene;
    if (!fs::exists(dir / "rgb.png")) continue;
    ++scenes;
    const cv::Mat rgb = cv::imread((dir / "rgb.png").string(), cv::IMREAD_COLOR);
    const cv::Mat nir = cv::imread((dir / "nir.png").string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(rgb.empty());
    ASSERT_FALSE(nir.empty());
    const cv::Mat gray[2] = {toGray(enhanceImage(rgb, config.enhance)),
                             enhanceImage(nir, config.enhance)};
    DescriptorImage local[2], area[2];
    for (int v = 0; v < 2; ++v) {
      cv::Mat lap, rob;
      backend->laplaceEdges(gray[v], lap);
      backend->robinsonEdges(gray[v], rob);
      const cv::Mat ref_lap = laplaceEdges(gray[v]), ref_rob = robinsonEdges(gray[v]);
      ASSERT_EQ(firstDifference(ref_lap, lap), "") << scene << " view " << v;
      ASSERT_EQ(firstDifference(ref_rob, rob), "") << scene << " view " << v;
      local[v] = backend->computeDescriptors(lap, lp);
      area[v] = backend->computeDescriptors(rob, ap);
      ASSERT_EQ(firstDifference(computeDescriptors(ref_lap, lp), local[v]), "") << scene;
      ASSERT_EQ(firstDifference(computeDescriptors(ref_rob, ap), area[v]), "") << scene;
    }
    CostVolume out;
    for (const int max_d : kDisparities) {
      if (max_d >= rgb.cols) continue;
      for (const bool rgb_is_left : {true, false}) {
        const CostVolume expected = prematchCosts(local[0], area[0], local[1], area[1], max_d,
                                                  dc.local_weight, rgb_is_left);
        backend->prematchCosts(local[0], area[0], local[1], area[1], max_d, dc.local_weight,
                               rgb_is_left, out);
        ASSERT_EQ(firstDifference(expected, out), "")
            << scene << " max disparity " << max_d << (rgb_is_left ? " rgb left" : " rgb right");
      }
    }
  }
  EXPECT_GT(scenes, 0) << "no teddy/cones pair in " << folder;
}

// The fused pre-matching on a real pair, through the pipeline's own path (run_pipeline.cpp):
// enhanced views, edge images, both descriptors, then each second cost the config offers
// (self-similarity, census, census of the gradient) with its `bits`, both sides.
TEST_P(BackendParityKernels, FusedPrematchOfRealPair) {
  const fs::path dir = kDataDir / "xspectral-middlebury" / "teddy";
  if (!fs::exists(dir / "rgb.png")) {
    if (std::getenv("CI") != nullptr) FAIL() << "teddy pair missing in " << dir;
    GTEST_SKIP() << "teddy pair missing in " << dir;
  }
  BACKEND_OR_RETURN(backend, GetParam());
  const cv::Mat rgb = cv::imread((dir / "rgb.png").string(), cv::IMREAD_COLOR);
  const cv::Mat nir = cv::imread((dir / "nir.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(rgb.empty());
  ASSERT_FALSE(nir.empty());
  const Config config;
  const DescriptorConfig& dc = config.descriptor;
  const SecondCostConfig& sc = config.second_cost;
  const cv::Mat gray[2] = {toGray(enhanceImage(rgb, config.enhance)),
                           enhanceImage(nir, config.enhance)};
  DescriptorImage local[2], area[2], second[2];
  for (int v = 0; v < 2; ++v) {
    computeDescriptors(laplaceEdges(gray[v]), localPattern(dc.local_radius, dc.local_sigma),
                       local[v]);
    computeDescriptors(robinsonEdges(gray[v]), areaPattern(dc.area_radius, dc.area_sigma), area[v]);
  }
  CostVolume expected, out;
  for (const char* method : {"self_similarity", "census", "gradient_census"}) {
    int bits = 64;
    for (int v = 0; v < 2; ++v) {
      if (std::string(method) == "self_similarity") {
        selfSimilarityDescriptors(gray[v], sc.ss_radius, sc.ss_box_radius, second[v]);
      } else {
        const bool grad = std::string(method) == "gradient_census";
        censusTransform(grad ? gradientMagnitude(gray[v]) : gray[v], sc.census_radius_x,
                        sc.census_radius_y, second[v]);
        bits = censusBits(sc.census_radius_x, sc.census_radius_y);
      }
    }
    for (const int max_d : {0, 64})
      for (const bool rgb_is_left : {true, false})
        for (const double weight : {sc.weight, 0.2}) {
          fusedPrematchCosts(local[0], area[0], local[1], area[1], second[0], second[1], bits,
                             weight, max_d, dc.local_weight, rgb_is_left, expected);
          backend->fusedPrematchCosts(local[0], area[0], local[1], area[1], second[0], second[1],
                                      bits, weight, max_d, dc.local_weight, rgb_is_left, out);
          ASSERT_EQ(firstDifference(expected, out), "")
              << method << " max disparity " << max_d << (rgb_is_left ? " rgb left" : " rgb right")
              << " weight " << weight;
        }
  }
}

// The library pipeline with the median filter on (off by default, so the CLI test above does not
// reach it) and two frames through one Pipeline: every backend gives the cpu's disparity, bit for
// bit (NaN where the cpu has NaN), on the first and on the reused second frame.
TEST_P(BackendParityKernels, PipelineWithMedianEqualsCpu) {
  const fs::path dir = kDataDir / "xspectral-middlebury" / "teddy";
  if (!fs::exists(dir / "rgb.png")) {
    if (std::getenv("CI") != nullptr) FAIL() << "teddy pair missing in " << dir;
    GTEST_SKIP() << "teddy pair missing in " << dir;
  }
  BACKEND_OR_RETURN(probe, GetParam());
  const cv::Mat rgb = cv::imread((dir / "rgb.png").string(), cv::IMREAD_COLOR);
  const cv::Mat nir = cv::imread((dir / "nir.png").string(), cv::IMREAD_GRAYSCALE);
  Config config;
  config.max_disparity = 64;
  config.sky.enabled = false;
  config.enhance.median_kernel = 3;
  const cv::Mat expected = Pipeline(config).run(rgb, nir, true).disparity;
  if (GetParam() == "opencl-copy") setenv("MSSTEREO_OPENCL_ZERO_COPY", "0", 1);
  msstereo::parseChoice(GetParam() == "opencl-copy" ? "opencl" : GetParam(), config.backend);
  Pipeline pipeline(config);
  unsetenv("MSSTEREO_OPENCL_ZERO_COPY");
  for (int frame = 0; frame < 2; ++frame) {
    const cv::Mat actual = pipeline.run(rgb, nir, true).disparity;
    ASSERT_EQ(actual.size(), expected.size());
    ASSERT_EQ(actual.type(), CV_32FC1);
    EXPECT_EQ(std::memcmp(actual.data, expected.data, expected.total() * sizeof(float)), 0)
        << "frame " << frame;
  }
}

// The default second cost (self-similarity) goes through the pipeline tests above and the CLI
// test below; here the census ones, each with its own `bits`, on a crop of teddy with the NIR on
// either side: every backend gives the cpu's disparity bit for bit.
TEST_P(BackendParityKernels, PipelineWithCensusCostsEqualsCpu) {
  const fs::path dir = kDataDir / "xspectral-middlebury" / "teddy";
  if (!fs::exists(dir / "rgb.png")) {
    if (std::getenv("CI") != nullptr) FAIL() << "teddy pair missing in " << dir;
    GTEST_SKIP() << "teddy pair missing in " << dir;
  }
  BACKEND_OR_RETURN(probe, GetParam());
  const cv::Rect crop(40, 60, 241, 181);
  const cv::Mat rgb = cv::imread((dir / "rgb.png").string(), cv::IMREAD_COLOR)(crop).clone();
  const cv::Mat nir = cv::imread((dir / "nir.png").string(), cv::IMREAD_GRAYSCALE)(crop).clone();
  for (const char* method : {"census", "gradient_census"})
    for (const bool rgb_is_left : {true, false}) {
      Config config;
      config.max_disparity = 48;
      config.sky.enabled = false;
      config.second_cost.method = method;
      config.second_cost.census_radius_x = rgb_is_left ? 4 : 2;
      config.second_cost.census_radius_y = rgb_is_left ? 3 : 1;
      const cv::Mat expected = Pipeline(config).run(rgb, nir, rgb_is_left).disparity;
      if (GetParam() == "opencl-copy") setenv("MSSTEREO_OPENCL_ZERO_COPY", "0", 1);
      msstereo::parseChoice(GetParam() == "opencl-copy" ? "opencl" : GetParam(), config.backend);
      Pipeline pipeline(config);
      unsetenv("MSSTEREO_OPENCL_ZERO_COPY");
      const cv::Mat actual = pipeline.run(rgb, nir, rgb_is_left).disparity;
      ASSERT_EQ(actual.size(), expected.size());
      ASSERT_EQ(actual.type(), CV_32FC1);
      EXPECT_EQ(std::memcmp(actual.data, expected.data, expected.total() * sizeof(float)), 0)
          << method << (rgb_is_left ? " rgb left" : " rgb right");
    }
}

// The cost volume of the pipeline's default size (1280x1024, 101 disparities: 132 MB, more than
// one 64 MiB tile) comes out whole and equal.
TEST_P(BackendParityKernels, FullSizeVolumeInTiles) {
  BACKEND_OR_RETURN(backend, GetParam());
  DescriptorImage rl, ol, ra, oa;
  randomDescriptorPair(1280, 1024, 7, rl, ol);
  randomDescriptorPair(1280, 1024, 8, ra, oa);
  CostVolume out;
  backend->prematchCosts(rl, ra, ol, oa, 100, 0.4, true, out);
  EXPECT_EQ(firstDifference(prematchCosts(rl, ra, ol, oa, 100, 0.4, true), out), "");
  // The subpixel search reads the same volume in the same tiles.
  const cv::Mat coarse = randomCoarse(1280, 1024, 101, 9);
  cv::Mat expected, actual;
  parabolaInputs(coarse, out, 2, expected);
  backend->parabolaInputs(coarse, out, 2, actual);
  EXPECT_EQ(firstParabolaDifference(expected, actual), "");
  // The fused pre-matching in the same tiles (self-similarity's 64 bits, the default weight).
  DescriptorImage rs, os;
  randomSecondPair(1280, 1024, 64, 10, rs, os);
  CostVolume fused;
  backend->fusedPrematchCosts(rl, ra, ol, oa, rs, os, 64, 0.5, 100, 0.4, true, out);
  fusedPrematchCosts(rl, ra, ol, oa, rs, os, 64, 0.5, 100, 0.4, true, fused);
  EXPECT_EQ(firstDifference(fused, out), "") << "fused";
}

INSTANTIATE_TEST_SUITE_P(BackendParity, BackendParityKernels, ::testing::ValuesIn(kernelBackends()),
                         [](const auto& info) {
                           if (info.param == "none-built") return std::string("none");
                           if (info.param == "opencl-copy") return std::string("opencl_copy");
                           return info.param;
                         });

// ---- The factory and the CLI ---------------------------------------------------------------

TEST(BackendParityFactory, CpuAndAutoAlwaysWork) {
  EXPECT_EQ(createBackend("cpu")->name(), "cpu");
  const auto a = createBackend("auto");
  ASSERT_NE(a, nullptr);
  EXPECT_FALSE(a->deviceDescription().empty());
}

TEST(BackendParityFactory, UnknownBackendAndDeviceAreInputErrors) {
  try {
    createBackend("warp-drive");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("warp-drive"), std::string::npos) << e.what();
  }
  for (const std::string& name : computeBackends()) {
    if (name == "none-built") continue;
    try {
      createBackend(name, "no-such-device-anywhere");
      FAIL() << name << ": no exception";
    } catch (const InputError& e) {
      // Either no driver at all, or the selector matches nothing: both name the problem.
      EXPECT_FALSE(std::string(e.what()).empty());
    }
  }
}

TEST(BackendParityFactory, DevicesListedInCi) {
  std::vector<std::string> problems;
  const std::vector<DeviceInfo> devices = listDevices(&problems);
  for (const DeviceInfo& d : devices) {
    EXPECT_FALSE(d.name.empty());
    EXPECT_GT(d.max_work_group_size, 0u) << d.name;
    EXPECT_GT(d.max_allocation, 0u) << d.name;
  }
  if (std::getenv("CI") != nullptr) {
    for (const std::string& p : problems) ADD_FAILURE() << p;
    EXPECT_GE(devices.size(), computeBackends().size());
  }
}

class BackendParityCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("msstereo-backend-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // Runs `process` on the teddy pair with `backend`, returns the exit status; stdout/err in log.
  int process(const std::string& backend, const fs::path& out) {
    const fs::path teddy = kDataDir / "xspectral-middlebury" / "teddy";
    const std::string cmd =
        std::string("'") + MSSTEREO_CLI + "' process --rgb '" + (teddy / "rgb.png").string() +
        "' --nir '" + (teddy / "nir.png").string() + "' --out '" + out.string() +
        "' --rectified --focal 1000 --baseline 0.1 --max-disparity 64 --config '" +
        (kRepoRoot / "tools/configs/middlebury-indoor.yaml").string() + "' --quiet --backend " +
        backend + " > '" + (dir_ / "log.txt").string() + "' 2>&1";
    return std::system(cmd.c_str());
  }
  static std::string bytes(const fs::path& file) {
    std::ifstream f(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }
  fs::path dir_;
};

// Every backend kernel is bit-exact (the tests above), so the disparity maps are not merely close:
// the files must be byte-identical.
TEST_F(BackendParityCli, ProcessGivesTheSameDisparityAsCpu) {
  if (!fs::exists(kDataDir / "xspectral-middlebury" / "teddy" / "rgb.png")) {
    if (std::getenv("CI") != nullptr) FAIL() << "teddy pair missing in " << kDataDir;
    GTEST_SKIP() << "teddy pair missing in " << kDataDir;
  }
  ASSERT_EQ(process("cpu", dir_ / "cpu"), 0) << bytes(dir_ / "log.txt");
  const std::string expected = bytes(dir_ / "cpu" / "disparity.pfm");
  ASSERT_GT(expected.size(), 1000u);
  for (const std::string& name : computeBackends()) {
    if (name == "none-built") continue;
    if (!backendOrReport(name)) continue;
    ASSERT_EQ(process(name, dir_ / name), 0) << name << ": " << bytes(dir_ / "log.txt");
    EXPECT_TRUE(bytes(dir_ / name / "disparity.pfm") == expected)
        << "--backend " << name << " wrote a different disparity.pfm than --backend cpu";
    EXPECT_TRUE(bytes(dir_ / name / "disparity16.png") == bytes(dir_ / "cpu" / "disparity16.png"))
        << name;
  }
}

TEST_F(BackendParityCli, UnknownBackendIsUsageError) {
  const std::string cmd = std::string("'") + MSSTEREO_CLI +
                          "' process --rgb a.png --nir b.png --out x --rectified --focal 1 "
                          "--baseline 1 --backend warp-drive > '" +
                          (dir_ / "log.txt").string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(bytes(dir_ / "log.txt").find("warp-drive"), std::string::npos)
      << bytes(dir_ / "log.txt");
}

TEST_F(BackendParityCli, DevicesCommandListsWhatItFinds) {
  const std::string cmd =
      std::string("'") + MSSTEREO_CLI + "' devices > '" + (dir_ / "log.txt").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << bytes(dir_ / "log.txt");
  const std::string out = bytes(dir_ / "log.txt");
  EXPECT_NE(out.find("backends built: cpu"), std::string::npos) << out;
  if (std::getenv("CI") != nullptr) {
    for (const std::string& name : computeBackends())
      EXPECT_NE(out.find(name + " 0: "), std::string::npos) << out;
  }
}

}  // namespace
