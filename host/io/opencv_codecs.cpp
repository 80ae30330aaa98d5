// Finding and loading libmsstereo_imgcodecs (io/opencv_codecs.hpp).
#include "io/opencv_codecs.hpp"

#include "codecs/imgcodecs_plugin.hpp"
#include "msstereo/types.hpp"

#ifndef MSSTEREO_IMGCODECS_LINKED
#include <dlfcn.h>

#include <filesystem>
#endif

namespace msstereo::detail {
namespace {

struct Plugin {
  MsstereoImgcodecsRead read = nullptr;
  MsstereoImgcodecsEncode encode = nullptr;
  std::string error;  // why it could not be loaded
};

#ifdef MSSTEREO_IMGCODECS_LINKED
const Plugin& plugin() {
  static const Plugin p{&msstereo_imgcodecs_read, &msstereo_imgcodecs_encode, {}};
  return p;
}
#else
// Beside this library first (the build tree, an installed prefix, wherever the layers were
// copied together), then the loader's own search path.
Plugin load() {
  Plugin p;
  const char* const kName = "libmsstereo_imgcodecs.so";
  void* handle = nullptr;
  Dl_info self{};
  if (::dladdr(reinterpret_cast<void*>(&readWithImgcodecs), &self) && self.dli_fname) {
    const std::filesystem::path beside =
        std::filesystem::path(self.dli_fname).parent_path() / kName;
    handle = ::dlopen(beside.c_str(), RTLD_NOW | RTLD_LOCAL);
  }
  if (!handle) handle = ::dlopen(kName, RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* e = ::dlerror();
    p.error = e ? e : "not found";
    return p;
  }
  p.read = reinterpret_cast<MsstereoImgcodecsRead>(::dlsym(handle, "msstereo_imgcodecs_read"));
  p.encode =
      reinterpret_cast<MsstereoImgcodecsEncode>(::dlsym(handle, "msstereo_imgcodecs_encode"));
  if (!p.read || !p.encode) p.error = "its entry points are missing";
  return p;  // the handle stays open for the life of the process
}

const Plugin& plugin() {
  static const Plugin p = load();
  return p;
}
#endif

const Plugin& loaded(const std::string& what, const std::string& path) {
  const Plugin& p = plugin();
  if (!p.read || !p.encode)
    throw InputError(what + " '" + path +
                     "': this image format needs OpenCV's imgcodecs through "
                     "libmsstereo_imgcodecs.so (installed beside libmsstereo_io), which cannot "
                     "be loaded (" +
                     p.error + ")");
  return p;
}

}  // namespace

cv::Mat readWithImgcodecs(const std::string& path, const std::string& what) {
  cv::Mat image;
  if (!loaded(what, path).read(path.c_str(), &image)) image.release();
  return image;
}

bool encodeWithImgcodecs(const std::string& ext, const cv::Mat& image,
                         const std::vector<int>& params, std::vector<unsigned char>& bytes,
                         std::string& reason, const std::string& what, const std::string& path) {
  char error[512];
  const bool ok = loaded(what, path)
                      .encode(ext.c_str(), &image, params.data(), static_cast<int>(params.size()),
                              &bytes, error, static_cast<int>(sizeof error)) != 0;
  reason = ok ? std::string() : std::string(error);
  return ok;
}

}  // namespace msstereo::detail
