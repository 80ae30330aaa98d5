// The built-in scenes: the paper's four experiments (a tree trunk with grass and bare patches,
// tall vegetation with blossoms, a post in front of a hedge, an 8 mm screw rod in front of a hedge)
// and harder cases (the rod at 3 m, tall grass hiding obstacles, a solar-panel edge), then the
// traversability cases. The rig is
// the default one (1280x1024, f = 1100 px, 48 mm baseline, 0.5 m above the ground).
#include <functional>
#include <map>

#include "msstereo/scene.hpp"

namespace msstereo {
namespace {

SceneObject hedge(double x0, double x1, double z0, double height) {
  SceneObject o;
  o.kind = SceneObject::Kind::kHedge;
  o.name = "hedge";
  o.material = SceneMaterial::kHedge;
  o.x0 = x0, o.x1 = x1, o.z0 = z0, o.z1 = z0 + 1.0, o.height = height;
  return o;
}

SceneObject cylinder(const std::string& name, SceneMaterial m, double x, double z, double radius,
                     double height, bool thin) {
  SceneObject o;
  o.kind = SceneObject::Kind::kCylinder;
  o.name = name;
  o.material = m;
  o.x = x, o.z = z, o.radius = radius, o.height = height, o.thin = thin;
  return o;
}

SceneObject box(const std::string& name, SceneMaterial m, double x0, double x1, double z0,
                double z1, double height, bool thin, double y0 = 0) {
  SceneObject o;
  o.kind = SceneObject::Kind::kBox;
  o.name = name;
  o.material = m;
  o.x0 = x0, o.x1 = x1, o.z0 = z0, o.z1 = z1, o.height = height, o.thin = thin, o.y0 = y0;
  return o;
}

// An 8 mm threaded rod (M8), as staked out in the paper's test field.
SceneObject screwRod(double x, double z) {
  return cylinder("screw_rod_8mm", SceneMaterial::kGalvanisedSteel, x, z, 0.004, 1.4, true);
}

GrassPatch grass(double x0, double x1, double z0, double z1, double density, double h0, double h1) {
  GrassPatch g;
  g.x0 = x0, g.x1 = x1, g.z0 = z0, g.z1 = z1, g.density = density;
  g.height_min = h0, g.height_max = h1;
  return g;
}

// Short tufts scattered over the lawn in front of the rig.
void addTufts(SceneSpec& s, double z_max) {
  const double spots[][2] = {{-0.9, 1.3}, {0.6, 1.2}, {-0.3, 1.9}, {1.0, 2.1},
                             {-1.3, 2.6}, {0.2, 2.9}, {1.5, 3.3},  {-0.6, 3.6}};
  for (const auto& p : spots) {
    if (p[1] > z_max) continue;
    s.grass.push_back(grass(p[0] - 0.18, p[0] + 0.18, p[1] - 0.15, p[1] + 0.15, 1400, 0.05, 0.2));
  }
}

SceneSpec trunkGrass() {
  SceneSpec s;
  s.name = "trunk-grass";
  s.description = "paper experiment 1: a tree trunk on a lawn with grass tufts and bare patches";
  s.lawn_cover = 0.45;
  s.gravel_cover = 0.1;
  s.objects.push_back(cylinder("trunk", SceneMaterial::kMossyBark, 0.35, 2.4, 0.15, 4.0, false));
  s.objects.push_back(cylinder("far_trunk", SceneMaterial::kMossyBark, -1.7, 4.6, 0.1, 4.0, false));
  s.objects.push_back(hedge(-6, 6, 6.0, 1.8));
  addTufts(s, 5);
  return s;
}

SceneSpec tallVegetation() {
  SceneSpec s;
  s.name = "tall-vegetation";
  s.description = "paper experiment 2: tall grass, some dry, with blossoms, in front of a hedge";
  s.lawn_cover = 0.6;
  GrassPatch g = grass(-1.5, 1.5, 1.3, 2.6, 450, 0.25, 0.75);
  g.dry_fraction = 0.25;
  g.blossoms = 0.2;
  g.lean = 0.25;
  s.grass.push_back(g);
  s.objects.push_back(hedge(-5, 5, 4.5, 1.6));
  return s;
}

SceneSpec postHedge() {
  SceneSpec s;
  s.name = "post-hedge";
  s.description = "paper experiment 3: a painted wooden post at 1.6 m in front of a hedge";
  s.lawn_cover = 0.55;
  s.objects.push_back(
      box("post", SceneMaterial::kPaintedWood, -0.15, -0.07, 1.6, 1.68, 1.0, false));
  s.objects.push_back(hedge(-4, 4, 3.2, 1.3));
  addTufts(s, 3);
  return s;
}

SceneSpec rodHedge() {
  SceneSpec s;
  s.name = "rod-hedge";
  s.description = "paper experiment 4: an 8 mm screw rod at 1 m in front of a hedge";
  s.lawn_cover = 0.6;
  s.objects.push_back(screwRod(0.08, 1.0));
  s.objects.push_back(hedge(-4, 4, 2.4, 1.1));
  addTufts(s, 2.3);
  return s;
}

SceneSpec rod3m() {
  SceneSpec s;
  s.name = "rod-3m";
  s.description = "harder: the 8 mm screw rod at 3 m (under 3 px wide) in front of a hedge";
  s.lawn_cover = 0.6;
  s.objects.push_back(screwRod(-0.2, 3.0));
  s.objects.push_back(hedge(-5, 5, 5.0, 1.5));
  addTufts(s, 4.5);
  return s;
}

SceneSpec tallGrassOcclusion() {
  SceneSpec s;
  s.name = "tall-grass-occlusion";
  s.description = "harder: tall grass half hiding a post and a screw rod";
  s.lawn_cover = 0.5;
  s.objects.push_back(box("post", SceneMaterial::kPaintedWood, 0.1, 0.18, 2.6, 2.68, 0.9, false));
  s.objects.push_back(screwRod(-0.5, 2.2));
  GrassPatch g = grass(-1.6, 1.6, 1.4, 2.15, 700, 0.3, 0.6);
  g.dry_fraction = 0.1;
  s.grass.push_back(g);
  s.objects.push_back(hedge(-5, 5, 4.5, 1.5));
  return s;
}

SceneSpec solarPanel() {
  SceneSpec s;
  s.name = "solar-panel";
  s.description = "harder: the lower edge of a tilted solar panel on a galvanised frame, on gravel";
  s.lawn_cover = 0.3;
  s.gravel_cover = 0.6;
  SceneObject p;
  p.kind = SceneObject::Kind::kPanel;
  p.name = "solar_panel";
  p.material = SceneMaterial::kSolarGlass;
  p.x0 = -1.0, p.x1 = 1.2, p.z0 = 2.2, p.y0 = 0.45, p.length = 1.0, p.tilt_deg = 25;
  s.objects.push_back(p);
  s.objects.push_back(
      box("rail", SceneMaterial::kGalvanisedSteel, -1.0, 1.2, 2.16, 2.2, 0.04, true, 0.41));
  s.objects.push_back(
      box("support_left", SceneMaterial::kGalvanisedSteel, -0.9, -0.86, 2.2, 2.24, 0.45, true));
  s.objects.push_back(
      box("support_right", SceneMaterial::kGalvanisedSteel, 1.06, 1.1, 2.2, 2.24, 0.45, true));
  s.objects.push_back(hedge(-6, 6, 6.0, 2.0));
  addTufts(s, 2.0);
  return s;
}

// Traversability cases (README "Traversability"): obstacles at known distances, a rod hidden in
// tall grass, low-NDVI plants without any obstacle, and sloped ground. Lateral positions are
// staggered so no object hides another.
SceneSpec postsDistances() {
  SceneSpec s;
  s.name = "posts-1-4m";
  s.description = "traversability: painted posts at 1, 2, 3 and 4 m on a lawn, hedge at 6 m";
  s.lawn_cover = 0.5;
  const double spots[][2] = {{-0.1, 1.0}, {0.45, 2.0}, {-0.85, 3.0}, {1.3, 4.0}};
  for (const auto& p : spots)
    s.objects.push_back(box("post", SceneMaterial::kPaintedWood, p[0] - 0.04, p[0] + 0.04,
                            p[1] - 0.04, p[1] + 0.04, 1.0, false));
  s.objects.push_back(hedge(-6, 6, 6.0, 1.6));
  return s;
}

SceneSpec rodsDistances() {
  SceneSpec s;
  s.name = "rods-1-4m";
  s.description = "traversability: 8 mm screw rods at 1, 2, 3 and 4 m on a lawn, hedge at 6 m";
  s.lawn_cover = 0.5;
  const double spots[][2] = {{0.35, 1.0}, {-0.45, 2.0}, {0.9, 3.0}, {-1.4, 4.0}};
  for (const auto& p : spots) s.objects.push_back(screwRod(p[0], p[1]));
  s.objects.push_back(hedge(-6, 6, 6.0, 1.6));
  return s;
}

SceneSpec rodTallGrass() {
  SceneSpec s;
  s.name = "rod-in-tall-grass";
  s.description = "traversability: an 8 mm screw rod standing inside tall grass at 2 m";
  s.lawn_cover = 0.55;
  s.objects.push_back(screwRod(0.1, 2.0));
  GrassPatch g = grass(-1.2, 1.2, 1.5, 2.6, 600, 0.3, 0.6);
  g.dry_fraction = 0.1;
  s.grass.push_back(g);
  s.objects.push_back(hedge(-5, 5, 5.0, 1.5));
  return s;
}

SceneSpec blossomsDryGrass() {
  SceneSpec s;
  s.name = "blossoms-dry-grass";
  s.description = "traversability: blossoms and dry grass (low NDVI) without any solid object";
  s.lawn_cover = 0.5;
  GrassPatch dry = grass(-1.4, 0.0, 1.2, 2.8, 500, 0.1, 0.4);
  dry.dry_fraction = 0.8;
  s.grass.push_back(dry);
  GrassPatch flowers = grass(0.1, 1.5, 1.4, 3.2, 450, 0.15, 0.45);
  flowers.dry_fraction = 0.2;
  flowers.blossoms = 0.5;
  s.grass.push_back(flowers);
  s.objects.push_back(hedge(-6, 6, 5.5, 1.6));
  return s;
}

SceneSpec slope() {
  SceneSpec s;
  s.name = "slope";
  s.description = "traversability: ground rising 12 % away from the rig, a post and a rod";
  s.ground_slope = 0.12;
  s.lawn_cover = 0.5;
  s.objects.push_back(box("post", SceneMaterial::kPaintedWood, 0.3, 0.38, 2.5, 2.58, 1.0, false));
  s.objects.push_back(screwRod(-0.35, 1.5));
  s.objects.push_back(hedge(-6, 6, 5.5, 1.6));
  addTufts(s, 4);
  return s;
}

SceneSpec crossSlope() {
  SceneSpec s;
  s.name = "cross-slope";
  s.description = "traversability: ground rising 10 % to the right, a rod and a post";
  s.ground_cross_slope = 0.1;
  s.lawn_cover = 0.5;
  s.objects.push_back(screwRod(0.3, 2.0));
  s.objects.push_back(box("post", SceneMaterial::kPaintedWood, -0.7, -0.62, 3.0, 3.08, 1.0, false));
  s.objects.push_back(hedge(-6, 6, 5.5, 1.6));
  addTufts(s, 4);
  return s;
}

// The sky mask's hard case: bright, plain white surfaces that reach into the sky rows, under a
// grey overcast sky of about their brightness, behind the rig's gray card.
SceneSpec whiteWallOvercast() {
  SceneSpec s;
  s.name = "white-wall-overcast";
  s.description = "sky test: a white wall at 9 m and a white van at 6 m under an overcast sky";
  s.clouds = 1.0;
  s.ambient = 0.75;  // overcast: the light is mostly diffuse
  s.lawn_cover = 0.5;
  s.objects.push_back(
      box("white_wall", SceneMaterial::kWhitePaint, -3.0, 0.8, 9.0, 9.3, 2.2, false));
  s.objects.push_back(
      box("white_van", SceneMaterial::kWhitePaint, 1.6, 3.4, 6.0, 10.5, 2.0, false));
  s.objects.push_back(hedge(-8, 8, 12.0, 1.4));
  addTufts(s, 4);
  return s;
}

const std::map<std::string, std::function<SceneSpec()>>& registry() {
  static const std::map<std::string, std::function<SceneSpec()>> scenes = {
      {"trunk-grass", trunkGrass},
      {"tall-vegetation", tallVegetation},
      {"post-hedge", postHedge},
      {"rod-hedge", rodHedge},
      {"rod-3m", rod3m},
      {"tall-grass-occlusion", tallGrassOcclusion},
      {"solar-panel", solarPanel},
      {"posts-1-4m", postsDistances},
      {"rods-1-4m", rodsDistances},
      {"rod-in-tall-grass", rodTallGrass},
      {"blossoms-dry-grass", blossomsDryGrass},
      {"slope", slope},
      {"cross-slope", crossSlope},
      {"white-wall-overcast", whiteWallOvercast},
  };
  return scenes;
}

}  // namespace

std::vector<std::string> namedSceneNames() {
  // The paper's four first, then the harder ones.
  return {"trunk-grass", "tall-vegetation",      "post-hedge",         "rod-hedge",
          "rod-3m",      "tall-grass-occlusion", "solar-panel",        "posts-1-4m",
          "rods-1-4m",   "rod-in-tall-grass",    "blossoms-dry-grass", "slope",
          "cross-slope", "white-wall-overcast"};
}

SceneSpec namedScene(const std::string& name) {
  const auto it = registry().find(name);
  if (it == registry().end()) {
    std::string known;
    for (const std::string& n : namedSceneNames()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("unknown scene '" + name + "' (known: " + known + ")");
  }
  return it->second();
}

}  // namespace msstereo
