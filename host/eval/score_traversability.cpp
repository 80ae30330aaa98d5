// Traversability against a simulated scene's truth (scene.yaml): which solid objects have an
// obstacle entry (one of its solid cells) within 15 cm of their footprint, solid cells in grass
// patches away from any solid object, and the free-space accuracy. Footprints are in the scene's
// ground frame (x right, z forward, horizontal); the map's z runs along the fitted ground, which
// differs by under 1 % on the simulator's slopes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "eval/score_traversability.hpp"
#include "msstereo/scene_scores.hpp"
#include "msstereo/traversability.hpp"
#include "msstereo/traversability_files.hpp"

namespace msstereo {
namespace {

constexpr double kDegree = M_PI / 180.0;
constexpr double kHedgeRelief = 0.15;  // the renderer's hedge faces bulge this far forward

bool isSolid(const SceneObject& o) {
  return o.kind != SceneObject::Kind::kHedge && materialClass(o.material) != kClassVegetation;
}

double rectDistance(double x, double z, double x0, double x1, double z0, double z1) {
  const double dx = std::max({x0 - x, 0.0, x - x1}), dz = std::max({z0 - z, 0.0, z - z1});
  return std::hypot(dx, dz);
}

// Distance from (x, z) to the object's footprint (0 inside).
double footprintDistance(const SceneObject& o, double x, double z) {
  switch (o.kind) {
    case SceneObject::Kind::kCylinder:
      return std::max(0.0, std::hypot(x - o.x, z - o.z) - o.radius);
    case SceneObject::Kind::kPanel:
      return rectDistance(x, z, o.x0, o.x1, o.z0, o.z0 + o.length * std::cos(o.tilt_deg * kDegree));
    case SceneObject::Kind::kHedge:  // its face bulges forward; behind it nothing is seen
      return rectDistance(x, z, o.x0, o.x1, o.z0 - kHedgeRelief,
                          std::numeric_limits<double>::infinity());
    default:
      return rectDistance(x, z, o.x0, o.x1, o.z0, o.z1);
  }
}

void footprintCentre(const SceneObject& o, double& x, double& z) {
  if (o.kind == SceneObject::Kind::kCylinder) {
    x = o.x, z = o.z;
  } else if (o.kind == SceneObject::Kind::kPanel) {
    x = 0.5 * (o.x0 + o.x1), z = o.z0 + 0.5 * o.length * std::cos(o.tilt_deg * kDegree);
  } else {
    x = 0.5 * (o.x0 + o.x1), z = 0.5 * (o.z0 + o.z1);
  }
}

// Whether the ground point (x, z), raised by `lift`, is seen by the left camera (the renderer's
// pinhole model) below the gray card.
bool inView(const SceneSpec& s, double x, double z, double lift) {
  const SceneRig& r = s.rig;
  const double p = r.pitch_deg * kDegree;
  const double y = s.ground_slope * z + s.ground_cross_slope * x + lift - r.height_m;
  const double depth = z * std::cos(p) - y * std::sin(p);
  if (depth <= 0.05) return false;
  const double down = -y * std::cos(p) - z * std::sin(p);
  const double u = 0.5 * (r.width - 1) + r.focal_px * x / depth;
  const double v = 0.5 * (r.height - 1) + r.focal_px * down / depth;
  return u >= 0 && u <= r.width - 1 && v >= r.gray_card_rows && v <= r.height - 1;
}

bool inGrass(const SceneSpec& s, double x, double z) {
  for (const GrassPatch& g : s.grass)
    if (x >= g.x0 && x <= g.x1 && z >= g.z0 && z <= g.z1) return true;
  return false;
}

double nearestSolid(const SceneSpec& s, double x, double z) {
  double best = std::numeric_limits<double>::infinity();
  for (const SceneObject& o : s.objects)
    if (isSolid(o)) best = std::min(best, footprintDistance(o, x, z));
  return best;
}

// Whether one of the obstacle's solid cells lies within `radius` of the object's footprint. Its
// cells, not its centre: parts of one structure (a panel on a rail and two supports) touch, so
// they form one obstacle whose centre is near none of the parts, and the mower still avoids
// every one of them.
bool obstacleNear(const TraversabilityGrid& g, const Obstacle& ob, const SceneObject& o,
                  double radius) {
  const auto solid = static_cast<std::uint8_t>(CellClass::kSolid);
  const double half = 0.5 * g.cell_size;
  for (int r = 0; r < g.rows; ++r) {
    const double z = g.cellZ(r);
    if (z < ob.z_min - half || z > ob.z_max + half) continue;
    for (int c = 0; c < g.cols; ++c) {
      const double x = g.cellX(c);
      if (x < ob.x_min - half || x > ob.x_max + half) continue;
      if (g.classes.at<std::uint8_t>(r, c) == solid && footprintDistance(o, x, z) <= radius)
        return true;
    }
  }
  return false;
}

double share(long part, long whole) {
  return whole ? 100.0 * part / whole : 0.0;
}

}  // namespace

TraversabilityScores scoreTraversability(const SceneSpec& scene, const TraversabilityOutput& out,
                                         double detect_radius, double false_radius) {
  TraversabilityScores s;
  const TraversabilityGrid& g = out.grid;
  const double x_max = g.x_min + g.cols * g.cell_size, z_max = g.z_min + g.rows * g.cell_size;
  for (const SceneObject& o : scene.objects) {
    if (!isSolid(o)) continue;
    SolidObjectScore os;
    os.name = o.name;
    double cx = 0, cz = 0;
    footprintCentre(o, cx, cz);
    os.distance = std::hypot(cx, cz);
    os.in_view = cx >= g.x_min && cx <= x_max && cz >= g.z_min && cz <= z_max &&
                 inView(scene, cx, cz, std::min(0.1, o.height) + o.y0);
    for (const Obstacle& ob : out.obstacles) {
      if (!obstacleNear(g, ob, o, detect_radius)) continue;
      const double e = std::hypot(ob.x - cx, ob.z - cz);
      if (!os.detected || e < os.position_error) os.position_error = e;
      os.detected = true;
    }
    s.objects.push_back(os);
  }
  const auto unknown = static_cast<std::uint8_t>(CellClass::kUnknown);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const double x = g.cellX(c), z = g.cellZ(r);
      const auto cls = static_cast<CellClass>(g.classes.at<std::uint8_t>(r, c));
      const double solid_distance = nearestSolid(scene, x, z);
      if (inGrass(scene, x, z) && solid_distance > false_radius && cls != CellClass::kUnknown) {
        ++s.grass_cells;
        s.false_solid_cells += cls == CellClass::kSolid;
      }
      // Truly free or grass: away from every object (hedges included) and in the view.
      bool free = solid_distance > false_radius;
      for (const SceneObject& o : scene.objects)
        free = free && (isSolid(o) || footprintDistance(o, x, z) > false_radius);
      if (!free || !inView(scene, x, z, 0.0)) continue;
      ++s.free_in_view;
      if (g.classes.at<std::uint8_t>(r, c) == unknown) continue;
      ++s.free_cells;
      s.free_correct += cls == CellClass::kFree || cls == CellClass::kGrass;
    }
  for (const Obstacle& ob : out.obstacles)
    s.false_obstacles +=
        inGrass(scene, ob.x, ob.z) && nearestSolid(scene, ob.x, ob.z) > false_radius;
  s.false_obstacle_share = share(s.false_solid_cells, s.grass_cells);
  s.free_space_accuracy = share(s.free_correct, s.free_cells);
  return s;
}

