// Internal: the traversability scores as JSON and as the table `msstereo eval` prints.
#pragma once

#include <nlohmann/json.hpp>

#include "msstereo/scene_scores.hpp"
#include "msstereo/traversability.hpp"

namespace msstereo {

nlohmann::json traversabilityScoresJson(const TraversabilityScores& s);
void printTraversabilityScores(const TraversabilityScores& s);

}  // namespace msstereo
