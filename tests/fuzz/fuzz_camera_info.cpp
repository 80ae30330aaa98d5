// libFuzzer harness: the ROS camera_info reader (loadRosCameraInfoPair), the input split at its
// first "---" line into the left and the right file.
#include "fuzz_support.hpp"
#include "msstereo/calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t cut = text.find("\n---\n");
  const std::string left = cut == std::string::npos ? text : text.substr(0, cut + 1);
  const std::string right = cut == std::string::npos ? text : text.substr(cut + 5);
  const std::string l = msstereo::fuzz::inputFile(
      reinterpret_cast<const std::uint8_t*>(left.data()), left.size(), ".yaml", "left");
  const std::string r = msstereo::fuzz::inputFile(
      reinterpret_cast<const std::uint8_t*>(right.data()), right.size(), ".yaml", "right");
  msstereo::fuzz::expectInputErrorOnly([&] { msstereo::loadRosCameraInfoPair(l, r); });
  return 0;
}
