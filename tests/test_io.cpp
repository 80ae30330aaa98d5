#include <gtest/gtest.h>

#include <unistd.h>
#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace fs = std::filesystem;
using msstereo::InputError;
using msstereo::writeDisparity16;
using msstereo::writeFloatTiff;
using msstereo::writePfm;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

// A fresh folder per test so "no temporary files left" can be checked by listing it.
class IoTest : public msstereo::test::TempDirTest {
 protected:
  std::set<std::string> listing() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) names.insert(e.path().filename().string());
    return names;
  }

  void writeBytes(const std::string& name, const std::vector<unsigned char>& bytes) const {
    std::ofstream out(path(name), std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }

  std::vector<unsigned char> readBytes(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
};

// Compares two float images bit for bit, except that any NaN matches any NaN.
void expectSameFloatImage(const cv::Mat& expected, const cv::Mat& actual) {
  ASSERT_EQ(actual.type(), CV_32FC1);
  ASSERT_EQ(actual.size(), expected.size());
  for (int y = 0; y < expected.rows; ++y) {
    for (int x = 0; x < expected.cols; ++x) {
      const float e = expected.at<float>(y, x);
      const float a = actual.at<float>(y, x);
      if (std::isnan(e)) {
        EXPECT_TRUE(std::isnan(a)) << "at (" << x << ", " << y << "): " << a;
      } else {
        EXPECT_EQ(e, a) << "at (" << x << ", " << y << ")";
      }
    }
  }
}

cv::Mat patternedDisparity(int rows, int cols) {
  cv::Mat d(rows, cols, CV_32FC1);
  cv::RNG rng(1234);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      d.at<float>(y, x) = static_cast<float>(rng.uniform(-5.0, 300.0));
    }
  }
  return d;
}

// Little-endian bytes of a float given by its IEEE bit pattern, written out by hand so the test
// does not depend on the code under test for byte order.
void appendLE(std::vector<unsigned char>& b, std::uint32_t bits) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<unsigned char>(bits >> (8 * i)));
}
void appendBE(std::vector<unsigned char>& b, std::uint32_t bits) {
  for (int i = 3; i >= 0; --i) b.push_back(static_cast<unsigned char>(bits >> (8 * i)));
}
std::vector<unsigned char> ascii(const std::string& s) {
  return {s.begin(), s.end()};
}

constexpr std::uint32_t kOne = 0x3f800000, kTwo = 0x40000000, kThree = 0x40400000,
                        kFour = 0x40800000, kFive = 0x40a00000, kSix = 0x40c00000,
                        kPlusInf = 0x7f800000, kMinusHalf = 0xbf000000;

