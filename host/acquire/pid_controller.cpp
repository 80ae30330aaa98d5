// PID exposure controller on log2(exposure) with anti-windup and clamping.
#include <algorithm>
#include <cmath>

#include "msstereo/exposure_control.hpp"
#include "msstereo/types.hpp"

namespace msstereo {

PidController::PidController(const ExposureConfig& config, double initial_us, double min_us,
                             double max_us)
    : config_(config) {
  if (!(min_us > 0) || !(max_us >= min_us))
    throw InputError("exposure range " + std::to_string(min_us) + ".." + std::to_string(max_us) +
                     " us is not usable");
  // Brightness is proportional to exposure, so equal steps in log2 are equal relative changes:
  // the same gains work in shade (long exposures) and in sun (short ones).
  exposure_us_ = std::clamp(initial_us > 0 ? initial_us : min_us, min_us, max_us);
  base_log2_ = std::log2(exposure_us_);
  min_log2_ = std::log2(min_us);
  max_log2_ = std::log2(max_us);
}

double PidController::update(double measured_l) {
  const double error = config_.target_l - measured_l;
  const double derivative = first_ ? 0.0 : error - previous_error_;
  first_ = false;
  previous_error_ = error;
  const double pd = base_log2_ + config_.kp * error + config_.kd * derivative;
  const double candidate =
      std::clamp(integral_ + error, -config_.integral_limit, config_.integral_limit);
  const double u = pd + config_.ki * candidate;
  // Conditional integration: beyond a limit the integral grows only up to the value that puts
  // the output exactly on the limit, and never further, so a long saturation (dusk, blinding
  // sun) does not wind it up; an error pointing back inside integrates normally.
  if (u > max_log2_ && error > 0 && config_.ki > 0)
    integral_ = std::max(integral_, (max_log2_ - pd) / config_.ki);
  else if (u < min_log2_ && error < 0 && config_.ki > 0)
    integral_ = std::min(integral_, (min_log2_ - pd) / config_.ki);
  else
    integral_ = candidate;
  exposure_us_ = std::exp2(std::clamp(pd + config_.ki * integral_, min_log2_, max_log2_));
  return exposure_us_;
}
}  // namespace msstereo
