// libFuzzer harness: the pipeline config loader (loadConfig, with its range checks), and the
// printer on what it accepted (which must load back).
#include "fuzz_support.hpp"
#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = msstereo::fuzz::inputFile(data, size, ".yaml");
  msstereo::fuzz::expectInputErrorOnly([&] {
    const msstereo::Config c = msstereo::loadConfig(path);
    const std::string yaml = msstereo::configToYaml(c);
    const std::string again = msstereo::fuzz::inputFile(
        reinterpret_cast<const std::uint8_t*>(yaml.data()), yaml.size(), ".yaml", "printed");
    // A config that loaded prints as YAML that loads to the same text: anything else aborts.
    if (msstereo::configToYaml(msstereo::loadConfig(again)) != yaml) __builtin_trap();
  });
  return 0;
}