template <typename Fn>
std::string messageOf(Fn fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected InputError";
  return {};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// PFM

using IoPfm = IoTest;

TEST_F(IoPfm, RoundTripIsExactIncludingNaNPositionsOnOddSize) {
  cv::Mat d = patternedDisparity(3, 17);
  d.at<float>(0, 0) = kNaN;
  d.at<float>(2, 16) = kNaN;
  d.at<float>(1, 7) = kNaN;
  d.at<float>(1, 8) = 0.0f;
  d.at<float>(0, 1) = std::numeric_limits<float>::denorm_min();
  writePfm(path("d.pfm"), d);
  expectSameFloatImage(d, msstereo::readPfm(path("d.pfm")));
  EXPECT_EQ(listing(), std::set<std::string>{"d.pfm"});
}

TEST_F(IoPfm, RoundTripOfOnePixel) {
  for (const float v : {42.125f, kNaN}) {
    const cv::Mat d(1, 1, CV_32FC1, cv::Scalar(v));
    writePfm(path("one.pfm"), d);
    expectSameFloatImage(d, msstereo::readPfm(path("one.pfm")));
  }
}

TEST_F(IoPfm, ReadsHandWrittenLittleEndianFileBottomRowFirst) {
  // 3 wide, 2 high. Image rows: top = 1 2 3, bottom = 4 5 inf. The file holds the bottom row
  // first.
  std::vector<unsigned char> b = ascii("Pf\n3 2\n-1.0\n");
  for (const auto v : {kFour, kFive, kPlusInf, kOne, kTwo, kThree}) appendLE(b, v);
  writeBytes("le.pfm", b);
  const cv::Mat d = msstereo::readPfm(path("le.pfm"));
  ASSERT_EQ(d.type(), CV_32FC1);
  ASSERT_EQ(d.cols, 3);
  ASSERT_EQ(d.rows, 2);
  EXPECT_EQ(d.at<float>(0, 0), 1.0f);
  EXPECT_EQ(d.at<float>(0, 1), 2.0f);
  EXPECT_EQ(d.at<float>(0, 2), 3.0f);
  EXPECT_EQ(d.at<float>(1, 0), 4.0f);
  EXPECT_EQ(d.at<float>(1, 1), 5.0f);
  EXPECT_TRUE(std::isnan(d.at<float>(1, 2))) << "inf must read back as NaN";
}

TEST_F(IoPfm, ReadsHandWrittenBigEndianFile) {
  std::vector<unsigned char> b = ascii("Pf\n2 3\n1.0\n");
  // Rows bottom to top: (5 6), (3 4), (1 2); one value -0.5 to check the sign survives the swap.
  for (const auto v : {kFive, kSix, kThree, kMinusHalf, kOne, kTwo}) appendBE(b, v);
  writeBytes("be.pfm", b);
  const cv::Mat d = msstereo::readPfm(path("be.pfm"));
  ASSERT_EQ(d.cols, 2);
  ASSERT_EQ(d.rows, 3);
  EXPECT_EQ(d.at<float>(0, 0), 1.0f);
  EXPECT_EQ(d.at<float>(0, 1), 2.0f);
  EXPECT_EQ(d.at<float>(1, 0), 3.0f);
  EXPECT_EQ(d.at<float>(1, 1), -0.5f);
  EXPECT_EQ(d.at<float>(2, 0), 5.0f);
  EXPECT_EQ(d.at<float>(2, 1), 6.0f);
}

TEST_F(IoPfm, WritesLittleEndianBottomRowFirstWithInfForNaN) {
  cv::Mat d(2, 2, CV_32FC1);
  d.at<float>(0, 0) = 1.0f;
  d.at<float>(0, 1) = kNaN;
  d.at<float>(1, 0) = 3.0f;
  d.at<float>(1, 1) = 4.0f;
  writePfm(path("w.pfm"), d);
  std::vector<unsigned char> expected = ascii("Pf\n2 2\n-1\n");
  for (const auto v : {kThree, kFour, kOne, kPlusInf}) appendLE(expected, v);
  EXPECT_EQ(readBytes("w.pfm"), expected);
}

TEST_F(IoPfm, ReadsMiddleburyTeddyGroundTruth) {
  const std::string file = std::string(MSSTEREO_DATA_DIR) + "/xspectral-middlebury/teddy/gt.pfm";
  if (!fs::exists(fs::path(MSSTEREO_DATA_DIR) / "xspectral-middlebury")) {
    GTEST_SKIP() << "real data folder " << MSSTEREO_DATA_DIR
                 << "/xspectral-middlebury is absent; cannot test against teddy/gt.pfm";
  }
  const cv::Mat d = msstereo::readPfm(file);
  ASSERT_EQ(d.type(), CV_32FC1);
  EXPECT_EQ(d.cols, 450);
  EXPECT_EQ(d.rows, 375);
  int finite = 0, nan = 0;
  double lo = 1e9, hi = -1e9;
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x) {
      const float v = d.at<float>(y, x);
      if (std::isnan(v)) {
        ++nan;
        continue;
      }
      ASSERT_TRUE(std::isfinite(v)) << "no infinities may survive reading";
      ++finite;
      lo = std::min(lo, static_cast<double>(v));
      hi = std::max(hi, static_cast<double>(v));
    }
  }
  EXPECT_GT(finite, 0.9 * d.total()) << "most of teddy's ground truth is known";
  EXPECT_GT(nan, 0) << "teddy has unknown (inf) pixels, which must read as NaN";
  // meta.txt says max disparity 64; teddy's known disparities are well inside (0, 64].
  EXPECT_GT(lo, 5.0);
  EXPECT_LE(hi, 64.0);
  EXPECT_GT(hi - lo, 20.0);
  // The top of teddy is the far wall and the bottom the near floor: if rows were not flipped,
  // the top row would hold the larger disparities.
  double top = 0, bottom = 0;
  for (int x = 0; x < d.cols; ++x) {
    top += std::isnan(d.at<float>(0, x)) ? 0 : d.at<float>(0, x);
    bottom += std::isnan(d.at<float>(d.rows - 1, x)) ? 0 : d.at<float>(d.rows - 1, x);
  }
  EXPECT_LT(top, bottom);
}