nlohmann::json traversabilityScoresJson(const TraversabilityScores& s) {
  nlohmann::json objects = nlohmann::json::array();
  for (const SolidObjectScore& o : s.objects)
    objects.push_back({{"name", o.name},
                       {"distance", o.distance},
                       {"in_view", o.in_view},
                       {"detected", o.detected},
                       {"position_error",
                        o.detected ? nlohmann::json(o.position_error) : nlohmann::json(nullptr)}});
  return {{"objects", objects},
          {"grass_cells", s.grass_cells},
          {"false_solid_cells", s.false_solid_cells},
          {"false_obstacle_share", s.false_obstacle_share},
          {"false_obstacles", s.false_obstacles},
          {"free_cells", s.free_cells},
          {"free_correct", s.free_correct},
          {"free_space_accuracy", s.free_space_accuracy},
          {"free_in_view", s.free_in_view},
          {"free_coverage", share(s.free_cells, s.free_in_view)}};
}

void printTraversabilityScores(const TraversabilityScores& s) {
  // One record per line, a keyword first, so tools/traversability_table.sh can add them up.
  std::printf("%-7s %-22s %7s %8s %9s %9s\n", "", "solid object", "dist m", "in view", "detected",
              "error m");
  for (const SolidObjectScore& o : s.objects) {
    std::printf("%-7s %-22s %7.2f %8s %9s ", "object", o.name.c_str(), o.distance,
                o.in_view ? "yes" : "no", o.detected ? "yes" : "no");
    if (o.detected)
      std::printf("%9.3f\n", o.position_error);
    else
      std::printf("%9s\n", "-");
  }
  std::printf(
      "grass   %ld known cells in grass patches > 20 cm from solids, %ld solid: false "
      "obstacle share %.2f %%, %ld obstacle entries there\n",
      s.grass_cells, s.false_solid_cells, s.false_obstacle_share, s.false_obstacles);
  std::printf(
      "free    %ld known truly free/grass cells, %ld marked free or grass: free-space "
      "accuracy %.2f %% (%ld in view, %.1f %% known)\n",
      s.free_cells, s.free_correct, s.free_space_accuracy, s.free_in_view,
      share(s.free_cells, s.free_in_view));
}

}  // namespace msstereo
