#include "msstereo_ros/pairs_folder.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "msstereo/types.hpp"

namespace msstereo_ros {
namespace {

namespace fs = std::filesystem;
using msstereo::InputError;

bool isSynthFolder(const fs::path& d) {
  std::error_code ec;
  return fs::is_regular_file(d / "rgb.png", ec) && fs::is_regular_file(d / "nir.png", ec);
}

RecordedPair synthPair(const fs::path& d) {
  RecordedPair p;
  p.rgb_path = (d / "rgb.png").string();
  p.nir_path = (d / "nir.png").string();
  std::error_code ec;
  if (fs::is_regular_file(d / "calib.yaml", ec)) p.calib_path = (d / "calib.yaml").string();
  return p;
}

// One pairs/NNNNNN.json of `msstereo capture`; it is written last, so its pair is complete.
RecordedPair capturePair(const fs::path& json_path) {
  std::ifstream in(json_path);
  nlohmann::json j;
  try {
    in >> j;
    RecordedPair p;
    const fs::path dir = json_path.parent_path();
    p.rgb_path = (dir / j.at("rgb").at("file").get<std::string>()).string();
    p.nir_path = (dir / j.at("nir").at("file").get<std::string>()).string();
    p.rgb_stamp_s = j.at("rgb").at("timestamp_ns").get<double>() * 1e-9;
    p.nir_stamp_s = j.at("nir").at("timestamp_ns").get<double>() * 1e-9;
    return p;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("capture metadata '" + json_path.string() +
                     "' is not a pair record of msstereo capture: " + e.what());
  }
}

std::vector<fs::path> sortedEntries(const fs::path& d) {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(d)) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

std::vector<RecordedPair> readPairsFolder(const std::string& dir) {
  const fs::path d(dir);
  std::error_code ec;
  if (!fs::is_directory(d, ec)) throw InputError("pairs folder '" + dir + "' is not a folder");
  if (isSynthFolder(d)) return {synthPair(d)};
  const fs::path pairs = fs::is_directory(d / "pairs", ec) ? d / "pairs" : d;
  std::vector<RecordedPair> out;
  for (const fs::path& p : sortedEntries(pairs)) {
    if (p.extension() == ".json" && fs::is_regular_file(p, ec)) out.push_back(capturePair(p));
  }
  if (out.empty()) {
    for (const fs::path& p : sortedEntries(d)) {
      if (fs::is_directory(p, ec) && isSynthFolder(p)) out.push_back(synthPair(p));
    }
  }
  if (out.empty())
    throw InputError("pairs folder '" + dir +
                     "' has no pairs: expected pairs/NNNNNN.json (msstereo capture), rgb.png + "
                     "nir.png (msstereo synth) or folders of msstereo synth");
  return out;
}

}  // namespace msstereo_ros
