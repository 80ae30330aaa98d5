// numpy arrays <-> cv::Mat for the Python module, without copies where the memory layout allows.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <opencv2/core.hpp>
#include <string>

namespace msstereo::python {

/// Element types an input array may have (matFromArray's `depths` is a bit set of these).
enum InputDepth : int { kUint8 = 1, kUint16 = 2, kFloat32 = 4 };

/// A cv::Mat header over the memory of `array` (no copy) when each row's pixels are packed and
/// aligned (any row stride, e.g. a column slice); otherwise over a C-contiguous copy, which is
/// stored in `keep` so the caller can hold it while the Mat is used. `channels` is the required
/// channel count: 1 accepts HxW and HxWx1, 3 needs HxWx3. Throws InputError naming `what` for a
/// wrong dtype, dimension count or channel count. The Mat never owns the memory: the caller keeps
/// `array` (and `keep`) alive while it is used.
cv::Mat matFromArray(const pybind11::array& array, const std::string& what, int depths,
                     int channels, pybind11::array& keep);

/// `matFromArray` for a colour or gray image as `msstereo process` accepts it: 8/16-bit, rgb with 3
/// or 4 channels (BGRA -> BGR, as the CLI does), nir with 1 (3 or 4 channels: reduced to gray
/// like the CLI does); a converted image is a new Mat that owns its pixels.
cv::Mat imageFromArray(const pybind11::array& array, const std::string& what, bool want_color,
                       pybind11::array& keep);

/// A numpy array over the Mat's pixels (HxW, or HxWxC for several channels) that keeps the Mat's
/// buffer alive through a capsule: no copy. A Mat that does not own its memory (a header over
/// someone else's buffer) is cloned first, so the array can never outlive its data.
pybind11::array arrayFromMat(const cv::Mat& mat);

}  // namespace msstereo::python
