#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

void writeFloatTiff(const std::string& path, const cv::Mat& image) {
  const std::string what = "float TIFF file";
  if (image.empty() || image.type() != CV_32FC1) {
    throw InputError(
        what + " '" + path + "': can only write a non-empty CV_32FC1 image, got " +
        (image.empty() ? std::string("an empty image") : cv::typeToString(image.type())));
  }
  // Encoding as ".tif" explicitly (instead of trusting the path's extension) guarantees a TIFF
  // even for names like "ndvi.float"; compression 1 = none, readable by every TIFF tool.
  const std::vector<int> params = {cv::IMWRITE_TIFF_COMPRESSION, 1};
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(".tif", image, bytes, params);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(what + " '" + path + "': TIFF encoding failed");
  detail::writeBytesAtomic(path, bytes.data(), bytes.size(), what);
}

}  // namespace msstereo
