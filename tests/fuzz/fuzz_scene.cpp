// libFuzzer harness: the scene file loader (loadSceneSpec with validateSceneSpec), and for what it
// accepts, its YAML form, which must load back to the same text.
#include "fuzz_support.hpp"
#include "msstereo/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = msstereo::fuzz::inputFile(data, size, ".yaml");
  msstereo::fuzz::expectInputErrorOnly([&] {
    const msstereo::SceneSpec s = msstereo::loadSceneSpec(path);
    msstereo::validateSceneSpec(s, "fuzz");
    const std::string yaml = msstereo::sceneSpecYaml(s);
    const std::string again = msstereo::fuzz::inputFile(
        reinterpret_cast<const std::uint8_t*>(yaml.data()), yaml.size(), ".yaml", "written");
    if (msstereo::sceneSpecYaml(msstereo::loadSceneSpec(again)) != yaml) __builtin_trap();
  });
  return 0;
}
