// PNG decoding with libpng, mirroring what OpenCV's imgcodecs does for IMREAD_UNCHANGED; encoding
// with libdeflate into PNG chunks we write ourselves (tests/test_image_codecs.cpp compares both
// with OpenCV, pixel by pixel). libpng reports errors by longjmp: each step that can fail runs in
// its own function whose locals are all trivial, so no C++ destructor is ever skipped.
#include "io/png_codec.hpp"

#include <libdeflate.h>
#include <png.h>

#include <cstdio>
#include <cstring>
#include <memory>

#include "msstereo/types.hpp"

namespace msstereo::detail {
namespace {

// OpenCV's own bound (CV_IO_MAX_IMAGE_PIXELS): a header asking for more is refused before any
// allocation, so a hostile file cannot make us allocate gigabytes.
constexpr double kMaxPixels = double(1 << 30);

// libdeflate's fastest level: 1.4-2x zlib level 1 with its run-length strategy (OpenCV's
// default) on our pictures, and smaller files but for the 16-bit disparity (README, "Start-up
// without imgcodecs and pcl_io").
constexpr int kDeflateLevel = 1;

constexpr bool kLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

struct Stream {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0, pos = 0;
  char error[256] = {0};
};

void onError(png_structp png, png_const_charp message) {
  auto* s = static_cast<Stream*>(png_get_error_ptr(png));
  std::snprintf(s->error, sizeof s->error, "%s", message ? message : "libpng error");
  png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}  // as OpenCV: warnings are not errors

void readBytes(png_structp png, png_bytep out, png_size_t n) {
  auto* s = static_cast<Stream*>(png_get_io_ptr(png));
  if (n > s->size - s->pos) png_error(png, "truncated data");
  std::memcpy(out, s->data + s->pos, n);
  s->pos += n;
}

struct Header {
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0, type = -1;
};

// IHDR and the chunks before the image data; the Mat type cv::imread would give.
bool readHeader(png_structp png, png_infop info, Header* h) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  png_get_IHDR(png, info, &h->width, &h->height, &h->bit_depth, &h->color_type, nullptr, nullptr,
               nullptr);
  int channels = 1;
  if (h->color_type == PNG_COLOR_TYPE_RGB || h->color_type == PNG_COLOR_TYPE_PALETTE) {
    png_bytep trans = nullptr;
    int num_trans = 0;
    png_color_16p trans_values = nullptr;
    png_get_tRNS(png, info, &trans, &num_trans, &trans_values);
    channels = num_trans > 0 ? 4 : 3;
  } else if (h->color_type == PNG_COLOR_TYPE_GRAY_ALPHA ||
             h->color_type == PNG_COLOR_TYPE_RGB_ALPHA) {
    channels = 4;
  }
  h->type = CV_MAKETYPE(h->bit_depth == 16 ? CV_16U : CV_8U, channels);
  return true;
}

// The transforms OpenCV sets for IMREAD_UNCHANGED, then every row.
bool readRows(png_structp png, png_infop info, const Header* h, int channels, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  if (h->bit_depth == 16 && kLittleEndian) png_set_swap(png);  // PNG stores big-endian
  if (channels < 4)
    png_set_strip_alpha(png);
  else
    png_set_tRNS_to_alpha(png);
  if (h->color_type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  const bool colour_file = (h->color_type & PNG_COLOR_MASK_COLOR) != 0;
  if (!colour_file && h->bit_depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (colour_file && channels > 1)
    png_set_bgr(png);
  else if (channels > 1)
    png_set_gray_to_rgb(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

std::string reasonOf(const Stream& s) {
  return s.error[0] ? std::string(" (") + s.error + ")" : std::string();
}

}  // namespace

bool hasPngSignature(const std::uint8_t* data, std::size_t size) {
  return size >= 8 && png_sig_cmp(const_cast<png_bytep>(data), 0, 8) == 0;
}

cv::Mat decodePng(const std::uint8_t* data, std::size_t size, const std::string& what,
                  const std::string& path) {
  const std::string prefix = what + " '" + path + "': cannot decode image";
  if (!hasPngSignature(data, size)) throw InputError(prefix + " (not a PNG file)");
  Stream s;
  s.data = data;
  s.size = size;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &s, onError, onWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    throw InputError(prefix + " (out of memory)");
  }
  png_set_read_fn(png, &s, readBytes);
  Header h;
  if (!readHeader(png, info, &h)) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(prefix + reasonOf(s));
  }
  if (double(h.width) * double(h.height) > kMaxPixels || h.width == 0 || h.height == 0) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(prefix + " (" + std::to_string(h.width) + "x" + std::to_string(h.height) +
                     " pixels: not a size we read)");
  }
  cv::Mat image;
  std::vector<png_bytep> rows;
  try {
    image.create(static_cast<int>(h.height), static_cast<int>(h.width), h.type);
    rows.resize(h.height);
  } catch (...) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError(prefix + " (out of memory)");
  }
  for (int y = 0; y < image.rows; ++y) rows[y] = image.ptr<png_byte>(y);
  const bool ok = readRows(png, info, &h, image.channels(), rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) throw InputError(prefix + reasonOf(s));
  return image;
}

namespace {

void putBigEndian32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  const std::uint8_t b[4] = {std::uint8_t(v >> 24), std::uint8_t(v >> 16), std::uint8_t(v >> 8),
                             std::uint8_t(v)};
  out.insert(out.end(), b, b + 4);
}

