// OpenCV's imgcodecs for the formats io/png_codec.hpp does not handle, loaded on first use from
// the plugin libmsstereo_imgcodecs beside libmsstereo_io (codecs/imgcodecs_plugin.hpp says why);
// in a static or fuzzing build the plugin's code is linked in instead.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace msstereo::detail {

/// cv::imread(path, IMREAD_UNCHANGED); an empty Mat when OpenCV cannot decode the file. Throws
/// InputError "WHAT 'PATH': ..." when the plugin cannot be loaded.
cv::Mat readWithImgcodecs(const std::string& path, const std::string& what);

/// cv::imencode(ext, image, params): false when OpenCV cannot encode it, with OpenCV's reason (or
/// nothing) in `reason`. Throws InputError as readWithImgcodecs.
bool encodeWithImgcodecs(const std::string& ext, const cv::Mat& image,
                         const std::vector<int>& params, std::vector<unsigned char>& bytes,
                         std::string& reason, const std::string& what, const std::string& path);

}  // namespace msstereo::detail
