// Images in: PNG through libpng (io/png_codec.hpp), every other format through OpenCV's
// imgcodecs, loaded only when such a file comes (io/opencv_codecs.hpp).
#include <cstdint>
#include <fstream>
#include <string>

#include "io/opencv_codecs.hpp"
#include "io/png_codec.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

cv::Mat readImageChecked(const std::string& path, const std::string& what) {
  requireRegularFile(path, what);  // a FIFO would block the decoder forever
  std::uint8_t signature[8] = {0};
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(what + " '" + path + "': cannot open file");
    in.read(reinterpret_cast<char*>(signature), sizeof signature);
    if (in.gcount() != sizeof signature) signature[0] = 0;  // too short for PNG
  }
  if (detail::hasPngSignature(signature, sizeof signature)) {
    // OpenCV's own bound is 2^30 pixels; 2 GiB of compressed data is far beyond it.
    const std::string bytes = readRegularFile(path, what, std::uintmax_t{1} << 31);
    return detail::decodePng(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(),
                             what, path);
  }
  const cv::Mat image = detail::readWithImgcodecs(path, what);
  if (image.empty()) throw InputError(what + " '" + path + "': cannot decode image");
  return image;
}

}  // namespace msstereo
