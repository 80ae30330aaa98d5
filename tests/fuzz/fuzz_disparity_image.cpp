// libFuzzer harness: the image disparity readers of eval (16-bit PNG as KITTI, float TIFF, 8-bit
// PNG) through readDisparityMap, and readDisparity16. The first byte picks the format, so one
// corpus covers all of them.
#include "fuzz_support.hpp"
#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool tiff = data[0] & 1;
  const std::string path = msstereo::fuzz::inputFile(data + 1, size - 1, tiff ? ".tiff" : ".png");
  msstereo::DisparityFileOptions options;
  options.zero_is_unknown = data[0] & 2;
  msstereo::fuzz::expectInputErrorOnly(
      [&] { msstereo::readDisparityMap(path, options, "ground-truth file"); });
  if (!tiff) msstereo::fuzz::expectInputErrorOnly([&] { msstereo::readDisparity16(path); });
  return 0;
}
