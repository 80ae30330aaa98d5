// libFuzzer harness: the OpenCV stereo calibration loader (loadStereoCalibration with its
// plausibility checks) and, for what it accepts, the rectifier built from it.
#include "fuzz_support.hpp"
#include "msstereo/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = msstereo::fuzz::inputFile(data, size, ".yaml");
  msstereo::fuzz::expectInputErrorOnly([&] {
    const msstereo::StereoCalibration c = msstereo::loadStereoCalibration(path, cv::Size(64, 48));
    // Maps are image-sized: only small ones are built, so one input stays fast.
    if (c.image_size.area() <= 256 * 256) msstereo::Rectifier::create(c, true);
  });
  return 0;
}
