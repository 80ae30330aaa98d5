// libFuzzer harness: the capture config loader (loadAcquisitionConfig).
#include "fuzz_support.hpp"
#include "msstereo/acquisition.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = msstereo::fuzz::inputFile(data, size, ".yaml");
  msstereo::fuzz::expectInputErrorOnly([&] { msstereo::loadAcquisitionConfig(path); });
  return 0;
}
