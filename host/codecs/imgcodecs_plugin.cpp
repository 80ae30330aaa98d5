// libmsstereo_imgcodecs: OpenCV's imgcodecs behind two C entry points (imgcodecs_plugin.hpp).
#include "codecs/imgcodecs_plugin.hpp"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <string>

extern "C" int msstereo_imgcodecs_read(const char* path, cv::Mat* out) {
  try {
    *out = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    // Some decoders throw on truncated data instead of returning an empty Mat.
    out->release();
  }
  return out->empty() ? 0 : 1;
}

extern "C" int msstereo_imgcodecs_encode(const char* ext, const cv::Mat* image, const int* params,
                                         int n_params, std::vector<unsigned char>* out, char* error,
                                         int error_size) {
  if (error_size > 0) error[0] = '\0';
  try {
    const std::vector<int> p(params, params + n_params);
    return cv::imencode(ext, *image, *out, p) ? 1 : 0;
  } catch (const cv::Exception& e) {
    if (error_size > 0)
      std::snprintf(error, static_cast<std::size_t>(error_size), "%s", e.err.c_str());
  }
  return 0;
}
