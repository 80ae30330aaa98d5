// The Python module `msstereo`: Config, Pipeline and its Result, evaluate, devices and the file
// helpers, over the library's public headers. Images are numpy arrays in OpenCV's layout (BGR
// channel order, as cv2.imread gives them); results are numpy views of the pipeline's buffers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <opencv2/imgproc.hpp>

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "config_bindings.hpp"
#include "msstereo/backend.hpp"
#include "msstereo/config.hpp"
#include "msstereo/evaluate.hpp"
#include "msstereo/io.hpp"
#include "msstereo/pipeline.hpp"
#include "msstereo/types.hpp"
#include "msstereo/visualize.hpp"
#include "numpy_mat.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace msstereo::python {
namespace {

// msstereo::Pipeline is not thread-safe and run() releases the GIL: one run at a time per object.
struct PyPipeline {
  explicit PyPipeline(const Config& config) : pipeline(config) {}
  Pipeline pipeline;
  std::mutex mutex;
};

// A result Mat that is a header over an input array (the pipeline keeps an 8-bit input as it is)
// would dangle once the array goes: such Mats get their own copy.
void ownEveryBuffer(PipelineResult& r) {
  for (cv::Mat* m : {&r.rgb8, &r.sky, &r.excluded, &r.disparity, &r.disparity_stage1, &r.ndvi,
                     &r.classes, &r.confidence})
    if (!m->empty() && !m->u) *m = m->clone();
}

std::shared_ptr<PipelineResult> runOnArrays(PyPipeline& p, const py::array& rgb,
                                            const py::array& nir, bool rgb_is_left) {
  py::array rgb_keep, nir_keep;
  const cv::Mat rgb_mat = imageFromArray(rgb, "rgb", true, rgb_keep);
  const cv::Mat nir_mat = imageFromArray(nir, "nir", false, nir_keep);
  if (rgb_mat.size() != nir_mat.size())
    throw InputError("rgb is " + std::to_string(rgb_mat.cols) + "x" + std::to_string(rgb_mat.rows) +
                     " (WxH) but nir is " + std::to_string(nir_mat.cols) + "x" +
                     std::to_string(nir_mat.rows) + ": both views must have the same size");
  auto result = std::make_shared<PipelineResult>();
  {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> lock(p.mutex);
    *result = p.pipeline.run(rgb_mat, nir_mat, rgb_is_left);
    ownEveryBuffer(*result);
  }
  return result;
}

// A 2-D float32 map argument of evaluate, of the size of `like` when given.
cv::Mat floatMap(const py::array& a, const std::string& what, py::array& keep,
                 const cv::Mat* like = nullptr) {
  cv::Mat m = matFromArray(a, what, kFloat32, 1, keep);
  if (like && m.size() != like->size())
    throw InputError("evaluate: " + what + " is " + std::to_string(m.cols) + "x" +
                     std::to_string(m.rows) + " (WxH) but the disparity is " +
                     std::to_string(like->cols) + "x" + std::to_string(like->rows));
  return m;
}

py::dict evaluate(const py::array& disparity, const py::array& ground_truth, const py::object& mask,
                  const py::object& confidence) {
  py::array keep_d, keep_g, keep_m, keep_c;
  const cv::Mat est = floatMap(disparity, "disparity", keep_d);
  const cv::Mat gt = floatMap(ground_truth, "gt", keep_g, &est);
  cv::Mat mask_mat;
  if (!mask.is_none()) {
    py::array m = py::array::ensure(mask);
    if (!m) throw InputError("evaluate: mask must be a numpy array");
    if (m.dtype().is(py::dtype::of<bool>())) m = m.attr("view")("uint8");
    mask_mat = matFromArray(m, "mask", kUint8, 1, keep_m);
    if (mask_mat.size() != est.size())
      throw InputError("evaluate: mask is " + std::to_string(mask_mat.cols) + "x" +
                       std::to_string(mask_mat.rows) + " (WxH) but the disparity is " +
                       std::to_string(est.cols) + "x" + std::to_string(est.rows));
  }
  const DisparityScores s = scoreDisparity(est, gt, mask_mat);
  // Scores over no pixel would read as a perfect 0 % bad: refused, as `msstereo eval` does.
  if (s.known == 0)
    throw InputError(std::string("evaluate: ") + (mask_mat.empty() ? "gt" : "gt with the mask") +
                     " leaves no pixel to score (no known ground truth there)");
  py::dict d("known"_a = s.known, "estimated"_a = s.estimated, "bad05"_a = s.bad05,
             "bad1"_a = s.bad1, "bad2"_a = s.bad2, "bad4"_a = s.bad4, "mean_error"_a = s.mean_error,
             "rms_error"_a = s.rms_error, "density"_a = s.density);
  if (!confidence.is_none()) {
    const cv::Mat conf = floatMap(py::array::ensure(confidence), "confidence", keep_c, &est);
    py::list curve;
    for (const SparsificationPoint& p : sparsificationCurve(est, gt, conf, mask_mat))
      curve.append(py::dict("percent"_a = p.percent, "pixels"_a = p.pixels, "bad2"_a = p.bad2));
    d["sparsification"] = curve;
  }
  return d;
}

py::list devices() {
  py::list out;
  for (const DeviceInfo& d : listDevices())
    out.append(py::dict("api"_a = d.api, "index"_a = d.index, "name"_a = d.name, "type"_a = d.type,
                        "driver"_a = d.driver, "max_work_group_size"_a = d.max_work_group_size,
                        "global_memory"_a = d.global_memory, "local_memory"_a = d.local_memory,
                        "max_allocation"_a = d.max_allocation));
  return out;
}

// Any 8/16-bit image with 1, 3 or 4 channels (HxW or HxWxC), for write_image.
cv::Mat anyImage(const py::array& a, py::array& keep) {
  const int channels = a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 1;
  if (a.ndim() == 3 && channels != 1 && channels != 3 && channels != 4)
    throw InputError("image: " + std::to_string(channels) + " channels; needs 1, 3 or 4");
  return matFromArray(a, "image", kUint8 | kUint16, channels, keep);
}

}  // namespace
}  // namespace msstereo::python

