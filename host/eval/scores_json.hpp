// JSON form of the scores, shared by `msstereo eval --json` and msstereo_compare so both print
// the same keys.
#pragma once

#include <nlohmann/json.hpp>

#include "msstereo/evaluate.hpp"

namespace msstereo {

inline nlohmann::json toJson(const DisparityScores& s) {
  return {{"known", s.known},
          {"estimated", s.estimated},
          {"bad0.5", s.bad05},
          {"bad1", s.bad1},
          {"bad2", s.bad2},
          {"bad4", s.bad4},
          {"mean_error", s.mean_error},
          {"rms_error", s.rms_error},
          {"density", s.density}};
}

inline nlohmann::json toJson(const ClassScores::PerClass& c) {
  return {{"truth_pixels", c.truth},  {"predicted_pixels", c.predicted},
          {"intersection", c.both},   {"iou", c.iou},
          {"precision", c.precision}, {"recall", c.recall}};
}

inline nlohmann::json toJson(const ClassScores& s) {
  return {{"labelled", s.labelled},
          {"classified", s.classified},
          {"accuracy", s.accuracy},
          {"vegetation", toJson(s.vegetation)},
          {"non_vegetation", toJson(s.non_vegetation)},
          {"sky", toJson(s.sky)}};
}

}  // namespace msstereo
