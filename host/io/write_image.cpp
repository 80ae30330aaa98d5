#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

void writeImageAtomic(const std::string& path, const cv::Mat& image) {
  const std::string what = "image file";
  if (image.empty()) {
    throw InputError(what + " '" + path + "': nothing to write (empty image)");
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) {
    throw InputError(what + " '" + path + "': no file extension to choose the image format from");
  }
  // Encoding to memory first means a bad format or type is reported before any file exists.
  std::vector<uchar> bytes;
  bool ok = false;
  std::string reason;
  try {
    ok = cv::imencode(ext, image, bytes);
  } catch (const cv::Exception& e) {
    reason = std::string(" (") + e.err + ")";
  }
  if (!ok) {
    throw InputError(what + " '" + path + "': cannot encode a " + cv::typeToString(image.type()) +
                     " image as '" + ext + "'" + reason);
  }
  detail::writeBytesAtomic(path, bytes.data(), bytes.size(), what);
}

}  // namespace msstereo
