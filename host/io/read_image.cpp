#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

cv::Mat readImageChecked(const std::string& path, const std::string& what) {
  requireRegularFile(path, what);  // a FIFO would block imread forever
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    // Some decoders throw on truncated data instead of returning an empty Mat; both mean the same
    // to the caller.
    image.release();
  }
  if (image.empty()) {
    throw InputError(what + " '" + path + "': cannot decode image");
  }
  return image;
}

}  // namespace msstereo
