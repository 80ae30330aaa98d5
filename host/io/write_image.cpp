#include <filesystem>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "io/opencv_codecs.hpp"
#include "io/png_codec.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

void writeImageAtomic(const std::string& path, const cv::Mat& image, PngFilter filter) {
  const std::string what = "image file";
  if (image.empty()) {
    throw InputError(what + " '" + path + "': nothing to write (empty image)");
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) {
    throw InputError(what + " '" + path + "': no file extension to choose the image format from");
  }
  // Encoding to memory first means a bad format or type is reported before any file exists.
  std::vector<unsigned char> bytes;
  if (ext == ".png" || ext == ".PNG") {
    bytes = detail::encodePng(image, what, path, filter);
  } else {
    std::string reason;
    if (!detail::encodeWithImgcodecs(ext, image, {}, bytes, reason, what, path)) {
      throw InputError(what + " '" + path + "': cannot encode a " + cv::typeToString(image.type()) +
                       " image as '" + ext + "'" +
                       (reason.empty() ? std::string() : " (" + reason + ")"));
    }
  }
  detail::writeBytesAtomic(path, bytes.data(), bytes.size(), what);
}

void writeImageAtomic(const std::string& path, const cv::Mat& image) {
  writeImageAtomic(path, image, PngFilter::kUp);
}

}  // namespace msstereo