TEST_F(IoPfm, RejectsWrongMagicNamingFileAndHeader) {
  writeBytes("gray.pfm", ascii("P5\n2 2\n255\nabcd"));
  const std::string msg = messageOf([&] { msstereo::readPfm(path("gray.pfm")); });
  EXPECT_NE(msg.find(path("gray.pfm")), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a PFM file (header 'P5')"), std::string::npos) << msg;
}

TEST_F(IoPfm, RejectsColourPfm) {
  std::vector<unsigned char> b = ascii("PF\n1 1\n-1\n");
  for (int i = 0; i < 3; ++i) appendLE(b, kOne);
  writeBytes("colour.pfm", b);
  const std::string msg = messageOf([&] { msstereo::readPfm(path("colour.pfm")); });
  EXPECT_NE(msg.find(path("colour.pfm")), std::string::npos) << msg;
  EXPECT_NE(msg.find("colour"), std::string::npos) << msg;
}

TEST_F(IoPfm, RejectsTruncatedData) {
  std::vector<unsigned char> b = ascii("Pf\n4 4\n-1\n");
  for (int i = 0; i < 5; ++i) appendLE(b, kOne);
  writeBytes("short.pfm", b);
  const std::string msg = messageOf([&] { msstereo::readPfm(path("short.pfm")); });
  EXPECT_NE(msg.find(path("short.pfm")), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST_F(IoPfm, RejectsBadHeaderFields) {
  for (const std::string header : {"Pf\nabc 2\n-1\n", "Pf\n2 0\n-1\n", "Pf\n2 2\n0\n",
                                   "Pf\n2 2\nnan\n", "Pf\n2", "", "Pf\n-3 2\n-1\n"}) {
    writeBytes("bad.pfm", ascii(header));
    const std::string msg = messageOf([&] { msstereo::readPfm(path("bad.pfm")); });
    EXPECT_NE(msg.find(path("bad.pfm")), std::string::npos) << "header " << header << ": " << msg;
  }
}

TEST_F(IoPfm, MissingFileSaysNotFound) {
  const std::string msg = messageOf([&] { msstereo::readPfm(path("absent.pfm")); });
  EXPECT_NE(msg.find("'" + path("absent.pfm") + "': file not found"), std::string::npos) << msg;
}

TEST_F(IoPfm, WriteRejectsNonFloatImageAndCreatesNothing) {
  EXPECT_THROW(writePfm(path("u8.pfm"), cv::Mat(2, 2, CV_8UC1, cv::Scalar(1))), InputError);
  EXPECT_THROW(writePfm(path("empty.pfm"), cv::Mat()), InputError);
  EXPECT_TRUE(listing().empty());
}

// ---------------------------------------------------------------------------------------------
// KITTI 16-bit PNG

using IoDisparity16 = IoTest;

namespace {
// The codes writeDisparity16 stores for `d`, written as one row to `file` and read back by OpenCV.
cv::Mat writtenCodes(const std::string& file, const std::vector<float>& d) {
  writeDisparity16(file, cv::Mat(d, true).reshape(1, 1));
  return cv::imread(file, cv::IMREAD_UNCHANGED);
}
}  // namespace

TEST_F(IoDisparity16, EncodesKittiValuesByHand) {
  const std::vector<float> d = {1.5f,    0.25f,         kNaN,  -1.0f,        0.0f, 300.0f,
                                255.99f, 1.0f / 512.0f, 64.0f, 255.99609375f /* 65535/256 */};
  const std::vector<std::uint16_t> expected = {384, 64, 0, 0, 0, 0, 65533, 1, 16384, 65535};
  const cv::Mat raw = writtenCodes(path("k.png"), d);
  ASSERT_EQ(raw.type(), CV_16UC1);
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(raw.at<std::uint16_t>(0, static_cast<int>(i)), expected[i]) << "d = " << d[i];
  }
}

// The encoding is std::round(256 d), 0 outside 1..65535, for every value; checked on the exact
// halves between two codes and their float neighbours, where another rounding would differ.
TEST_F(IoDisparity16, RoundsLikeStdRoundAtEveryHalf) {
  std::vector<float> d;
  for (int k = 0; k < 65536; k += 7) {
    const float half = (k + 0.5f) / 256.0f;
    d.push_back(half);
    d.push_back(std::nextafter(half, 0.f));
    d.push_back(std::nextafter(half, 1e9f));
  }
  for (const float v : {0.f, -0.f, -1.0f / 512.0f, 1e-30f, 255.998f, 256.0f, 1e30f, kInf, -kInf})
    d.push_back(v);
  const cv::Mat raw = writtenCodes(path("halves.png"), d);
  ASSERT_EQ(raw.type(), CV_16UC1);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double v = std::round(static_cast<double>(d[i]) * 256.0);
    const int want = std::isfinite(v) && v > 0.0 && v <= 65535.0 ? static_cast<int>(v) : 0;
    ASSERT_EQ(raw.at<std::uint16_t>(0, static_cast<int>(i)), want) << "d = " << d[i];
  }
}

TEST_F(IoDisparity16, RoundTripOfQuantizedValuesIsExact) {
  cv::Mat d(3, 17, CV_32FC1);
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x) d.at<float>(y, x) = (1 + x * 97 + y * 1031) / 256.0f;
  }
  d.at<float>(0, 3) = kNaN;
  d.at<float>(2, 16) = kNaN;
  writeDisparity16(path("q.png"), d);
  expectSameFloatImage(d, msstereo::readDisparity16(path("q.png")));
  EXPECT_EQ(listing(), std::set<std::string>{"q.png"});

  const cv::Mat one(1, 1, CV_32FC1, cv::Scalar(7.5));
  writeDisparity16(path("one.png"), one);
  expectSameFloatImage(one, msstereo::readDisparity16(path("one.png")));
}

