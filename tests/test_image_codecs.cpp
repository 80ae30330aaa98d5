// msstereo::io's own image codecs against OpenCV's imgcodecs: PNG decoding (every colour type,
// bit depth, tRNS and interlacing libpng can write) and encoding (pixels and size), the
// hand-written float TIFF, the imgcodecs plugin for the other formats, and the CLI's start without
// imgcodecs.
#include <gtest/gtest.h>
#include <libdeflate.h>
#include <png.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "io/png_codec.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using msstereo::InputError;

namespace {

using Bytes = std::vector<std::uint8_t>;

void expectSameImage(const cv::Mat& expected, const cv::Mat& actual, const std::string& what) {
  ASSERT_EQ(actual.type(), expected.type()) << what;
  ASSERT_EQ(actual.size(), expected.size()) << what;
  const std::size_t row_bytes = expected.cols * expected.elemSize();
  for (int y = 0; y < expected.rows; ++y)
    ASSERT_EQ(std::memcmp(expected.ptr(y), actual.ptr(y), row_bytes), 0) << what << ", row " << y;
}

cv::Mat randomImage(int rows, int cols, int type, std::mt19937& rng) {
  cv::Mat m(rows, cols, type);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int y = 0; y < rows; ++y) {
    auto* p = m.ptr<std::uint8_t>(y);
    for (std::size_t i = 0; i < cols * m.elemSize(); ++i)
      p[i] = static_cast<std::uint8_t>(byte(rng));
  }
  // Runs of equal pixels too, so the run-length matching has something to do.
  m(cv::Rect(0, 0, cols / 2, rows / 3)).setTo(cv::Scalar::all(7));
  return m;
}

// The filter type byte of a PNG's first row, with libdeflate (our files: one IDAT chunk after
// the 8-byte signature and the 25-byte IHDR chunk).
int filterOfFirstRow(const Bytes& png) {
  const std::size_t idat_length =
      std::size_t(png[33]) << 24 | std::size_t(png[34]) << 16 | std::size_t(png[35]) << 8 | png[36];
  std::vector<std::uint8_t> raw(1 << 20);
  std::size_t made = 0;
  libdeflate_decompressor* d = libdeflate_alloc_decompressor();
  libdeflate_zlib_decompress(d, png.data() + 41, idat_length, raw.data(), raw.size(), &made);
  libdeflate_free_decompressor(d);
  return made > 0 ? raw[0] : -1;
}

cv::Mat decode(const Bytes& bytes) {
  return msstereo::detail::decodePng(bytes.data(), bytes.size(), "test image", "memory.png");
}

// A PNG written by libpng itself with any colour type, bit depth, palette, tRNS and interlacing:
// the kinds OpenCV's encoder never writes but cameras and other tools do.
struct PngKind {
  int color_type, bit_depth;
  bool trns, interlaced;
};

void appendBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<Bytes*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}