// Length, type, data, CRC of type and data.
void putChunk(std::vector<std::uint8_t>& out, const char type[5], const std::uint8_t* data,
              std::size_t size) {
  putBigEndian32(out, static_cast<std::uint32_t>(size));
  const std::size_t crc_from = out.size();
  out.insert(out.end(), type, type + 4);
  if (size) out.insert(out.end(), data, data + size);
  putBigEndian32(out, libdeflate_crc32(0, out.data() + crc_from, out.size() - crc_from));
}

// PNG's byte order of one row (RGB(A), 16-bit big-endian), then the row filter: Sub (each byte
// minus the byte one pixel to its left, the first pixel as it is), Up (each byte minus the byte
// above it, kept in `above` in PNG order; zeros above the first row) or None.
template <typename T, int kChannels>
void filterRow(const T* src, int cols, PngFilter filter, std::uint8_t* above, std::uint8_t* out) {
  constexpr int kBpp = kChannels * int(sizeof(T));
  std::uint8_t* const raw = out;  // written in PNG order first, then differenced
  for (int x = 0; x < cols; ++x) {
    const T* p = src + x * kChannels;
    std::uint8_t* o = raw + x * kBpp;
    for (int c = 0; c < kChannels; ++c) {
      // BGR(A) -> RGB(A): channels 0 and 2 swap places.
      const int from = (kChannels >= 3 && c < 3) ? 2 - c : c;
      const T v = p[from];
      if constexpr (sizeof(T) == 1) {
        o[c] = v;
      } else {
        o[2 * c] = std::uint8_t(v >> 8);
        o[2 * c + 1] = std::uint8_t(v);
      }
    }
  }
  const int n = cols * kBpp;
  if (filter == PngFilter::kSub) {
    for (int i = n - 1; i >= kBpp; --i) raw[i] = std::uint8_t(raw[i] - raw[i - kBpp]);
  } else if (filter == PngFilter::kUp) {
    for (int i = 0; i < n; ++i) {
      const std::uint8_t v = raw[i];
      raw[i] = std::uint8_t(v - above[i]);
      above[i] = v;
    }
  }
}

template <typename T, int kChannels>
void filterRows(const cv::Mat& image, PngFilter filter, std::vector<std::uint8_t>& rows) {
  const std::size_t row_bytes = std::size_t(image.cols) * kChannels * sizeof(T);
  const std::size_t stride = 1 + row_bytes;
  std::vector<std::uint8_t> above(filter == PngFilter::kUp ? row_bytes : 0, 0);
  for (int y = 0; y < image.rows; ++y) {
    std::uint8_t* out = rows.data() + y * stride;
    out[0] = static_cast<std::uint8_t>(filter);
    filterRow<T, kChannels>(image.ptr<T>(y), image.cols, filter, above.data(), out + 1);
  }
}

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

}  // namespace

std::vector<std::uint8_t> encodePng(const cv::Mat& image, const std::string& what,
                                    const std::string& path, PngFilter filter) {
  const int depth = image.depth(), channels = image.channels();
  if (image.empty() || (depth != CV_8U && depth != CV_16U) ||
      (channels != 1 && channels != 3 && channels != 4)) {
    throw InputError(what + " '" + path + "': cannot encode a " +
                     (image.empty() ? std::string("empty") : cv::typeToString(image.type())) +
                     " image as '.png' (8- or 16-bit, 1, 3 or 4 channels)");
  }
  const std::size_t stride = 1 + std::size_t(image.cols) * image.elemSize();
  std::vector<std::uint8_t> rows(stride * image.rows);
  switch (image.type()) {
    case CV_8UC1:
      filterRows<std::uint8_t, 1>(image, filter, rows);
      break;
    case CV_8UC3:
      filterRows<std::uint8_t, 3>(image, filter, rows);
      break;
    case CV_8UC4:
      filterRows<std::uint8_t, 4>(image, filter, rows);
      break;
    case CV_16UC1:
      filterRows<std::uint16_t, 1>(image, filter, rows);
      break;
    case CV_16UC3:
      filterRows<std::uint16_t, 3>(image, filter, rows);
      break;
    default:
      filterRows<std::uint16_t, 4>(image, filter, rows);
      break;
  }
  // One compressor per thread (the writers run side by side), kept: allocating one costs more
  // than compressing a small image.
  thread_local std::unique_ptr<libdeflate_compressor, CompressorDeleter> compressor(
      libdeflate_alloc_compressor(kDeflateLevel));
  if (!compressor) throw InputError(what + " '" + path + "': PNG encoding failed (out of memory)");
  std::vector<std::uint8_t> idat(libdeflate_zlib_compress_bound(compressor.get(), rows.size()));
  const std::size_t compressed = libdeflate_zlib_compress(compressor.get(), rows.data(),
                                                          rows.size(), idat.data(), idat.size());
  if (compressed == 0) throw InputError(what + " '" + path + "': PNG encoding failed");
  std::vector<std::uint8_t> out;
  out.reserve(compressed + 64);
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  out.insert(out.end(), kSignature, kSignature + 8);
  std::vector<std::uint8_t> ihdr;
  putBigEndian32(ihdr, static_cast<std::uint32_t>(image.cols));
  putBigEndian32(ihdr, static_cast<std::uint32_t>(image.rows));
  ihdr.push_back(depth == CV_8U ? 8 : 16);
  ihdr.push_back(channels == 1 ? 0 : channels == 3 ? 2 : 6);  // gray, RGB, RGBA
  ihdr.push_back(0);                                          // deflate
  ihdr.push_back(0);  // filter method 0: each row names its filter
  ihdr.push_back(0);  // not interlaced
  putChunk(out, "IHDR", ihdr.data(), ihdr.size());
  putChunk(out, "IDAT", idat.data(), compressed);
  putChunk(out, "IEND", nullptr, 0);
  return out;
}

}  // namespace msstereo::detail
