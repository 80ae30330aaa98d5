// The exposure loop (weighted LUV luminance without sky, PID with anti-windup) on a simulated
// camera whose brightness follows exposure, and gray-card gains on a synthetic card.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "msstereo/config.hpp"
#include "msstereo/exposure_control.hpp"
#include "msstereo/gray_card.hpp"
#include "msstereo/preprocess.hpp"
#include "msstereo/types.hpp"

namespace msstereo {
namespace {

/// A scene of fixed reflectance (BGR, 0..1) under an illumination; the simulated camera gives
/// value = reflectance * illumination * exposure / 10000 us, saturated at 255, plus fixed noise.
struct SimulatedCamera {
  cv::Mat reflectance;  ///< CV_32FC3
  cv::Mat noise;        ///< CV_32FC3, +-1 grey level
  double illumination = 1.0;

  SimulatedCamera(cv::Size size, double sky_fraction) {
    cv::RNG rng(7);
    reflectance.create(size, CV_32FC3);
    const int sky_rows = int(size.height * sky_fraction);
    for (int y = 0; y < size.height; ++y)
      for (int x = 0; x < size.width; ++x) {
        if (y < sky_rows) {
          // Bright blue sky, 6x the ground: saturated at any exposure that suits the ground.
          reflectance.at<cv::Vec3f>(y, x) = cv::Vec3f(3.0f, 2.4f, 1.8f);
        } else {
          const float g = float(rng.uniform(0.15, 0.45));  // grass and soil texture
          reflectance.at<cv::Vec3f>(y, x) = cv::Vec3f(0.6f * g, g, 0.8f * g);
        }
      }
    noise.create(size, CV_32FC3);
    rng.fill(noise, cv::RNG::UNIFORM, -1.0, 1.0);
  }
  cv::Mat frame(double exposure_us) const {
    cv::Mat f = reflectance * (255.0 * illumination * exposure_us / 10000.0) + noise;
    cv::Mat out;
    f.convertTo(out, CV_8UC3);  // saturating
    return out;
  }
};

/// Runs the loop for `frames` frames; returns the ground luminance of each frame.
std::vector<double> runLoop(const SimulatedCamera& cam, PidController& pid, int frames,
                            const ExposureConfig& config, bool use_sky_mask,
                            std::vector<double>* exposures = nullptr) {
  std::vector<double> ground_l;
  for (int i = 0; i < frames; ++i) {
    const cv::Mat img = cam.frame(pid.exposure());
    const cv::Mat sky = use_sky_mask ? exposureSkyMask(img, SkyConfig()) : cv::Mat();
    // The truth the test looks at: the ground alone (below the sky), whatever the controller saw.
    ExposureConfig ground_only = config;
    ground_only.weights.clear();
    const cv::Rect ground(0, img.rows * 2 / 5, img.cols, img.rows - img.rows * 2 / 5);
    ground_l.push_back(weightedLuminance(img(ground), cv::Mat(), ground_only));
    pid.update(weightedLuminance(img, sky, config));
    if (exposures) exposures->push_back(pid.exposure());
  }
  return ground_l;
}

/// First frame from which |l - target| stays within `band`; -1 when never.
int settledFrom(const std::vector<double>& l, double target, double band) {
  int from = -1;
  for (int i = 0; i < int(l.size()); ++i)
    if (std::abs(l[i] - target) > band)
      from = -1;
    else if (from < 0)
      from = i;
  return from;
}

/// How often the error changes sign beyond a dead band (oscillation count).
int signChanges(const std::vector<double>& l, double target, double band) {
  int changes = 0, last = 0;
  for (const double v : l) {
    const int s = v > target + band ? 1 : v < target - band ? -1 : 0;
    if (s != 0 && last != 0 && s != last) ++changes;
    if (s != 0) last = s;
  }
  return changes;
}

TEST(AcquireExposure, DefaultWeightsPeakAtTheLowCentre) {
  const ExposureConfig config;
  const auto w = exposureWeights(config);
  ASSERT_EQ(w.size(), 25u);
  const auto peak = std::max_element(w.begin(), w.end()) - w.begin();
  EXPECT_EQ(peak, 4 * 5 + 2);  // bottom row, centre column
  EXPECT_GT(w[22], w[2]);      // low centre above top centre
  EXPECT_GT(w[22], w[20]);     // low centre above low corner
  ExposureConfig bad;
  bad.weights = {1, 2, 3};
  EXPECT_THROW(exposureWeights(bad), InputError);
}

TEST(AcquireExposure, LuminanceLeavesSkyOut) {
  cv::Mat img(50, 50, CV_8UC3, cv::Scalar(40, 40, 40));
  img.rowRange(0, 20).setTo(cv::Scalar(255, 255, 255));
  cv::Mat sky(img.size(), CV_8UC1, cv::Scalar(0));
  sky.rowRange(0, 20).setTo(255);
  ExposureConfig config;
  const double with_mask = weightedLuminance(img, sky, config);
  const double without = weightedLuminance(img, cv::Mat(), config);
  cv::Mat luv;
  cv::cvtColor(cv::Mat(1, 1, CV_8UC3, cv::Scalar(40, 40, 40)), luv, cv::COLOR_BGR2Luv);
  EXPECT_NEAR(with_mask, luv.at<cv::Vec3b>(0, 0)[0] * 100.0 / 255.0, 0.5);
  EXPECT_GT(without, with_mask + 10);
  // All sky: the whole frame counts rather than nothing.
  EXPECT_NEAR(weightedLuminance(img, cv::Mat(img.size(), CV_8UC1, cv::Scalar(255)), config),
              without, 1e-9);
}

// Shade -> sun (8x brighter) -> shade. Stated bound: settled within +-2 L* after at most 15
// frames of each step, no oscillation (the target is never crossed by more than 1 L*).
TEST(AcquireExposure, PidConvergesFromShadeToSunAndBackWithoutOscillation) {
  const ExposureConfig config;
  SimulatedCamera cam(cv::Size(160, 120), 0.3);
  PidController pid(config, 2000.0, 10.0, 100000.0);
  std::vector<double> exposures;
  cam.illumination = 1.0;
  const auto shade = runLoop(cam, pid, 40, config, true, &exposures);
  const double shade_exposure = exposures.back();
  cam.illumination = 8.0;
  const auto sun = runLoop(cam, pid, 40, config, true, &exposures);
  const double sun_exposure = exposures.back();
  cam.illumination = 1.0;
  const auto back = runLoop(cam, pid, 40, config, true);
  for (const auto* phase : {&shade, &sun, &back}) {
    const int settled = settledFrom(*phase, config.target_l, 2.0);
    std::cout << "settled within +-2 L* after " << settled << " frames, peak deviation " << [&] {
      double m = 0;
      for (int i = settled; i >= 0 && i < int(phase->size()); ++i)
        m = std::max(m, std::abs((*phase)[i] - config.target_l));
      return m;
    }() << " L* after settling\n";
    EXPECT_GE(settled, 0);
    EXPECT_LE(settled, 15);
    EXPECT_EQ(signChanges(*phase, config.target_l, 1.0), 0);  // no overshoot beyond 1 L*
  }
  EXPECT_NEAR(shade_exposure / sun_exposure, 8.0, 0.8);  // exposure follows the light
}

TEST(AcquireExposure, BrightSkyIsIgnored) {
  const ExposureConfig config;
  SimulatedCamera cam(cv::Size(160, 120), 0.3);
  PidController masked(config, 2000.0, 10.0, 100000.0);
  const auto with_mask = runLoop(cam, masked, 40, config, true);
  EXPECT_NEAR(with_mask.back(), config.target_l, 2.0);
  // Without the sky mask the saturated sky pulls the exposure down and the ground ends dark.
  PidController unmasked(config, 2000.0, 10.0, 100000.0);
  const auto without_mask = runLoop(cam, unmasked, 40, config, false);
  EXPECT_LT(without_mask.back(), config.target_l - 4.0);
}

TEST(AcquireExposure, AntiWindupAndClampAtTheExposureLimits) {
  ExposureConfig config;
  config.integral_limit = 1e9;  // only the conditional integration keeps the integral in check
  SimulatedCamera cam(cv::Size(80, 60), 0.0);
  PidController pid(config, 2000.0, 10.0, 20000.0);
  std::vector<double> exposures;
  cam.illumination = 0.02;  // dusk: even the longest exposure is too dark
  runLoop(cam, pid, 200, config, false, &exposures);
  for (const double e : exposures) {
    EXPECT_GE(e, 10.0);
    EXPECT_LE(e, 20000.0);
  }
  EXPECT_DOUBLE_EQ(exposures.back(), 20000.0);
  // Light returns: a wound-up integral would hold the exposure at the limit for many frames.
  cam.illumination = 1.0;
  const auto recovered = runLoop(cam, pid, 40, config, false);
  const int settled = settledFrom(recovered, config.target_l, 2.0);
  EXPECT_GE(settled, 0);
  EXPECT_LE(settled, 15);
}

TEST(AcquireGrayCard, RecoversKnownGainsWithinOnePercent) {
  // A mid-grey card (0.5 in every channel) at the top centre, seen under a colour cast: the
  // camera sees the card at 0.5 * cast, the rest of the scene is random.
  const cv::Vec3d cast(0.8, 1.15, 0.62);  // B, G, R
  cv::Mat img(240, 320, CV_16UC3);
  cv::RNG rng(3);
  rng.fill(img, cv::RNG::UNIFORM, 0, 65535);
  GrayCardConfig card;
  const cv::Rect rect = grayCardRect(card, img.size());
  EXPECT_EQ(rect.y, 0);
  EXPECT_GT(rect.area(), 0);
  cv::Mat noise(rect.size(), CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, 600);  // sensor noise, ~1 % of the card value
  for (int y = 0; y < rect.height; ++y)
    for (int x = 0; x < rect.width; ++x)
      for (int c = 0; c < 3; ++c)
        img.at<cv::Vec3w>(rect.y + y, rect.x + x)[c] =
            cv::saturate_cast<ushort>(0.5 * cast[c] * 65535 + noise.at<cv::Vec3f>(y, x)[c]);
  const auto gains = grayCardGains(img, rect, card.rgb_reference);
  ASSERT_EQ(gains.size(), 3u);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(gains[c] * cast[c], 1.0, 0.01) << "channel " << c;
  // Applied to the frame, the card comes out at its known value.
  const cv::Scalar corrected = cv::mean(applyChannelGains(img, gains)(rect));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(corrected[c] / 65535.0, 0.5, 0.005);

  // NIR: one channel, 8 bit.
  cv::Mat nir(240, 320, CV_8UC1, cv::Scalar(30));
  nir(rect).setTo(cv::Scalar(160));
  const auto nir_gain = grayCardGains(nir, rect, {card.nir_reference});
  EXPECT_NEAR(nir_gain[0], 0.5 * 255 / 160, 0.01 * nir_gain[0]);

  // A saturated or black card is an error, not a silent gain.
  nir(rect).setTo(cv::Scalar(255));
  EXPECT_THROW(grayCardGains(nir, rect, {0.5}), InputError);
  nir(rect).setTo(cv::Scalar(0));
  EXPECT_THROW(grayCardGains(nir, rect, {0.5}), InputError);
  card.x = 2.0;
  EXPECT_THROW(grayCardRect(card, img.size()), InputError);
}

}  // namespace
}  // namespace msstereo