TEST_F(IoDisparity16, ReadRejectsEightBitImage) {
  ASSERT_TRUE(cv::imwrite(path("gray8.png"), cv::Mat(4, 4, CV_8UC1, cv::Scalar(9))));
  const std::string msg = messageOf([&] { msstereo::readDisparity16(path("gray8.png")); });
  EXPECT_NE(msg.find(path("gray8.png")), std::string::npos) << msg;
  EXPECT_NE(msg.find("16-bit"), std::string::npos) << msg;
}

TEST_F(IoDisparity16, ReadRejectsMissingAndCorruptFiles) {
  std::string msg = messageOf([&] { msstereo::readDisparity16(path("none.png")); });
  EXPECT_NE(msg.find(path("none.png")), std::string::npos) << msg;
  writeBytes("junk.png", ascii("definitely not a png"));
  msg = messageOf([&] { msstereo::readDisparity16(path("junk.png")); });
  EXPECT_NE(msg.find(path("junk.png")), std::string::npos) << msg;
}

// ---------------------------------------------------------------------------------------------
// Float TIFF

using IoFloatTiff = IoTest;

TEST_F(IoFloatTiff, RoundTripPreservesValuesAndNaN) {
  cv::Mat d = patternedDisparity(3, 17);
  d.at<float>(1, 1) = kNaN;
  d.at<float>(0, 16) = -0.75f;
  writeFloatTiff(path("f.tif"), d);
  expectSameFloatImage(d, cv::imread(path("f.tif"), cv::IMREAD_UNCHANGED));
  EXPECT_EQ(listing(), std::set<std::string>{"f.tif"});
}

