// Obstacles: 8-connected components of candidate cells that hold at least one supported cell. A
// scatter of high non-vegetation points (blossoms, dry grass, mismatched ground) has no column
// and stays traversable; a panel edge or rail belongs to the obstacle of the supports it touches.
#include <algorithm>
#include <cmath>
#include <vector>

#include "msstereo/traversability.hpp"

namespace msstereo {

std::vector<Obstacle> findObstacles(TraversabilityGrid& grid, const CellDecision& decision,
                                    const TraversabilityConfig&) {
  grid.classes = decision.base.clone();
  std::vector<Obstacle> out;
  const int rows = grid.rows, cols = grid.cols;
  std::vector<int> label(static_cast<size_t>(rows) * cols, -1);
  std::vector<int> stack, members;
  for (int start = 0; start < rows * cols; ++start) {
    if (label[start] >= 0 || decision.solid.data[start] == 0) continue;
    members.clear();
    stack.assign(1, start);
    label[start] = start;
    bool supported = false;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      members.push_back(i);
      supported |= decision.solid.data[i] == 2;
      const int r = i / cols, c = i % cols;
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || cc < 0 || rr >= rows || cc >= cols) continue;
          const int j = rr * cols + cc;
          if (label[j] >= 0 || decision.solid.data[j] == 0) continue;
          label[j] = start;
          stack.push_back(j);
        }
    }
    if (!supported) continue;
    Obstacle o;
    int r0 = rows, r1 = -1, c0 = cols, c1 = -1;
    double sx = 0, sz = 0, conf = 0;
    long conf_n = 0;
    for (const int i : members) {
      const CellStats& st = grid.cells[i];
      const int r = i / cols, c = i % cols;
      r0 = std::min(r0, r), r1 = std::max(r1, r), c0 = std::min(c0, c), c1 = std::max(c1, c);
      o.points += st.high_nonveg;
      sx += st.nonveg_sum_x, sz += st.nonveg_sum_z;
      o.height = std::max(o.height, static_cast<double>(st.max_height_nonveg));
      conf += st.confidence_sum, conf_n += st.confidence_count;
      grid.classes.data[i] = static_cast<std::uint8_t>(CellClass::kSolid);
    }
    o.cells = static_cast<int>(members.size());
    o.x = sx / o.points, o.z = sz / o.points;
    o.x_min = grid.x_min + c0 * grid.cell_size, o.x_max = grid.x_min + (c1 + 1) * grid.cell_size;
    o.z_min = grid.z_min + r0 * grid.cell_size, o.z_max = grid.z_min + (r1 + 1) * grid.cell_size;
    o.width = o.x_max - o.x_min, o.depth = o.z_max - o.z_min;
    o.distance = std::hypot(o.x, o.z);
    o.mean_confidence = conf_n ? conf / conf_n : -1.0;
    out.push_back(o);
  }
  std::sort(out.begin(), out.end(),
            [](const Obstacle& a, const Obstacle& b) { return a.distance < b.distance; });
  return out;
}

}  // namespace msstereo
