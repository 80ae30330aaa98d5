#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

namespace {

const char* const kWhat = "disparity file";

bool hostIsLittleEndian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

std::uint32_t byteSwap(std::uint32_t v) {
  return (v >> 24) | ((v >> 8) & 0x0000ff00u) | ((v << 8) & 0x00ff0000u) | (v << 24);
}

bool isSpace(char c) {
  return std::isspace(static_cast<unsigned char>(c)) != 0;
}

// Makes a header excerpt safe to print in an error message (binary files would otherwise dump
// control characters into the terminal).
std::string printable(const std::string& s) {
  std::string out;
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      static const char* const hex = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 0xf];
    }
  }
  return out;
}

class HeaderParser {
 public:
  // `bytes`: the start of the file (at least the whole header); `file_size`: the file's length.
  HeaderParser(const std::vector<char>& bytes, std::uint64_t file_size, const std::string& path,
               const std::string& what)
      : bytes_(bytes), file_size_(file_size), path_(path), what_(what) {}

  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(what_ + " '" + path_ + "': " + problem);
  }

  std::string token(const char* name) {
    while (pos_ < bytes_.size() && isSpace(bytes_[pos_])) ++pos_;
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !isSpace(bytes_[pos_]) && pos_ - start < 32) ++pos_;
    if (start == pos_) fail(std::string("header ends before the ") + name);
    return std::string(bytes_.data() + start, pos_ - start);
  }

  // Capped well below what would overflow width * height * 4 in 64 bits, and far above any real
  // image, so a corrupt header fails here rather than in an allocation.
  static constexpr long kMaxSide = 1L << 20;

  long positiveInt(const char* name) {
    const std::string t = token(name);
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (errno != 0 || *end != '\0' || v <= 0 || v > kMaxSide) {
      fail(std::string("bad ") + name + " '" + printable(t) + "' in header");
    }
    return v;
  }

  double scale() {
    const std::string t = token("scale");
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v) || v == 0.0) {
      fail("bad scale '" + printable(t) + "' in header (must be a non-zero number)");
    }
    return v;
  }

  // The format puts exactly one whitespace byte between the scale and the pixels, so skipping
  // "all whitespace" would eat pixel bytes that happen to look like spaces.
  std::size_t dataStart(std::size_t data_bytes) {
    if (pos_ >= bytes_.size() || !isSpace(bytes_[pos_])) fail("header is not terminated");
    ++pos_;
    // Tolerate a Windows line ending after the scale when the sizes show it was one.
    if (bytes_[pos_ - 1] == '\r' && pos_ < bytes_.size() && bytes_[pos_] == '\n' &&
        file_size_ - pos_ == data_bytes + 1) {
      ++pos_;
    }
    return pos_;
  }

  std::size_t pos() const { return pos_; }

 private:
  const std::vector<char>& bytes_;
  std::uint64_t file_size_;
  const std::string& path_;
  const std::string& what_;
  std::size_t pos_ = 0;
};

}  // namespace

