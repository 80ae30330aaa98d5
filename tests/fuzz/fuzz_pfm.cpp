// libFuzzer harness: the PFM reader (readPfm).
#include "fuzz_support.hpp"
#include "msstereo/io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = msstereo::fuzz::inputFile(data, size, ".pfm");
  msstereo::fuzz::expectInputErrorOnly([&] { msstereo::readPfm(path, "ground-truth file"); });
  return 0;
}
