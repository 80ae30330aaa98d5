// Recording of one pair: two lossless images and their metadata, each file atomic.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "msstereo/acquisition.hpp"
#include "msstereo/io.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

nlohmann::json frameJson(const Frame& f, const std::string& file) {
  return {{"file", std::filesystem::path(file).filename().string()},
          {"width", f.image.cols},
          {"height", f.image.rows},
          {"channels", f.image.channels()},
          {"bits", f.image.depth() == CV_16U ? 16 : 8},
          {"pixel_format", f.pixel_format},
          {"frame_id", f.frame_id},
          {"timestamp_ns", f.timestamp_ns},
          {"device_timestamp_ns", f.device_timestamp_ns},
          {"system_timestamp_ns", f.system_timestamp_ns},
          {"exposure_us", f.exposure_us},
          {"gain", f.gain}};
}

}  // namespace

PairRecord recordPair(const std::string& dir, std::uint64_t index, const FramePair& pair,
                      const std::vector<double>& rgb_gains, double nir_gain,
                      const std::string& image_format) {
  if (image_format != "png" && image_format != "tiff")
    throw InputError("image format must be 'png' or 'tiff', not '" + image_format + "'");
  // A place that cannot hold the folder (/proc, a read-only mount) is the user's error (exit 2).
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError("output folder '" + dir + "': cannot create (" + ec.message() + ")");
  char stem[32];
  std::snprintf(stem, sizeof stem, "%06llu", static_cast<unsigned long long>(index));
  const std::string base = (std::filesystem::path(dir) / stem).string();
  PairRecord record{index, base + "_rgb." + image_format, base + "_nir." + image_format,
                    base + ".json"};
  writeImageAtomic(record.rgb_file, pair.rgb.image);
  writeImageAtomic(record.nir_file, pair.nir.image);
  const auto a = pair.rgb.timestamp_ns, b = pair.nir.timestamp_ns;
  nlohmann::json meta = {
      {"index", index},
      {"rgb", frameJson(pair.rgb, record.rgb_file)},
      {"nir", frameJson(pair.nir, record.nir_file)},
      {"timestamp_difference_ms", (a > b ? double(a - b) : -double(b - a)) * 1e-6},
      {"gray_card_gains", {{"rgb_bgr", rgb_gains}, {"nir", nir_gain}}}};
  // Last: a pair with a metadata file is complete.
  writeTextAtomic(record.metadata_file, meta.dump(2) + "\n");
  return record;
}

}  // namespace msstereo