Bytes craftPng(const PngKind& k, int w, int h, std::mt19937& rng) {
  Bytes out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return {};
  }
  png_set_write_fn(png, &out, appendBytes, nullptr);
  png_set_IHDR(png, info, w, h, k.bit_depth, k.color_type,
               k.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  std::uniform_int_distribution<int> byte(0, 255);
  png_color palette[256];
  png_byte alphas[256];
  const int entries = 1 << std::min(k.bit_depth, 8);
  if (k.color_type == PNG_COLOR_TYPE_PALETTE) {
    for (int i = 0; i < entries; ++i)
      palette[i] = {png_byte(byte(rng)), png_byte(byte(rng)), png_byte(byte(rng))};
    png_set_PLTE(png, info, palette, entries);
  }
  if (k.trns) {
    if (k.color_type == PNG_COLOR_TYPE_PALETTE) {
      for (int i = 0; i < entries; ++i) alphas[i] = png_byte(byte(rng));
      png_set_tRNS(png, info, alphas, entries, nullptr);
    } else {
      png_color_16 key{};
      key.red = key.green = key.blue = key.gray = 1;
      png_set_tRNS(png, info, nullptr, 0, &key);
    }
  }
  png_write_info(png, info);
  const int channels = png_get_channels(png, info);
  const std::size_t row_bytes = (std::size_t(w) * channels * k.bit_depth + 7) / 8;
  std::vector<Bytes> rows(h, Bytes(row_bytes));
  std::vector<png_bytep> ptrs(h);
  for (int y = 0; y < h; ++y) {
    for (auto& b : rows[y]) b = static_cast<std::uint8_t>(byte(rng));
    ptrs[y] = rows[y].data();
  }
  png_write_image(png, ptrs.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

class ImageCodecs : public msstereo::test::TempDirTest {};

TEST_F(ImageCodecs, PngEncodingDecodesBackExactlyWithOursAndOpenCvs) {
  std::mt19937 rng(11);
  for (const int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3, CV_16UC4}) {
    for (const cv::Size size :
         {cv::Size(1, 1), cv::Size(2, 3), cv::Size(37, 23), cv::Size(301, 117)}) {
      const cv::Mat image = randomImage(size.height, size.width, type, rng);
      const std::string what = cv::typeToString(type) + " " + std::to_string(size.width) + "x" +
                               std::to_string(size.height);
      for (const msstereo::PngFilter filter :
           {msstereo::PngFilter::kNone, msstereo::PngFilter::kSub, msstereo::PngFilter::kUp}) {
        const std::string how = what + ", filter " + std::to_string(int(filter));
        const Bytes ours = msstereo::detail::encodePng(image, "test image", "memory.png", filter);
        expectSameImage(image, decode(ours), how + ", ours back");
        expectSameImage(image, cv::imdecode(ours, cv::IMREAD_UNCHANGED), how + ", OpenCV back");
        // The rows name the filter asked for (IDAT starts at byte 41: signature and IHDR).
        ASSERT_GT(ours.size(), 43u);
        EXPECT_EQ(filterOfFirstRow(ours), int(filter)) << how;
      }
    }
  }
  // A view into a larger image (rows not contiguous) is encoded from its own pixels.
  const cv::Mat big = randomImage(64, 80, CV_8UC3, rng);
  const cv::Mat view = big(cv::Rect(3, 5, 41, 29));
  expectSameImage(view, decode(msstereo::detail::encodePng(view, "t", "view.png")), "view");
}

TEST_F(ImageCodecs, PngFilesOfRealImagesAreNoLargerThanOpenCvs) {
  // The faster compressor must not cost the files their size: within 10 % of OpenCV's default
  // on real pictures of every kind we write (photo, colour map, 16-bit disparity, gray).
  const fs::path data(MSSTEREO_DATA_DIR);
  cv::Mat photo =
      cv::imread((data / "xspectral-middlebury/art/rgb.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(photo.empty());
  cv::Mat gray, wide, colours;
  cv::cvtColor(photo, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(wide, CV_16UC1, 97.0);  // a smooth 16-bit image, as disparity16.png
  cv::applyColorMap(gray, colours, cv::COLORMAP_TURBO);
  for (const cv::Mat& image : {photo, gray, wide, colours}) {
    const Bytes ours = msstereo::detail::encodePng(image, "t", "real.png");
    std::vector<uchar> opencv;
    ASSERT_TRUE(cv::imencode(".png", image, opencv));
    EXPECT_LE(double(ours.size()), 1.1 * double(opencv.size())) << cv::typeToString(image.type());
    expectSameImage(image, cv::imdecode(ours, cv::IMREAD_UNCHANGED), "real");
  }
}

TEST_F(ImageCodecs, PngDecodingEqualsOpenCvForEveryKindOfFile) {
  std::mt19937 rng(5);
  std::vector<PngKind> kinds;
  for (const int depth : {1, 2, 4, 8, 16}) {
    kinds.push_back({PNG_COLOR_TYPE_GRAY, depth, false, false});
    kinds.push_back({PNG_COLOR_TYPE_GRAY, depth, true, true});
    if (depth <= 8) {
      kinds.push_back({PNG_COLOR_TYPE_PALETTE, depth, false, false});
      kinds.push_back({PNG_COLOR_TYPE_PALETTE, depth, true, true});
    }
    if (depth >= 8) {
      for (const int ct :
           {PNG_COLOR_TYPE_RGB, PNG_COLOR_TYPE_RGB_ALPHA, PNG_COLOR_TYPE_GRAY_ALPHA}) {
        kinds.push_back({ct, depth, false, false});
        kinds.push_back({ct, depth, ct == PNG_COLOR_TYPE_RGB, true});
      }
    }
  }
  for (const PngKind& k : kinds) {
    const Bytes file = craftPng(k, 29, 13, rng);
    const std::string what = "colour type " + std::to_string(k.color_type) + ", " +
                             std::to_string(k.bit_depth) + " bit" + (k.trns ? ", tRNS" : "") +
                             (k.interlaced ? ", interlaced" : "");
    ASSERT_FALSE(file.empty()) << what;
    const cv::Mat expected = cv::imdecode(file, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(expected.empty()) << what;
    expectSameImage(expected, decode(file), what);
  }
}

TEST_F(ImageCodecs, RealImagesReadAsOpenCvReadsThem) {
  // Every PNG of the shared data through our decoder, and a TIFF and a JPEG through the plugin.
  std::vector<std::string> files;
  const fs::path data(MSSTEREO_DATA_DIR);
  ASSERT_TRUE(fs::is_directory(data)) << data;
  for (const auto& e : fs::recursive_directory_iterator(data))
    if (e.is_regular_file() && e.path().extension() == ".png") files.push_back(e.path().string());
  ASSERT_GE(files.size(), 50u);
  files.push_back((data / "middlebury/cones-lr/left_rgb.tif").string());
  files.push_back((data / "rgbnir-aligned/epfl-country-0001/0001_nir.tiff").string());
  files.push_back((data / "multispectral/micasense-rededge/IMG_0000_1.tif").string());
  for (const auto& e : fs::directory_iterator(data / "calibration/acircles-stereo/save_image")) {
    if (e.path().extension() == ".jpg") {
      files.push_back(e.path().string());
      break;
    }
  }
  for (const std::string& f : files) {
    const cv::Mat expected = cv::imread(f, cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(expected.empty()) << f;
    expectSameImage(expected, msstereo::readImageChecked(f, "image"), f);
  }
}

TEST_F(ImageCodecs, BadPngDataIsRefusedNamingTheFile) {
  std::mt19937 rng(3);
  const cv::Mat image = randomImage(40, 50, CV_8UC3, rng);
  const Bytes good = msstereo::detail::encodePng(image, "t", "good.png");
  auto expectRefused = [&](const Bytes& bytes, const std::string& why) {
    const std::string file = path("bad.png");
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    try {
      msstereo::readImageChecked(file, "RGB image");
      ADD_FAILURE() << why << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("RGB image '" + file + "': cannot decode image"),
                std::string::npos)
          << why << ": " << e.what();
    }
  };
  for (const std::size_t cut :
       {std::size_t(8), std::size_t(20), std::size_t(33), good.size() / 2, good.size() - 13})
    expectRefused(Bytes(good.begin(), good.begin() + cut), "cut at " + std::to_string(cut));
  Bytes flipped = good;
  flipped[good.size() / 2] ^= 0x55;  // inside the image data: a CRC or zlib error
  expectRefused(flipped, "a flipped byte");
  Bytes huge = good;
  huge[16] = 0x7F;  // width 2^31 - something: more pixels than any image we read
  expectRefused(huge, "a huge width");
  expectRefused(Bytes{'n', 'o', 't', ' ', 'P', 'N', 'G', '!', '!'}, "not an image");
}

TEST_F(ImageCodecs, OtherFormatsAreWrittenThroughThePlugin) {
  std::mt19937 rng(9);
  const cv::Mat image = randomImage(31, 45, CV_8UC3, rng);
  msstereo::writeImageAtomic(path("a.bmp"), image);  // lossless: compared exactly
  expectSameImage(image, cv::imread(path("a.bmp"), cv::IMREAD_UNCHANGED), "bmp");
  expectSameImage(image, msstereo::readImageChecked(path("a.bmp"), "image"), "bmp ours");
  msstereo::writeImageAtomic(path("b.PNG"), image);
  expectSameImage(image, cv::imread(path("b.PNG"), cv::IMREAD_UNCHANGED), "PNG");
  try {
    msstereo::writeImageAtomic(path("c.notaformat"), image);
    ADD_FAILURE() << "no error for an unknown extension";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path("c.notaformat")), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path("c.notaformat")));
  EXPECT_THROW(msstereo::writeImageAtomic(path("d.png"), cv::Mat(4, 4, CV_32FC1)), InputError);
  EXPECT_FALSE(fs::exists(path("d.png")));
}

TEST_F(ImageCodecs, FloatTiffReadsBackBitForBit) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> v(-1.f, 1.f);
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(333, 17), cv::Size(64, 257)}) {
    cv::Mat image(size, CV_32FC1);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) image.at<float>(y, x) = v(rng);
    image.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
    if (size.area() > 2) {
      image.at<float>(size.height - 1, size.width - 1) = std::numeric_limits<float>::infinity();
      image.at<float>(size.height / 2, size.width / 2) = -0.f;
    }
    const std::string file = path("f.tiff");
    msstereo::writeFloatTiff(file, image);
    expectSameImage(image, cv::imread(file, cv::IMREAD_UNCHANGED),
                    "float TIFF " + std::to_string(size.width) + "x" + std::to_string(size.height));
  }
}

TEST(CliStart, LoadsNeitherImgcodecsNorPclIo) {
  // The two stacks that made every start 0.14 s slower (GDAL behind imgcodecs, VTK behind pcl_io):
  // neither may come back into the CLI's link.
  FILE* pipe = ::popen(("ldd " + msstereo::test::shellQuote(MSSTEREO_CLI) + " 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string libs;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe)) libs += buf;
  ASSERT_EQ(::pclose(pipe), 0) << libs;
  EXPECT_NE(libs.find("libmsstereo_io"), std::string::npos) << libs;
  EXPECT_EQ(libs.find("libopencv_imgcodecs"), std::string::npos) << libs;
  EXPECT_EQ(libs.find("libpcl_io"), std::string::npos) << libs;
  EXPECT_EQ(libs.find("libgdal"), std::string::npos) << libs;
}

}  // namespace