TEST_F(IoFloatTiff, WritesTiffWhateverTheExtension) {
  const cv::Mat d(2, 3, CV_32FC1, cv::Scalar(0.5));
  writeFloatTiff(path("ndvi.float"), d);
  const auto bytes = readBytes("ndvi.float");
  ASSERT_GE(bytes.size(), 4u);
  const std::vector<unsigned char> head(bytes.begin(), bytes.begin() + 4);
  const std::vector<unsigned char> ii = {'I', 'I', 42, 0}, mm = {'M', 'M', 0, 42};
  EXPECT_TRUE(head == ii || head == mm);
}

TEST_F(IoFloatTiff, RejectsNonFloatImage) {
  EXPECT_THROW(writeFloatTiff(path("x.tif"), cv::Mat(2, 2, CV_16UC1)), InputError);
  EXPECT_TRUE(listing().empty());
}

// ---------------------------------------------------------------------------------------------
// Atomic writes

using IoAtomic = IoTest;

TEST_F(IoAtomic, TemporaryPathIsHiddenSiblingKeepingExtension) {
  const std::string target = path("disparity.png");
  const std::string a = msstereo::temporaryPathFor(target);
  const std::string b = msstereo::temporaryPathFor(target);
  EXPECT_NE(a, b);
  const fs::path pa(a);
  EXPECT_EQ(pa.parent_path(), dir_);
  const std::string name = pa.filename().string();
  const std::string prefix = ".disparity.tmp-" + std::to_string(::getpid()) + "-";
  EXPECT_EQ(name.rfind(prefix, 0), 0u) << name;
  EXPECT_EQ(pa.extension(), ".png") << name;

  const std::string bare = fs::path(msstereo::temporaryPathFor(path("README"))).filename().string();
  EXPECT_EQ(bare.rfind(".README.tmp-", 0), 0u) << bare;
  EXPECT_THROW(msstereo::temporaryPathFor(dir_.string() + "/"), InputError);
}

TEST_F(IoAtomic, CommitReplacesTargetAndFailsWithoutTemporary) {
  writeBytes("old.txt", ascii("old"));
  writeBytes("new.tmp", ascii("new"));
  msstereo::commitFile(path("new.tmp"), path("old.txt"));
  EXPECT_EQ(readBytes("old.txt"), ascii("new"));
  EXPECT_EQ(listing(), std::set<std::string>{"old.txt"});
  const std::string msg =
      messageOf([&] { msstereo::commitFile(path("gone.tmp"), path("old.txt")); });
  EXPECT_NE(msg.find(path("old.txt")), std::string::npos) << msg;
}

TEST_F(IoAtomic, WriteTextReplacesExistingFileAndLeavesNoTemporary) {
  writeBytes("report.json", ascii("previous content that is longer"));
  msstereo::writeTextAtomic(path("report.json"), "{\"ok\": true}\n");
  EXPECT_EQ(readBytes("report.json"), ascii("{\"ok\": true}\n"));
  EXPECT_EQ(listing(), std::set<std::string>{"report.json"});
}

TEST_F(IoAtomic, WriteTextIntoMissingFolderThrows) {
  const std::string target = path("no/such/folder/x.txt");
  const std::string msg = messageOf([&] { msstereo::writeTextAtomic(target, "x"); });
  EXPECT_NE(msg.find(target), std::string::npos) << msg;
}

