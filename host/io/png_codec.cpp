// PNG decoding and encoding with libpng, mirroring what OpenCV's imgcodecs does for
// IMREAD_UNCHANGED and for imencode without parameters (tests/test_png_codec.cpp compares both,
// pixel by pixel and byte by byte). libpng reports errors by longjmp: each step that can fail runs
// in its own function whose locals are all trivial, so no C++ destructor is ever skipped.
#include "io/png_codec.hpp"

#include <png.h>
#include <zlib.h>

#include <cstdio>
#include <cstring>

#include "msstereo/types.hpp"

namespace msstereo::detail {
namespace {

// OpenCV's own bound (CV_IO_MAX_IMAGE_PIXELS): a header asking for more is refused before any
// allocation, so a hostile file cannot make us allocate gigabytes.
constexpr double kMaxPixels = double(1 << 30);

struct Stream {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0, pos = 0;
  std::vector<std::uint8_t>* out = nullptr;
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

void writeBytes(png_structp png, png_bytep data, png_size_t n) {
  auto* s = static_cast<Stream*>(png_get_io_ptr(png));
  bool failed = false;
  try {
    s->out->insert(s->out->end(), data, data + n);
  } catch (...) {  // no exception may cross libpng's C frames
    failed = true;
  }
  if (failed) png_error(png, "out of memory");
}

void flushNothing(png_structp) {}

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
  if (h->bit_depth == 16) {
    const std::uint16_t one = 1;
    if (*reinterpret_cast<const std::uint8_t*>(&one) == 1) png_set_swap(png);
  }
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

bool writeImage(png_structp png, png_infop info, const cv::Mat* image, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  const int channels = image->channels();
  png_set_IHDR(png, info, static_cast<png_uint_32>(image->cols),
               static_cast<png_uint_32>(image->rows), image->depth() == CV_8U ? 8 : 16,
               channels == 1   ? PNG_COLOR_TYPE_GRAY
               : channels == 3 ? PNG_COLOR_TYPE_RGB
                               : PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // OpenCV's default for speed: one cheap filter instead of libpng's per-row search, and the
  // fastest zlib level with run-length matching.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, Z_BEST_SPEED);
  png_set_compression_strategy(png, Z_RLE);
  png_write_info(png, info);
  png_set_bgr(png);
  if (image->depth() == CV_16U) {
    const std::uint16_t one = 1;
    if (*reinterpret_cast<const std::uint8_t*>(&one) == 1) png_set_swap(png);
  }
  png_write_image(png, rows);
  png_write_end(png, info);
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

std::vector<std::uint8_t> encodePng(const cv::Mat& image, const std::string& what,
                                    const std::string& path) {
  const int depth = image.depth(), channels = image.channels();
  if (image.empty() || (depth != CV_8U && depth != CV_16U) ||
      (channels != 1 && channels != 3 && channels != 4)) {
    throw InputError(what + " '" + path + "': cannot encode a " +
                     (image.empty() ? std::string("empty") : cv::typeToString(image.type())) +
                     " image as '.png' (8- or 16-bit, 1, 3 or 4 channels)");
  }
  std::vector<std::uint8_t> out;
  out.reserve(image.total() * image.elemSize() / 2 + 1024);
  Stream s;
  s.out = &out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &s, onError, onWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw InputError(what + " '" + path + "': PNG encoding failed (out of memory)");
  }
  png_set_write_fn(png, &s, writeBytes, flushNothing);
  std::vector<png_bytep> rows(image.rows);
  // libpng only reads the rows (png_set_bgr / png_set_swap work on its own row copy).
  for (int y = 0; y < image.rows; ++y) rows[y] = const_cast<png_bytep>(image.ptr<png_byte>(y));
  const bool ok = writeImage(png, info, &image, rows.data());
  png_destroy_write_struct(&png, &info);
  if (!ok) throw InputError(what + " '" + path + "': PNG encoding failed" + reasonOf(s));
  return out;
}

}  // namespace msstereo::detail
