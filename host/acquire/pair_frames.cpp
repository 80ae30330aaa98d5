// Pairing of RGB and NIR frames by timestamp within a tolerance.
#include <cmath>

#include "msstereo/acquisition.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

FramePairer::FramePairer(double tolerance_ms, std::size_t max_waiting)
    : max_waiting_(std::max<std::size_t>(1, max_waiting)) {
  if (!(tolerance_ms >= 0) || !std::isfinite(tolerance_ms))
    throw InputError("pair tolerance must be a non-negative number of milliseconds, not " +
                     std::to_string(tolerance_ms));
  tolerance_ns_ = static_cast<std::uint64_t>(tolerance_ms * 1e6);
}

std::optional<FramePair> FramePairer::push(bool is_rgb, Frame frame) {
  auto& queue = is_rgb ? rgb_ : nir_;
  (is_rgb ? stats_.frames_rgb : stats_.frames_nir)++;
  queue.push_back(std::move(frame));
  // A camera whose partner sends nothing must not grow the queue without bound.
  while (queue.size() > max_waiting_) {
    queue.pop_front();
    (is_rgb ? stats_.unpaired_rgb : stats_.unpaired_nir)++;
  }
  return match();
}

std::optional<FramePair> FramePairer::match() {
  while (!rgb_.empty() && !nir_.empty()) {
    const std::uint64_t a = rgb_.front().timestamp_ns, b = nir_.front().timestamp_ns;
    const std::uint64_t gap = a > b ? a - b : b - a;
    if (gap <= tolerance_ns_) {
      FramePair pair{std::move(rgb_.front()), std::move(nir_.front())};
      rgb_.pop_front();
      nir_.pop_front();
      ++stats_.pairs;
      return pair;
    }
    // The older frame is too old for every later frame of the other camera as well.
    if (a < b) {
      rgb_.pop_front();
      ++stats_.unpaired_rgb;
    } else {
      nir_.pop_front();
      ++stats_.unpaired_nir;
    }
  }
  return std::nullopt;
}

void FramePairer::finish() {
  stats_.unpaired_rgb += rgb_.size();
  stats_.unpaired_nir += nir_.size();
  rgb_.clear();
  nir_.clear();
}

}  // namespace msstereo