TEST_F(IoAtomic, FailedWriteRemovesTemporaryAndKeepsOldFile) {
  writeBytes("keep.bin", ascii("old"));
  std::string seen_tmp;
  EXPECT_THROW(msstereo::detail::writeViaTemporary(path("keep.bin"),
                                                   [&](const std::string& tmp) {
                                                     seen_tmp = tmp;
                                                     std::ofstream(tmp) << "partial";
                                                     throw InputError("simulated failure");
                                                   }),
               InputError);
  EXPECT_FALSE(seen_tmp.empty());
  EXPECT_FALSE(fs::exists(seen_tmp));
  EXPECT_EQ(readBytes("keep.bin"), ascii("old"));
  EXPECT_EQ(listing(), std::set<std::string>{"keep.bin"});
}

TEST_F(IoAtomic, WriteImageRoundTripsPngExactly) {
  cv::Mat img(3, 17, CV_8UC3);
  cv::randu(img, 0, 256);
  msstereo::writeImageAtomic(path("img.png"), img);
  const cv::Mat back = cv::imread(path("img.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_8UC3);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
  EXPECT_EQ(listing(), std::set<std::string>{"img.png"});
}

TEST_F(IoAtomic, WriteImageRejectsUnknownFormatAndEmptyImage) {
  const cv::Mat img(2, 2, CV_8UC1, cv::Scalar(3));
  std::string msg = messageOf([&] { msstereo::writeImageAtomic(path("x.nosuchformat"), img); });
  EXPECT_NE(msg.find(path("x.nosuchformat")), std::string::npos) << msg;
  msg = messageOf([&] { msstereo::writeImageAtomic(path("noext"), img); });
  EXPECT_NE(msg.find(path("noext")), std::string::npos) << msg;
  EXPECT_THROW(msstereo::writeImageAtomic(path("e.png"), cv::Mat()), InputError);
  EXPECT_TRUE(listing().empty());
}

// ---------------------------------------------------------------------------------------------
// readImageChecked

using IoReadImage = IoTest;

TEST_F(IoReadImage, MissingFileMessage) {
  const std::string p = path("rgb.png");
  EXPECT_EQ(messageOf([&] { msstereo::readImageChecked(p, "RGB image"); }),
            "RGB image '" + p + "': file not found");
}

TEST_F(IoReadImage, CorruptFileMessage) {
  writeBytes("nir.png", ascii("this is text, not a PNG"));
  const std::string p = path("nir.png");
  EXPECT_EQ(messageOf([&] { msstereo::readImageChecked(p, "NIR image"); }),
            "NIR image '" + p + "': cannot decode image");
}

TEST_F(IoReadImage, TruncatedPngThrows) {
  cv::Mat img(64, 64, CV_8UC3);
  cv::randu(img, 0, 256);
  ASSERT_TRUE(cv::imwrite(path("full.png"), img));
  auto bytes = readBytes("full.png");
  bytes.resize(bytes.size() / 2);
  writeBytes("half.png", bytes);
  const std::string msg = messageOf([&] { msstereo::readImageChecked(path("half.png"), "image"); });
  EXPECT_NE(msg.find(path("half.png")), std::string::npos) << msg;
}

TEST_F(IoReadImage, FolderIsNotAnImage) {
  const std::string msg = messageOf([&] { msstereo::readImageChecked(dir_.string(), "image"); });
  EXPECT_NE(msg.find(dir_.string()), std::string::npos) << msg;
}

TEST_F(IoReadImage, ReadsUnchangedDepthAndChannels) {
  cv::Mat img(5, 3, CV_16UC1);
  cv::randu(img, 0, 65536);
  ASSERT_TRUE(cv::imwrite(path("deep.png"), img));
  const cv::Mat back = msstereo::readImageChecked(path("deep.png"), "image");
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
}
