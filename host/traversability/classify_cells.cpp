// Per-cell classes from the cell statistics alone; which candidate cells become solid is decided
// by findObstacles from their connectivity.
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "msstereo/traversability.hpp"

namespace msstereo {
namespace {

// Longest run of consecutive set bits: first bin and length.
void longestRun(std::uint64_t bits, int& first, int& length) {
  first = 0, length = 0;
  int start = -1;
  for (int b = 0; b <= 64; ++b) {
    const bool set = b < 64 && ((bits >> b) & 1u);
    if (set && start < 0) start = b;
    if (!set && start >= 0) {
      if (b - start > length) first = start, length = b - start;
      start = -1;
    }
  }
}

// Top of the vegetation standing on the ground in a cell: the run of occupied bins from the
// lowest two up; points floating above it (mismatches) do not raise it. Non-vegetation is left
// out: points of a post smeared into the cells beside it would hide the post's top.
double standingTop(const CellStats& st, double s) {
  const std::uint64_t bits = st.veg_bins;
  int b = 0;
  while (b < 2 && !((bits >> b) & 1u)) ++b;
  if (b == 2) return 0;
  while (b < 64 && ((bits >> b) & 1u)) ++b;
  return b * s;
}

constexpr double kCanopyRadius = 0.15;  // m: the grass a structure is compared with

}  // namespace

CellDecision classifyCells(const TraversabilityGrid& grid, const TraversabilityConfig& config) {
  CellDecision out;
  out.base.create(grid.rows, grid.cols, CV_8UC1);
  out.solid.create(grid.rows, grid.cols, CV_8UC1);
  const double s = grid.cell_size;
  // Bins a supported column must span, and the highest bin it may start at (a post in tall grass
  // shows its non-vegetation only above the grass).
  const int column_bins = static_cast<int>(std::ceil(config.solid_min_column / s - 1e-9));
  const int start_bin_max = static_cast<int>(config.grass_max_height / s);
  // The grass canopy: cells with standing vegetation whose top stays within grass height. A
  // structure must rise above the canopy of the cells around it (itself left out: a stake in
  // grass counts); dry blades and blossoms grow among green blades of their own height.
  cv::Mat canopy(grid.rows, grid.cols, CV_32FC1);
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) {
      const CellStats& st = grid.at(r, c);
      const double top = standingTop(st, s);
      const bool grass =
          st.high_points - st.high_nonveg >= config.min_points && top <= config.grass_max_height;
      canopy.at<float>(r, c) = grass ? static_cast<float>(top) : 0.f;
    }
  const int k = 2 * static_cast<int>(std::ceil(kCanopyRadius / s)) + 1;
  cv::Mat ring = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k));
  ring.at<std::uint8_t>(k / 2, k / 2) = 0;
  cv::Mat local_canopy;
  cv::dilate(canopy, local_canopy, ring, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  for (int r = 0; r < grid.rows; ++r) {
    auto* base = out.base.ptr<std::uint8_t>(r);
    auto* solid = out.solid.ptr<std::uint8_t>(r);
    for (int c = 0; c < grid.cols; ++c) {
      const CellStats& st = grid.at(r, c);
      solid[c] = 0;
      if (st.points < config.min_points) {
        base[c] = static_cast<std::uint8_t>(CellClass::kUnknown);
        continue;
      }
      if (st.tall_vegetation >= config.min_points) {
        base[c] = static_cast<std::uint8_t>(CellClass::kVegetationHigh);
      } else if (st.max_height <= config.free_max_height && st.vegetationShare() < 0.5f) {
        base[c] = static_cast<std::uint8_t>(CellClass::kFree);
      } else {
        base[c] = static_cast<std::uint8_t>(CellClass::kGrass);
      }
      // Also a candidate only above the grass around it, or a dry-grass field joins into one
      // component with the first blade that passes.
      const double canopy_top = local_canopy.at<float>(r, c) + config.solid_min_height;
      const bool candidate = st.high_nonveg >= config.solid_min_points &&
                             st.high_nonveg >= config.solid_min_share * st.high_points &&
                             st.max_height_nonveg >= canopy_top;
      if (!candidate) continue;
      int first = 0, length = 0;
      longestRun(st.nonveg_bins, first, length);
      const double top = (first + length) * s;
      const bool supported = length >= column_bins && first <= start_bin_max &&
                             top >= config.solid_min_height && top >= canopy_top;
      solid[c] = supported ? 2 : 1;
    }
  }
  return out;
}

}  // namespace msstereo