PYBIND11_MODULE(msstereo, m) {
  using namespace msstereo;
  using namespace msstereo::python;
  m.doc() =
      "msstereo: dense disparity, NDVI and vegetation classes from a rectified RGB + NIR pair.\n"
      "Images are numpy arrays as cv2.imread gives them (BGR order), uint8 or uint16.";
  m.attr("__version__") = MSSTEREO_VERSION;

  // Bad input (files, parameters, arrays): a ValueError carrying the library's message.
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  bindConfig(m);

  py::class_<PipelineResult, std::shared_ptr<PipelineResult>>(
      m, "Result",
      "What Pipeline.run computed. The image attributes are numpy views of the result's own "
      "buffers (no copy; .base holds them alive; every access gives a new view of the same "
      "memory); timings is a new dict per access.")
      .def_property_readonly(
          "disparity", [](const PipelineResult& r) { return arrayFromMat(r.disparity); },
          "float32 HxW subpixel disparity in pixels, NaN = no estimate (view)")
      .def_property_readonly(
          "ndvi", [](const PipelineResult& r) { return arrayFromMat(r.ndvi); },
          "float32 HxW NDVI in [-1, 1], NaN = no value (view)")
      .def_property_readonly(
          "classes", [](const PipelineResult& r) { return arrayFromMat(r.classes); },
          "uint8 HxW: 0 unknown, 1 vegetation, 2 non-vegetation, 3 sky (view)")
      .def_property_readonly(
          "confidence", [](const PipelineResult& r) { return arrayFromMat(r.confidence); },
          "float32 HxW in [0, 1], NaN where there is no disparity (view; 0x0 when the matcher "
          "gives none)")
      .def_property_readonly(
          "sky", [](const PipelineResult& r) { return arrayFromMat(r.sky); },
          "uint8 HxW, 255 = sky (view)")
      .def_property_readonly(
          "excluded", [](const PipelineResult& r) { return arrayFromMat(r.excluded); },
          "uint8 HxW, 255 = exclusion zone (view)")
      .def_property_readonly(
          "disparity_stage1",
          [](const PipelineResult& r) { return arrayFromMat(r.disparity_stage1); },
          "float32 HxW disparity after the first refinement, for inspection (view)")
      .def_property_readonly(
          "rgb8", [](const PipelineResult& r) { return arrayFromMat(r.rgb8); },
          "uint8 HxWx3 BGR reference view as the pipeline matched it (view of the result's own "
          "copy, never of the input array)")
      .def_readonly("superpixels", &PipelineResult::superpixels, "number of superpixels")
      .def_property_readonly(
          "timings",
          [](const PipelineResult& r) {
            py::dict d;
            for (const StageTiming& t : r.timings) d[py::str(t.stage)] = t.milliseconds;
            return d;
          },
          "dict stage -> milliseconds, in the order the stages ran");

  py::class_<PyPipeline>(m, "Pipeline",
                         "The pipeline with its working memory (kept between frames). One run at "
                         "a time per Pipeline; run() releases the GIL.")
      .def(py::init<const Config&>(), py::arg("config") = Config{},
           "Copies and validates the config (InputError naming the key) and sets up the compute "
           "backend (InputError when it is missing).")
      .def(
          "run",
          [](PyPipeline& p, const py::array& rgb, const py::array& nir, bool rgb_is_left) {
            return runOnArrays(p, rgb, nir, rgb_is_left);
          },
          py::arg("rgb"), py::arg("nir"), py::arg("rgb_is_left") = true,
          "Runs on a rectified pair: rgb HxWx3 (BGR, or HxWx4 BGRA) uint8/uint16, nir HxW or "
          "HxWx1 uint8/uint16 (HxWx3 is reduced to gray as `msstereo process` does). Arrays "
          "whose rows are packed are used in place; others are copied first. rgb_is_left: the "
          "RGB camera is the left one.")
      .def(
          "prepare",
          [](PyPipeline& p, int width, int height) {
            py::gil_scoped_release unlocked;
            p.pipeline.prepare(cv::Size(width, height));
          },
          py::arg("width"), py::arg("height"),
          "Optional, before the first frame of this size: allocates and touches the working "
          "memory run() keeps between frames (~230 MB at 1280x1024 x 101), so that the first "
          "frame does not pay for its page faults. Results are the same with or without it. "
          "InputError for a size that is not positive.")
      .def_property_readonly(
          "config",
          [](const PyPipeline& p) { return std::make_shared<Config>(p.pipeline.config()); },
          "A copy of the config the pipeline runs with.");

  m.def("devices", &devices,
        "Compute devices of the built backends (what `msstereo devices` lists) as dicts: api, "
        "index, name, type, driver, max_work_group_size, global_memory, local_memory, "
        "max_allocation. An API without driver adds nothing.");
  m.def("backends", &builtBackends, "Backend names this build accepts (cpu, auto, ...).");
  m.def("evaluate", &evaluate, py::arg("disparity"), py::arg("gt"), py::arg("mask") = py::none(),
        py::arg("confidence") = py::none(),
        "Scores a float32 HxW disparity (NaN = none) against a float32 ground truth (NaN/inf = "
        "unknown), over the pixels where mask (uint8 or bool, optional) is set: dict of known, "
        "estimated, bad05, bad1, bad2, bad4 (percent of known pixels, missing = bad), "
        "mean_error, rms_error, density; with confidence also 'sparsification'. A ground truth "
        "without known pixels raises InputError.");

  m.def(
      "read_pfm", [](const std::string& path) { return arrayFromMat(readPfm(path)); },
      py::arg("path"), "Reads a grayscale PFM as float32 HxW (inf -> NaN).");
  m.def(
      "write_pfm",
      [](const std::string& path, const py::array& a) {
        py::array keep;
        writePfm(path, matFromArray(a, "array", kFloat32, 1, keep));
      },
      py::arg("path"), py::arg("array"), "Writes float32 HxW as PFM (NaN -> inf), atomically.");
  m.def(
      "read_disparity",
      [](const std::string& path, double scale, bool negate, bool zero_is_unknown) {
        DisparityFileOptions o;
        o.scale = scale, o.negate = negate, o.zero_is_unknown = zero_is_unknown;
        return arrayFromMat(readDisparityMap(path, o, "disparity file"));
      },
      py::arg("path"), py::arg("scale") = 0.0, py::arg("negate") = false,
      py::arg("zero_is_unknown") = false,
      "Reads a disparity map or ground truth (PFM, float TIFF, 8/16-bit PNG) as `msstereo eval` "
      "does: float32 HxW, NaN = unknown.");
  m.def(
      "read_image",
      [](const std::string& path) { return arrayFromMat(readImageChecked(path, "image")); },
      py::arg("path"),
      "Reads an image unchanged, as `msstereo process` reads its inputs (BGR order, 8/16-bit "
      "as stored), without needing cv2.");
  m.def(
      "write_image",
      [](const std::string& path, const py::array& a) {
        py::array keep;
        writeImageAtomic(path, anyImage(a, keep));
      },
      py::arg("path"), py::arg("array"),
      "Writes a uint8/uint16 image (HxW or HxWx3 BGR, HxWx4 BGRA) in the format of the file "
      "name's extension, atomically.");
  m.def(
      "colorize_disparity",
      [](const py::array& a, double max_disparity) {
        py::array keep;
        return arrayFromMat(
            colorizeDisparity(matFromArray(a, "disparity", kFloat32, 1, keep), max_disparity));
      },
      py::arg("disparity"), py::arg("max_disparity"),
      "A picture of a disparity map (uint8 BGR, NaN black) with a scale bar below, as "
      "disparity.png of `msstereo process`.");
  m.def(
      "render_classes",
      [](const py::array& a) {
        py::array keep;
        return arrayFromMat(renderClasses(matFromArray(a, "classes", kUint8, 1, keep)));
      },
      py::arg("classes"),
      "A picture of a class map (uint8 BGR, legend strip below), as classes.png of `msstereo "
      "process`.");
}
