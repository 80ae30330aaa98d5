// The gray card of the rig, as the calibration carries it (calibration.hpp).
#include "msstereo/calibration.hpp"

namespace msstereo {

void applyCalibrationGrayCard(const StereoCalibration& calibration, Config& config) {
  // 0 in the config is the default, not a choice of "no card": the rig's card then applies. A
  // config that sets rows keeps them (a card moved since the calibration).
  if (calibration.gray_card_rows > 0 && config.exclusion.gray_card_rows == 0)
    config.exclusion.gray_card_rows = calibration.gray_card_rows;
}

}  // namespace msstereo