cv::Mat readPfm(const std::string& path, const std::string& what) {
  // Only regular files: a FIFO would block and /dev/zero never ends.
  requireRegularFile(path, what);
  std::error_code ec;
  const std::uint64_t file_size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(what + " '" + path + "': cannot read its size");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(what + " '" + path + "': cannot open file");
  // The header is three tokens of at most 32 bytes each plus whitespace: read that much first,
  // then exactly the pixel bytes the header announces, never more.
  std::vector<char> bytes(static_cast<std::size_t>(std::min<std::uint64_t>(file_size, 256)));
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad() || static_cast<std::size_t>(in.gcount()) != bytes.size())
    throw InputError(what + " '" + path + "': read error");

  HeaderParser header(bytes, file_size, path, what);
  if (bytes.empty()) header.fail("not a PFM file (file is empty)");
  std::size_t magic_len = 0;
  while (magic_len < bytes.size() && magic_len < 8 && !isSpace(bytes[magic_len])) ++magic_len;
  const std::string magic(bytes.data(), magic_len);
  if (magic == "PF") header.fail("colour PFM ('PF') is not supported, only grayscale 'Pf'");
  if (magic != "Pf") header.fail("not a PFM file (header '" + printable(magic) + "')");
  header.token("magic");

  const long width = header.positiveInt("width");
  const long height = header.positiveInt("height");
  const double scale = header.scale();
  const std::uint64_t pixels = static_cast<std::uint64_t>(width) * height;
  const std::uint64_t data_bytes = pixels * sizeof(float);
  const std::size_t start = header.dataStart(data_bytes);
  const std::uint64_t available = file_size - start;
  if (available < data_bytes) {
    header.fail("truncated: " + std::to_string(width) + "x" + std::to_string(height) + " needs " +
                std::to_string(data_bytes) + " bytes of pixel data, file has " +
                std::to_string(available));
  }
  if (data_bytes > (std::uint64_t(1) << 31))
    header.fail(std::to_string(width) + "x" + std::to_string(height) +
                " is larger than the 2 GiB of pixel data accepted");
  bytes.resize(static_cast<std::size_t>(start + data_bytes));
  const std::size_t have = std::min<std::size_t>(bytes.size(), 256);
  if (bytes.size() > have) {
    in.read(bytes.data() + have, static_cast<std::streamsize>(bytes.size() - have));
    if (in.bad() || static_cast<std::size_t>(in.gcount()) != bytes.size() - have)
      header.fail("read error in the pixel data");
  }

  const bool swap = (scale < 0) != hostIsLittleEndian();
  cv::Mat out(static_cast<int>(height), static_cast<int>(width), CV_32FC1);
  const char* src = bytes.data() + start;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int file_row = 0; file_row < out.rows; ++file_row) {
    // Middlebury PFM stores the bottom image row first.
    float* dst = out.ptr<float>(out.rows - 1 - file_row);
    for (int x = 0; x < out.cols; ++x, src += sizeof(float)) {
      std::uint32_t raw = 0;
      std::memcpy(&raw, src, sizeof raw);
      if (swap) raw = byteSwap(raw);
      float v = 0.0f;
      std::memcpy(&v, &raw, sizeof v);
      dst[x] = std::isinf(v) ? nan : v;
    }
  }
  return out;
}

void writePfm(const std::string& path, const cv::Mat& disparity) {
  if (disparity.empty() || disparity.type() != CV_32FC1) {
    throw InputError(
        std::string(kWhat) + " '" + path + "': can only write a non-empty CV_32FC1 " +
        "disparity as PFM, got " +
        (disparity.empty() ? std::string("an empty image") : cv::typeToString(disparity.type())));
  }
  const std::string head =
      "Pf\n" + std::to_string(disparity.cols) + " " + std::to_string(disparity.rows) + "\n-1\n";
  std::vector<char> bytes(head.begin(), head.end());
  bytes.resize(head.size() + disparity.total() * sizeof(float));
  char* dst = bytes.data() + head.size();
  const bool swap = !hostIsLittleEndian();
  const float inf = std::numeric_limits<float>::infinity();
  for (int file_row = 0; file_row < disparity.rows; ++file_row) {
    const float* src = disparity.ptr<float>(disparity.rows - 1 - file_row);
    for (int x = 0; x < disparity.cols; ++x, dst += sizeof(float)) {
      // Middlebury tools read +inf as "unknown"; NaN is not understood by all of them.
      const float v = std::isnan(src[x]) ? inf : src[x];
      std::uint32_t raw = 0;
      std::memcpy(&raw, &v, sizeof raw);
      if (swap) raw = byteSwap(raw);
      std::memcpy(dst, &raw, sizeof raw);
    }
  }
  detail::writeBytesAtomic(path, bytes.data(), bytes.size(), kWhat);
}

}  // namespace msstereo
