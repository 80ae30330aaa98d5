// A baseline TIFF of one float32 sample per pixel, written by hand: one uncompressed strip after
// the 8-byte header, then the one IFD. Every TIFF reader takes it (libtiff, OpenCV, GDAL,
// tifffile), and it needs neither imgcodecs nor libtiff (io/png_codec.hpp says why).
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

// Host byte order, declared in the header ("II" little-, "MM" big-endian).
template <typename T>
void put(std::vector<std::uint8_t>& out, T v) {
  std::uint8_t b[sizeof v];
  std::memcpy(b, &v, sizeof v);
  out.insert(out.end(), b, b + sizeof v);
}

enum : std::uint16_t { kShort = 3, kLong = 4 };

void entry(std::vector<std::uint8_t>& out, std::uint16_t tag, std::uint16_t type,
           std::uint32_t value) {
  put(out, tag);
  put(out, type);
  put<std::uint32_t>(out, 1);
  if (type == kShort) {  // left-justified in the 4-byte field
    put(out, static_cast<std::uint16_t>(value));
    put<std::uint16_t>(out, 0);
  } else {
    put(out, value);
  }
}

}  // namespace

void writeFloatTiff(const std::string& path, const cv::Mat& image) {
  const std::string what = "float TIFF file";
  if (image.empty() || image.type() != CV_32FC1) {
    throw InputError(
        what + " '" + path + "': can only write a non-empty CV_32FC1 image, got " +
        (image.empty() ? std::string("an empty image") : cv::typeToString(image.type())));
  }
  const std::uint64_t data_bytes = std::uint64_t{4} * image.cols * image.rows;
  if (data_bytes > 0xFFFF0000u)
    throw InputError(what + " '" + path + "': " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) + " is too large for one TIFF strip");
  const std::uint32_t data_offset = 8;
  std::vector<std::uint8_t> out;
  out.reserve(data_bytes + 200);
  constexpr char kOrder = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ ? 'I' : 'M';
  out.push_back(kOrder);
  out.push_back(kOrder);
  put<std::uint16_t>(out, 42);
  put(out, static_cast<std::uint32_t>(data_offset + data_bytes));  // the IFD, after the strip
  for (int y = 0; y < image.rows; ++y) {
    const auto* row = image.ptr<std::uint8_t>(y);
    out.insert(out.end(), row, row + 4 * image.cols);
  }
  const auto w = static_cast<std::uint32_t>(image.cols), h = static_cast<std::uint32_t>(image.rows);
  put<std::uint16_t>(out, 11);          // entries, in ascending tag order as TIFF 6.0 requires
  entry(out, 256, kLong, w);            // ImageWidth
  entry(out, 257, kLong, h);            // ImageLength
  entry(out, 258, kShort, 32);          // BitsPerSample
  entry(out, 259, kShort, 1);           // Compression: none
  entry(out, 262, kShort, 1);           // PhotometricInterpretation: BlackIsZero
  entry(out, 273, kLong, data_offset);  // StripOffsets
  entry(out, 277, kShort, 1);           // SamplesPerPixel
  entry(out, 278, kLong, h);            // RowsPerStrip: one strip
  entry(out, 279, kLong, static_cast<std::uint32_t>(data_bytes));  // StripByteCounts
  entry(out, 284, kShort, 1);  // PlanarConfiguration: contiguous
  entry(out, 339, kShort, 3);  // SampleFormat: IEEE floating point
  put<std::uint32_t>(out, 0);  // no next IFD
  detail::writeBytesAtomic(path, out.data(), out.size(), what);
}

}  // namespace msstereo
