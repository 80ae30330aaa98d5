// libFuzzer harness: the sparse correspondence file (readPointMatches) and scoring it against a
// small estimate.
#include "fuzz_support.hpp"
#include "msstereo/evaluate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = msstereo::fuzz::inputFile(data, size, ".txt");
  msstereo::fuzz::expectInputErrorOnly([&] {
    const auto points = msstereo::readPointMatches(path, size % 2 == 0);
    const cv::Mat estimate(24, 32, CV_32FC1, cv::Scalar(3.0f));
    msstereo::scorePointMatches(estimate, points, true);
  });
  return 0;
}
