#include "numpy_mat.hpp"

#include <opencv2/imgproc.hpp>

#include <climits>
#include <vector>

#include "msstereo/types.hpp"

namespace py = pybind11;

namespace msstereo::python {
namespace {

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string allowedText(int depths) {
  std::string s;
  for (auto [bit, name] : {std::pair{kUint8, "uint8"}, {kUint16, "uint16"}, {kFloat32, "float32"}})
    if (depths & bit) s += (s.empty() ? "" : " or ") + std::string(name);
  return s;
}

// OpenCV depth of a numpy dtype among the allowed ones, or -1.
int depthOf(const py::dtype& dt, int depths) {
  if ((depths & kUint8) && dt.is(py::dtype::of<std::uint8_t>())) return CV_8U;
  if ((depths & kUint16) && dt.is(py::dtype::of<std::uint16_t>())) return CV_16U;
  if ((depths & kFloat32) && dt.is(py::dtype::of<float>())) return CV_32F;
  return -1;
}

// A view is usable when every row's pixels (and channels) are packed and the rows start at
// element boundaries going down: cv::Mat has a row step but no pixel or channel step.
bool packedRows(const py::array& a, int channels) {
  const py::ssize_t item = a.itemsize();
  if (a.ndim() == 3 && a.strides(2) != item) return false;
  if (a.shape(1) > 1 && a.strides(1) != item * channels) return false;
  if (a.strides(0) <= 0 || a.strides(0) % item != 0) return false;
  if (a.shape(0) > 1 && a.strides(0) < a.shape(1) * channels * item) return false;
  const auto flags = py::detail::array_proxy(a.ptr())->flags;
  return (flags & py::detail::npy_api::NPY_ARRAY_ALIGNED_) != 0;
}

}  // namespace

cv::Mat matFromArray(const py::array& array, const std::string& what, int depths, int channels,
                     py::array& keep) {
  const int depth = depthOf(array.dtype(), depths);
  if (depth < 0)
    throw InputError(what + ": dtype " + std::string(py::str(array.dtype())) +
                     " is not supported (" + allowedText(depths) + ")");
  const bool shape_ok = channels == 1
                            ? array.ndim() == 2 || (array.ndim() == 3 && array.shape(2) == 1)
                            : array.ndim() == 3 && array.shape(2) == channels;
  if (!shape_ok)
    throw InputError(what + ": shape " + shapeText(array) + " is not " +
                     (channels == 1 ? std::string("(H, W) or (H, W, 1)")
                                    : "(H, W, " + std::to_string(channels) + ")"));
  if (array.shape(0) == 0 || array.shape(1) == 0)
    throw InputError(what + ": the image is empty, shape " + shapeText(array));
  if (array.shape(0) > INT_MAX || array.shape(1) > INT_MAX)
    throw InputError(what + ": shape " + shapeText(array) + " is too large");
  py::array source = array;
  if (!packedRows(array, channels)) {
    keep = py::array::ensure(array, py::array::c_style | py::array::forcecast);
    if (!keep) throw std::runtime_error(what + ": could not make a contiguous copy");
    source = keep;
  }
  const int type = CV_MAKETYPE(depth, channels);
  // The Mat is read only by the pipeline; OpenCV's headers take non-const pointers.
  return cv::Mat(static_cast<int>(source.shape(0)), static_cast<int>(source.shape(1)), type,
                 const_cast<void*>(source.data()), static_cast<std::size_t>(source.strides(0)));
}

cv::Mat imageFromArray(const py::array& array, const std::string& what, bool want_color,
                       py::array& keep) {
  const int channels = array.ndim() == 3 ? static_cast<int>(array.shape(2)) : 1;
  if (want_color) {
    // BGRA as cv2.imread(..., IMREAD_UNCHANGED) gives for PNGs with alpha: dropped, as the CLI
    // does.
    const int c = channels == 4 ? 4 : 3;
    cv::Mat m = matFromArray(array, what, kUint8 | kUint16, c, keep);
    if (c == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
    return m;
  }
  if (array.ndim() == 3 && (channels == 3 || channels == 4)) {
    // A 3-channel NIR image: reduced to gray like `msstereo process` reduces such a file.
    cv::Mat m = matFromArray(array, what, kUint8 | kUint16, channels, keep);
    if (channels == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
    cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
    return m;
  }
  return matFromArray(array, what, kUint8 | kUint16, 1, keep);
}

py::array arrayFromMat(const cv::Mat& mat) {
  if (mat.empty()) return py::array(py::dtype::of<float>(), std::vector<py::ssize_t>{0, 0});
  // A header over memory it does not own (u == nullptr) could outlive that memory: copy it.
  auto* held = new cv::Mat(mat.u ? mat : mat.clone());
  py::capsule owner(held, [](void* p) { delete static_cast<cv::Mat*>(p); });
  py::dtype dt;
  switch (held->depth()) {
    case CV_8U:
      dt = py::dtype::of<std::uint8_t>();
      break;
    case CV_8S:
      dt = py::dtype::of<std::int8_t>();
      break;
    case CV_16U:
      dt = py::dtype::of<std::uint16_t>();
      break;
    case CV_16S:
      dt = py::dtype::of<std::int16_t>();
      break;
    case CV_32S:
      dt = py::dtype::of<std::int32_t>();
      break;
    case CV_32F:
      dt = py::dtype::of<float>();
      break;
    case CV_64F:
      dt = py::dtype::of<double>();
      break;
    default:
      throw std::runtime_error("arrayFromMat: unsupported OpenCV depth");
  }
  std::vector<py::ssize_t> shape{held->rows, held->cols};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(held->step[0]),
                                   static_cast<py::ssize_t>(held->elemSize())};
  if (held->channels() > 1) {
    shape.push_back(held->channels());
    strides.push_back(static_cast<py::ssize_t>(held->elemSize1()));
  }
  return py::array(dt, shape, strides, held->data, owner);
}

}  // namespace msstereo::python
