// Scene descriptions (YAML), presets, and the procedural scene builder.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::sim {
namespace {

using synth::Material;

// ---- YAML reading with errors naming source and field -------------------------------------------
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    throw Error(source_, field + ": " + problem);
  }
  void checkKeys(const YAML::Node& map, const std::string& field, const std::set<std::string>& allowed) const {
    if (!map.IsMap()) fail(field, "expected a mapping");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) fail(field.empty() ? key : field + "." + key, "unknown field");
    }
  }
  double number(const YAML::Node& map, const std::string& key, const std::string& field, double def,
                double lo, double hi) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field + "." + key, "expected a number");
    }
    if (!std::isfinite(v) || v < lo || v > hi)
      fail(field + "." + key, "must be in [" + fmt(lo) + ", " + fmt(hi) + "]");
    return v;
  }
  int integer(const YAML::Node& map, const std::string& key, const std::string& field, int def, int hi) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    long v = 0;
    try {
      v = n.as<long>();
    } catch (const YAML::Exception&) {
      fail(field + "." + key, "expected an integer");
    }
    if (v < 0 || v > hi) fail(field + "." + key, "must be in [0, " + std::to_string(hi) + "]");
    return static_cast<int>(v);
  }
  bool boolean(const YAML::Node& map, const std::string& key, const std::string& field, bool def) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(field + "." + key, "expected true or false");
    }
  }
  Range2 range(const YAML::Node& map, const std::string& key, const std::string& field, Range2 def,
               double lo, double hi) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    const std::string f = field + "." + key;
    Range2 r;
    try {
      if (n.IsSequence()) {
        if (n.size() != 2) fail(f, "expected [min, max]");
        r = {n[0].as<double>(), n[1].as<double>()};
      } else {
        r.lo = r.hi = n.as<double>();
      }
    } catch (const YAML::Exception&) {
      fail(f, "expected a number or [min, max]");
    }
    if (!(r.lo <= r.hi) || r.lo < lo || r.hi > hi || !std::isfinite(r.lo) || !std::isfinite(r.hi))
      fail(f, "needs min <= max within [" + fmt(lo) + ", " + fmt(hi) + "]");
    return r;
  }
  Material material(const YAML::Node& map, const std::string& key, const std::string& field, Material def) const {
    const YAML::Node n = map[key];
    if (!n) return def;
    std::string name;
    try {
      name = n.as<std::string>();
    } catch (const YAML::Exception&) {
      fail(field + "." + key, "expected a material name");
    }
    for (const synth::MaterialInfo& info : synth::materialInfos())
      if (info.name == name && info.material != Material::Sky) return info.material;
    fail(field + "." + key, "unknown material '" + name + "'");
  }

 private:
  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  std::string source_;
};

const char* const kForestTrail = R"(# Forest trail: a sand trail through mixed trees and bushes on bumpy soil.
name: forest-trail
terrain: {extent: 80, cell: 0.5, slope: [0.01, 0.0], bumps: {count: 60, height: [0.1, 0.5], radius: [1.0, 4.0]},
          material: dry_soil}
trail: {width: 2.2, material: sand, wiggle: 2.0}
grass: {cover: 0.45, height: [0.08, 0.25], density: 45, material: green_grass}
trees: {count: 70, height: [7, 16], canopy_radius: [1.8, 3.5], density: 2.5}
bushes: {count: 45, radius: [0.4, 1.3], density: 6}
objects: {humans: 1, rocks: 14, puddles: 2}
placement_radius: 30
sun: {elevation: 50, azimuth: 140}
)";

const char* const kCornField = R"(# Corn field: a dirt track between rows of maize, a utility line, a parked vehicle.
name: corn-field
terrain: {extent: 80, cell: 0.5, slope: [0.0, 0.005], bumps: {count: 15, height: [0.05, 0.15], radius: [2, 5]},
          material: dry_soil}
trail: {width: 3.0, material: dry_soil, wiggle: 0.3}
grass: {cover: 0.15, height: [0.05, 0.15], density: 40, material: green_grass}
corn: {rows: 10, row_spacing: 0.75, plant_spacing: 0.35, height: [1.9, 2.6]}
trees: {count: 3, height: [8, 12], canopy_radius: [2.5, 4.0], density: 2.5}
objects: {poles: 3, vehicles: 1, humans: 1}
placement_radius: 35
sun: {elevation: 40, azimuth: 120}
)";

const char* const kCampus = R"(# Campus: asphalt road, buildings, walls, lawns, a few trees, people, cars, lamp poles.
name: campus
terrain: {extent: 80, cell: 1.0, material: green_grass}
trail: {width: 6.0, material: asphalt, wiggle: 0.0}
grass: {cover: 0.8, height: [0.04, 0.08], density: 60, material: green_grass}
trees: {count: 10, height: [6, 12], canopy_radius: [2.0, 3.5], density: 3}
bushes: {count: 14, radius: [0.5, 1.0], density: 8}
objects: {buildings: 5, walls: 3, fences: 1, poles: 4, humans: 4, vehicles: 3, puddles: 1}
placement_radius: 35
sun: {elevation: 55, azimuth: 150}
)";

const char* const kOffRoad = R"(# Off-road with tall grass: bumps and ditches, tall dry grass, bushes, a barbed-wire fence.
name: off-road-tall-grass
terrain: {extent: 80, cell: 0.5, slope: [0.02, -0.01], bumps: {count: 50, height: [0.15, 0.6], radius: [1.5, 5.0]},
          ditches: {count: 2, depth: [0.3, 0.6], width: [0.8, 1.6]}, material: dry_soil}
trail: {width: 2.0, material: dry_soil, wiggle: 1.5}
grass: {cover: 0.6, height: [0.1, 0.3], density: 40, material: green_grass}
tall_grass: {cover: 0.45, height: [0.9, 1.6], density: 6, material: dry_grass}
trees: {count: 8, height: [6, 12], canopy_radius: [1.5, 3.0], density: 3}
bushes: {count: 30, radius: [0.5, 1.5], density: 5}
objects: {fences: 2, barbed_wire: true, rocks: 12, puddles: 3}
placement_radius: 35
sun: {elevation: 35, azimuth: 110}
)";

}  // namespace

std::vector<std::string> presetNames() { return {"forest-trail", "corn-field", "campus", "off-road-tall-grass"}; }

std::string presetYaml(std::string_view name) {
  if (name == "forest-trail") return kForestTrail;
  if (name == "corn-field") return kCornField;
  if (name == "campus") return kCampus;
  if (name == "off-road-tall-grass") return kOffRoad;
  throw Error("preset", "unknown preset '" + std::string(name) +
                            "' (known: forest-trail, corn-field, campus, off-road-tall-grass)");
}

SceneDescription presetDescription(std::string_view name) {
  return parseSceneDescription(presetYaml(name), "preset:" + std::string(name));
}

SceneDescription loadSceneDescription(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string(), "cannot open scene description");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseSceneDescription(ss.str(), file.string());
}

namespace {

// The description in a parsed YAML tree; yaml-cpp conversions that still throw (a key that is
// not a plain scalar, a name that is a mapping) are turned into errors by the caller.
SceneDescription describeScene(const YAML::Node& root, const std::string& source) {
  const Reader r(source);
  SceneDescription d;
  if (!root || root.IsNull()) r.fail("(root)", "empty scene description");
  r.checkKeys(root, "", {"name", "terrain", "trail", "grass", "tall_grass", "corn", "trees", "bushes",
                         "objects", "placement_radius", "sun"});
  if (root["name"]) d.name = root["name"].as<std::string>();
  if (const YAML::Node t = root["terrain"]) {
    r.checkKeys(t, "terrain", {"extent", "cell", "slope", "bumps", "ditches", "material"});
    d.extentM = r.number(t, "extent", "terrain", d.extentM, 10.0, 400.0);
    d.cellM = r.number(t, "cell", "terrain", d.cellM, 0.1, 5.0);
    if (d.extentM / d.cellM > 1000) r.fail("terrain.cell", "too fine for the extent (more than 1000 cells per side)");
    if (const YAML::Node s = t["slope"]) {
      if (!s.IsSequence() || s.size() != 2) r.fail("terrain.slope", "expected [dz/dx, dz/dy]");
      try {
        d.slopeX = s[0].as<double>();
        d.slopeY = s[1].as<double>();
      } catch (const YAML::Exception&) {
        r.fail("terrain.slope", "expected [dz/dx, dz/dy]");
      }
      if (std::fabs(d.slopeX) > 0.5 || std::fabs(d.slopeY) > 0.5) r.fail("terrain.slope", "must be within +-0.5");
    }
    if (const YAML::Node b = t["bumps"]) {
      r.checkKeys(b, "terrain.bumps", {"count", "height", "radius"});
      d.bumps = r.integer(b, "count", "terrain.bumps", 0, 10000);
      d.bumpHeight = r.range(b, "height", "terrain.bumps", d.bumpHeight, -5.0, 5.0);
      d.bumpRadius = r.range(b, "radius", "terrain.bumps", d.bumpRadius, 0.1, 50.0);
    }
    if (const YAML::Node b = t["ditches"]) {
      r.checkKeys(b, "terrain.ditches", {"count", "depth", "width"});
      d.ditches = r.integer(b, "count", "terrain.ditches", 0, 20);
      d.ditchDepth = r.range(b, "depth", "terrain.ditches", d.ditchDepth, 0.0, 5.0);
      d.ditchWidth = r.range(b, "width", "terrain.ditches", d.ditchWidth, 0.1, 20.0);
    }
    d.ground = r.material(t, "material", "terrain", d.ground);
  }
  if (const YAML::Node t = root["trail"]) {
    r.checkKeys(t, "trail", {"width", "material", "wiggle"});
    d.trailWidth = r.number(t, "width", "trail", d.trailWidth, 0.0, 30.0);
    d.trailMaterial = r.material(t, "material", "trail", d.trailMaterial);
    d.trailWiggle = r.number(t, "wiggle", "trail", d.trailWiggle, 0.0, 20.0);
  }
  auto veg = [&](const char* key, double& cover, Range2& height, double& density, Material& m, double maxH) {
    if (const YAML::Node g = root[key]) {
      r.checkKeys(g, key, {"cover", "height", "density", "material"});
      cover = r.number(g, "cover", key, cover, 0.0, 1.0);
      height = r.range(g, "height", key, height, 0.01, maxH);
      density = r.number(g, "density", key, density, 0.01, 1000.0);
      m = r.material(g, "material", key, m);
    }
  };
  veg("grass", d.grassCover, d.grassHeight, d.grassDensity, d.grassMaterial, 0.6);
  veg("tall_grass", d.tallGrassCover, d.tallGrassHeight, d.tallGrassDensity, d.tallGrassMaterial, 3.0);
  if (const YAML::Node c = root["corn"]) {
    r.checkKeys(c, "corn", {"rows", "row_spacing", "plant_spacing", "height"});
    d.cornRows = r.integer(c, "rows", "corn", 0, 60);
    d.cornRowSpacing = r.number(c, "row_spacing", "corn", d.cornRowSpacing, 0.3, 5.0);
    d.cornPlantSpacing = r.number(c, "plant_spacing", "corn", d.cornPlantSpacing, 0.1, 5.0);
    d.cornHeight = r.range(c, "height", "corn", d.cornHeight, 0.3, 5.0);
  }
  if (const YAML::Node t = root["trees"]) {
    r.checkKeys(t, "trees", {"count", "height", "canopy_radius", "density"});
    d.trees = r.integer(t, "count", "trees", 0, 5000);
    d.treeHeight = r.range(t, "height", "trees", d.treeHeight, 1.0, 60.0);
    d.canopyRadius = r.range(t, "canopy_radius", "trees", d.canopyRadius, 0.2, 20.0);
    d.canopyDensity = r.number(t, "density", "trees", d.canopyDensity, 0.01, 1000.0);
  }
  if (const YAML::Node b = root["bushes"]) {
    r.checkKeys(b, "bushes", {"count", "radius", "density"});
    d.bushes = r.integer(b, "count", "bushes", 0, 5000);
    d.bushRadius = r.range(b, "radius", "bushes", d.bushRadius, 0.1, 10.0);
    d.bushDensity = r.number(b, "density", "bushes", d.bushDensity, 0.01, 1000.0);
  }
  if (const YAML::Node o = root["objects"]) {
    r.checkKeys(o, "objects", {"buildings", "walls", "fences", "poles", "humans", "vehicles", "rocks",
                               "puddles", "barbed_wire"});
    d.buildings = r.integer(o, "buildings", "objects", 0, 200);
    d.walls = r.integer(o, "walls", "objects", 0, 200);
    d.fences = r.integer(o, "fences", "objects", 0, 200);
    d.poles = r.integer(o, "poles", "objects", 0, 200);
    d.humans = r.integer(o, "humans", "objects", 0, 200);
    d.vehicles = r.integer(o, "vehicles", "objects", 0, 200);
    d.rocks = r.integer(o, "rocks", "objects", 0, 2000);
    d.puddles = r.integer(o, "puddles", "objects", 0, 200);
    d.barbedWire = r.boolean(o, "barbed_wire", "objects", false);
  }
  d.placementRadius = r.number(root, "placement_radius", "placement_radius", d.placementRadius, 3.0, 200.0);
  // number() names the field as "<field>.<key>"; for top-level keys use the key itself.
  if (const YAML::Node s = root["sun"]) {
    r.checkKeys(s, "sun", {"elevation", "azimuth"});
    d.sun.sunElevationDeg = static_cast<float>(r.number(s, "elevation", "sun", d.sun.sunElevationDeg, 1.0, 90.0));
    d.sun.sunAzimuthDeg = static_cast<float>(r.number(s, "azimuth", "sun", d.sun.sunAzimuthDeg, -360.0, 360.0));
  }
  return d;
}

}  // namespace

SceneDescription parseSceneDescription(std::string_view yamlText, const std::string& source) {
  const auto where = [](const YAML::Exception& e) {
    return e.mark.is_null() ? std::string() : "line " + std::to_string(e.mark.line + 1) + ": ";
  };
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yamlText));
  } catch (const YAML::Exception& e) {
    throw Error(source, where(e) + e.msg);
  }
  try {
    return describeScene(root, source);
  } catch (const YAML::Exception& e) {
    // Found by fuzz/scene_fuzz.cpp: e.g. a mapping used as a key escaped as YAML::BadConversion.
    throw Error(source, where(e) + e.msg);
  }
}

// ---- builder -------------------------------------------------------------------------------------
namespace {

class Builder {
 public:
  Builder(const SceneDescription& d, std::uint64_t seed) : d_(d), eng_(seed ^ 0x51A5CE0E5ull) {}

  Scene build() {
    makeTrail();
    makeTerrain();
    grassTiles(d_.grassCover, d_.grassHeight, d_.grassDensity, d_.grassMaterial, 7.0f);
    grassTiles(d_.tallGrassCover, d_.tallGrassHeight, d_.tallGrassDensity, d_.tallGrassMaterial, 5.0f);
    corn();
    for (int i = 0; i < d_.trees; ++i) tree();
    for (int i = 0; i < d_.bushes; ++i) bush();
    for (int i = 0; i < d_.buildings; ++i) building();
    for (int i = 0; i < d_.walls; ++i) wall();
    for (int i = 0; i < d_.fences; ++i) fence();
    poles();
    for (int i = 0; i < d_.humans; ++i) human();
    for (int i = 0; i < d_.vehicles; ++i) vehicle();
    for (int i = 0; i < d_.rocks; ++i) rock();
    for (int i = 0; i < d_.puddles; ++i) puddle();
    Scene scene(std::move(prims_), std::move(terrain_), std::move(trail_), d_.sun, d_.ground);
    scene.setCoverLayers(std::move(cover_));
    return scene;
  }

 private:
  float uni(double a, double b) { return static_cast<float>(std::uniform_real_distribution<double>(a, b)(eng_)); }
  float uni(Range2 r) { return r.lo == r.hi ? static_cast<float>(r.lo) : uni(r.lo, r.hi); }
  bool chance(double p) { return uni(0.0, 1.0) < p; }
  std::uint32_t newInstance() { return nextInstance_++; }
  float tint() { return uni(0.8, 1.2); }

  float xMin() const { return -15.0f; }
  float xMax() const { return static_cast<float>(d_.extentM) - 15.0f; }
  float yHalf() const { return static_cast<float>(d_.extentM) * 0.5f; }

  void makeTrail() {
    const float lambda = uni(25.0, 45.0), phase = uni(0.0, 2.0 * M_PI);
    const float amp = static_cast<float>(d_.trailWiggle);
    for (float x = xMin(); x <= xMax() + 0.5f; x += 1.0f) {
      // Zero lateral offset at x = 0, where the robot starts.
      const float y = amp * (std::sin(2.0f * static_cast<float>(M_PI) * x / lambda + phase) - std::sin(phase));
      trail_.points.push_back({x, y, 0});
    }
    trail_.halfWidth = static_cast<float>(d_.trailWidth * 0.5);
    trail_.material = d_.trailMaterial;
  }

  void makeTerrain() {
    Terrain& T = terrain_;
    T.cell = static_cast<float>(d_.cellM);
    T.x0 = xMin();
    T.y0 = -yHalf();
    T.nx = static_cast<int>(std::ceil(d_.extentM / d_.cellM)) + 1;
    T.ny = T.nx;
    struct Bump { float x, y, h, r; };
    std::vector<Bump> bumps;
    for (int i = 0; i < d_.bumps; ++i)
      bumps.push_back({uni(xMin(), xMax()), uni(-yHalf(), yHalf()), uni(d_.bumpHeight), uni(d_.bumpRadius)});
    struct Ditch { float offset, depth, width; };
    std::vector<Ditch> ditches;
    for (int i = 0; i < d_.ditches; ++i) {
      const float side = (i % 2 == 0) ? 1.0f : -1.0f;  // alternate sides of the trail
      ditches.push_back({side * (trail_.halfWidth + uni(1.0, 3.0)), uni(d_.ditchDepth), uni(d_.ditchWidth)});
    }
    T.height.resize(static_cast<std::size_t>(T.nx) * T.ny);
    for (int j = 0; j < T.ny; ++j) {
      for (int i = 0; i < T.nx; ++i) {
        const float x = T.x0 + i * T.cell, y = T.y0 + j * T.cell;
        float h = static_cast<float>(d_.slopeX * x + d_.slopeY * y);
        const float dTrail = trail_.halfWidth > 0 ? trail_.distance(x, y) : kNoHit;
        float bumpSum = 0;
        for (const Bump& b : bumps) {
          const float dx = x - b.x, dy = y - b.y, r2 = dx * dx + dy * dy;
          if (r2 < 9 * b.r * b.r) bumpSum += b.h * std::exp(-0.5f * r2 / (b.r * b.r));
        }
        // The trail is graded: bumps fade out within 1 m of its edge.
        const float grade = trail_.halfWidth > 0 ? std::clamp((dTrail - trail_.halfWidth) / 1.0f, 0.0f, 1.0f) : 1.0f;
        h += bumpSum * grade;
        const float trailOffset = y - trail_.centreAt(x, nullptr).y;
        for (const Ditch& dt : ditches) {
          const float u = (trailOffset - dt.offset) / (0.5f * dt.width);
          h -= dt.depth * std::exp(-u * u);
        }
        T.height[static_cast<std::size_t>(j) * T.nx + i] = h;
      }
    }
    const std::uint32_t inst = newInstance();  // 1 = terrain
    for (int j = 0; j + 1 < T.ny; ++j) {
      for (int i = 0; i + 1 < T.nx; ++i) {
        auto v = [&](int a, int b) {
          return Vec3{T.x0 + a * T.cell, T.y0 + b * T.cell, T.height[static_cast<std::size_t>(b) * T.nx + a]};
        };
        Primitive p;
        p.shape = Shape::Triangle;
        p.cls = SimClass::Soil;
        p.material = d_.ground;
        p.instance = inst;
        p.a = v(i, j); p.b = v(i + 1, j); p.c = v(i + 1, j + 1);
        prims_.push_back(p);
        p.b = v(i + 1, j + 1); p.c = v(i, j + 1);
        prims_.push_back(p);
      }
    }
  }

  float ground(float x, float y) const { return terrain_.heightAt(x, y); }
  float trailDist(float x, float y) const { return trail_.halfWidth > 0 ? trail_.distance(x, y) : kNoHit; }

  // A random site off the trail (clearance beyond its edge), in front of / around the start.
  Vec3 site(float clearance) {
    const float R = static_cast<float>(d_.placementRadius);
    Vec3 p;
    for (int k = 0; k < 100; ++k) {
      p = {uni(-5.0, R + 10.0), uni(-R, R), 0};
      if (trailDist(p.x, p.y) > trail_.halfWidth + clearance) break;
    }
    p.z = ground(p.x, p.y);
    return p;
  }

  void add(Primitive p) { prims_.push_back(p); }
  Primitive capsule(Vec3 a, Vec3 b, float r, SimClass c, Material m, std::uint32_t inst, float t) {
    Primitive p;
    p.shape = Shape::Capsule; p.a = a; p.b = b; p.radius = r; p.cls = c; p.material = m; p.instance = inst; p.tint = t;
    return p;
  }
  Primitive shape(Shape s, Vec3 centre, Vec3 half, float yaw, SimClass c, Material m, std::uint32_t inst, float t) {
    Primitive p;
    p.shape = s; p.a = centre; p.b = half; p.yaw = yaw; p.cls = c; p.material = m; p.instance = inst; p.tint = t;
    return p;
  }

  // Ground cover: a noise-field mask (patches of ~patchScale m) decides where the layer grows;
  // 2 x 2 m slab tiles (tight z bounds on sloped ground) are placed where the mask is on.
  void grassTiles(double cover, Range2 height, double density, Material m, float patchScale) {
    if (cover <= 0) return;
    CoverLayer layer;
    layer.key = eng_();
    layer.cell = patchScale;
    {  // threshold = (1 - cover) quantile of the field (sampled)
      std::vector<float> v;
      for (int j = 0; j < 80; ++j)
        for (int i = 0; i < 80; ++i)
          v.push_back(layer.field(xMin() + (i + 0.5f) * static_cast<float>(d_.extentM) / 80, -yHalf() + (j + 0.5f) * static_cast<float>(d_.extentM) / 80));
      std::sort(v.begin(), v.end());
      layer.threshold = cover >= 1 ? -1.0f : v[static_cast<std::size_t>((1.0 - cover) * (v.size() - 1))];
    }
    cover_.push_back(layer);
    const float layerTag = static_cast<float>(cover_.size());
    const float tile = 2.0f;
    for (float y = -yHalf(); y < yHalf(); y += tile) {
      for (float x = xMin(); x < xMax(); x += tile) {
        bool any = false;
        float zlo = kNoHit, zhi = -kNoHit;
        for (float sy = y; sy <= y + tile + 1e-3f; sy += 0.5f)
          for (float sx = x; sx <= x + tile + 1e-3f; sx += 0.5f) {
            any = any || (layer.covers(sx, sy) && trailDist(sx, sy) > trail_.halfWidth);
            const float z = ground(sx, sy);
            zlo = std::min(zlo, z);
            zhi = std::max(zhi, z);
          }
        if (!any) continue;
        // Height varies smoothly between tiles (a patch has one character).
        const float hf = valueNoise(layer.key ^ 0x4E16ull, x, y, 6.0f);
        const float h = static_cast<float>(height.lo + (height.hi - height.lo) * hf);
        Primitive p;
        p.shape = Shape::PorousSlab;
        p.cls = SimClass::Grass;
        p.material = m;
        p.instance = newInstance();
        p.tint = uni(0.9, 1.1);
        p.a = {x, y, zlo};
        p.b = {x + tile, y + tile, zhi + h};
        p.c = {layerTag, 1.0f, 0.0f};
        p.radius = h;
        p.density = static_cast<float>(density);
        add(p);
      }
    }
  }

  void corn() {
    if (d_.cornRows <= 0) return;
    const float R = static_cast<float>(d_.placementRadius);
    for (int side = -1; side <= 1; side += 2) {
      for (int row = 0; row < d_.cornRows; ++row) {
        const float offset = side * (trail_.halfWidth + 0.6f + row * static_cast<float>(d_.cornRowSpacing));
        for (float x = -5.0f; x < R + 10.0f; x += static_cast<float>(d_.cornPlantSpacing)) {
          if (chance(0.08)) continue;  // gaps in the row
          const float px = x + uni(-0.05, 0.05);
          const float py = trail_.centreAt(px, nullptr).y + offset + uni(-0.05, 0.05);
          const float z = ground(px, py), h = uni(d_.cornHeight);
          const std::uint32_t inst = newInstance();
          const float t = tint();
          const Vec3 top{px + uni(-0.1, 0.1), py + uni(-0.1, 0.1), z + h};
          add(capsule({px, py, z}, top, 0.013f, SimClass::Grass, Material::GreenGrass, inst, t));
          Primitive leaves = shape(Shape::PorousEllipsoid, {px, py, z + 0.58f * h}, {0.38f, 0.38f, 0.4f * h}, 0,
                                   SimClass::Grass, Material::GreenLeaves, inst, t);
          leaves.density = 7.0f;
          add(leaves);
          if (chance(0.8))  // the tassel / ear region, drier
            add(capsule({px, py, z + 0.6f * h}, {px + 0.12f, py, z + 0.72f * h}, 0.03f, SimClass::Grass,
                        Material::DryGrass, inst, t));
        }
      }
    }
  }

  void tree() {
    const float R = uni(d_.canopyRadius);
    const Vec3 b = site(R * 0.5f + 0.5f);
    const float H = uni(d_.treeHeight);
    const std::uint32_t inst = newInstance();
    const float trunkR = uni(0.1, 0.22) * std::sqrt(H / 10.0f);
    const float crownZ = b.z + H - std::max(R, 0.3f * H);
    add(capsule(b - Vec3{0, 0, 0.3f}, {b.x, b.y, b.z + 0.85f * H}, trunkR, SimClass::TreeTrunk, Material::Bark, inst, tint()));
    const int branches = static_cast<int>(uni(2.0, 5.0));
    for (int k = 0; k < branches; ++k) {
      const float a = uni(0.0, 2.0 * M_PI), z0 = crownZ + uni(-0.3, 0.5) * R;
      const float len = R * uni(0.6, 0.9);
      add(capsule({b.x, b.y, z0}, {b.x + len * std::cos(a), b.y + len * std::sin(a), z0 + len * uni(0.3, 0.8)},
                  trunkR * 0.35f, SimClass::TreeTrunk, Material::Bark, inst, tint()));
    }
    const double u = uni(0.0, 1.0);
    const Material leaves = u < 0.8 ? Material::GreenLeaves : (u < 0.92 ? Material::YellowLeaves : Material::BrownLeaves);
    // Crown: a main ellipsoid plus 2-4 lobes around it (irregular silhouettes, gaps between lobes).
    const float rz = std::max(R, 0.3f * H);
    const float t = tint();
    Primitive crown = shape(Shape::PorousEllipsoid, {b.x, b.y, crownZ}, {R * 0.8f, R * uni(0.65, 0.8), rz * 0.8f},
                            uni(0.0, M_PI), SimClass::TreeCanopy, leaves, inst, t);
    crown.density = static_cast<float>(d_.canopyDensity);
    add(crown);
    const int lobes = static_cast<int>(uni(2.0, 5.0));
    for (int k = 0; k < lobes; ++k) {
      const float a = uni(0.0, 2.0 * M_PI), off = R * uni(0.35, 0.6);
      Primitive lobe = crown;
      lobe.a = {b.x + off * std::cos(a), b.y + off * std::sin(a), crownZ + rz * uni(-0.4, 0.3)};
      const float lr = R * uni(0.45, 0.65);
      lobe.b = {lr, lr * uni(0.8, 1.0), lr * uni(0.7, 1.0)};
      add(lobe);
    }
  }

  void bush() {
    const float r = uni(d_.bushRadius);
    const Vec3 b = site(r + 0.3f);
    const std::uint32_t inst = newInstance();
    Primitive p = shape(Shape::PorousEllipsoid, {b.x, b.y, b.z + 0.7f * r}, {r, r * uni(0.7, 1.0), 0.8f * r},
                        uni(0.0, M_PI), SimClass::Bush, Material::Bush, inst, tint());
    p.density = static_cast<float>(d_.bushDensity);
    add(p);
  }

  void building() {
    const float lx = uni(6.0, 15.0), ly = uni(5.0, 10.0), h = uni(3.0, 9.0);
    const Vec3 b = site(std::max(lx, ly) * 0.6f + 2.0f);
    float heading = 0;
    trail_.centreAt(b.x, &heading);
    const Material m = chance(0.5) ? Material::Brick : Material::Concrete;
    add(shape(Shape::Box, {b.x, b.y, b.z - 0.5f + h * 0.5f}, {lx * 0.5f, ly * 0.5f, h * 0.5f + 0.5f},
              heading + uni(-0.1, 0.1), SimClass::Building, m, newInstance(), tint()));
  }

  void wall() {
    const float len = uni(5.0, 15.0), h = uni(1.2, 2.5);
    const Vec3 b = site(3.0f);
    float heading = 0;
    trail_.centreAt(b.x, &heading);
    const Material m = chance(0.5) ? Material::Brick : Material::Concrete;
    add(shape(Shape::Box, {b.x, b.y, b.z - 0.3f + h * 0.5f}, {len * 0.5f, 0.15f, h * 0.5f + 0.3f},
              heading + uni(-0.15, 0.15), SimClass::Building, m, newInstance(), tint()));
  }

  void fence() {
    const float side = chance(0.5) ? 1.0f : -1.0f;
    const float offset = side * (trail_.halfWidth + uni(2.0, 5.0));
    const float x0 = uni(0.0, 15.0), len = uni(12.0, 30.0);
    const std::uint32_t inst = newInstance();
    const bool barbed = d_.barbedWire;
    const Material railM = barbed ? Material::DarkMetal : Material::Wood;
    const float railR = barbed ? 0.006f : 0.03f;
    const std::vector<float> railZ = barbed ? std::vector<float>{0.4f, 0.75f, 1.1f} : std::vector<float>{0.45f, 0.95f};
    Vec3 prev{};
    bool first = true;
    for (float x = x0; x <= x0 + len; x += 2.5f) {
      const float y = trail_.centreAt(x, nullptr).y + offset;
      const Vec3 foot{x, y, ground(x, y)};
      add(capsule(foot - Vec3{0, 0, 0.2f}, foot + Vec3{0, 0, 1.25f}, 0.05f, SimClass::Fence, Material::Wood, inst, tint()));
      if (!first)
        for (float z : railZ)
          add(capsule(prev + Vec3{0, 0, z}, foot + Vec3{0, 0, z}, railR, SimClass::Fence, railM, inst, 1.0f));
      prev = foot;
      first = false;
    }
  }

  void poles() {
    if (d_.poles <= 0) return;
    const float side = chance(0.5) ? 1.0f : -1.0f;
    const float offset = side * (trail_.halfWidth + uni(1.5, 3.0));
    const float spacing = uni(25.0, 35.0);
    float x = uni(3.0, 12.0);
    Vec3 prevTop{};
    for (int i = 0; i < d_.poles; ++i, x += spacing) {
      const float y = trail_.centreAt(x, nullptr).y + offset;
      const float z = ground(x, y), h = uni(7.0, 9.0);
      const std::uint32_t inst = newInstance();
      const Vec3 top{x, y, z + h};
      add(capsule({x, y, z - 0.5f}, top, 0.13f, SimClass::WirePole, chance(0.5) ? Material::Wood : Material::Concrete,
                  inst, tint()));
      add(capsule(top + Vec3{0, -0.8f, -0.3f}, top + Vec3{0, 0.8f, -0.3f}, 0.05f, SimClass::WirePole, Material::Wood, inst, 1.0f));
      if (i > 0) {  // two sagging wires between the cross-arms, 4 segments each
        for (float dy : {-0.7f, 0.7f}) {
          const Vec3 a = prevTop + Vec3{0, dy, -0.3f}, b = top + Vec3{0, dy, -0.3f};
          Vec3 last = a;
          for (int s = 1; s <= 4; ++s) {
            const float f = s / 4.0f;
            Vec3 q = a + (b - a) * f;
            q.z -= 4.0f * 0.6f * f * (1 - f);  // 0.6 m sag
            add(capsule(last, q, 0.01f, SimClass::WirePole, Material::DarkMetal, inst, 1.0f));
            last = q;
          }
        }
      }
      prevTop = top;
    }
  }

  void human() {
    // On or beside the trail, 5..25 m ahead.
    const float x = uni(5.0, 25.0);
    float heading = 0;
    const Vec3 c = trail_.centreAt(x, &heading);
    const float y = c.y + uni(-1.0, 1.0) * (trail_.halfWidth + 1.5f);
    const Vec3 foot{x, y, ground(x, y)};
    const float s = uni(0.9, 1.08);  // body height ~1.6..1.9 m
    const std::uint32_t inst = newInstance();
    const std::vector<Material> fabrics = {Material::FabricRed, Material::FabricBlue, Material::FabricBlack,
                                           Material::FabricOlive};
    const Material legs = fabrics[static_cast<std::size_t>(uni(0.0, 3.999))];
    const Material torso = fabrics[static_cast<std::size_t>(uni(0.0, 3.999))];
    const float yaw = uni(0.0, 2.0 * M_PI);
    const Vec3 side{-std::sin(yaw), std::cos(yaw), 0};
    auto at = [&](float lateral, float z) { return foot + side * (lateral * s) + Vec3{0, 0, z * s}; };
    for (float l : {-0.1f, 0.1f}) add(capsule(at(l, 0.08f), at(l, 0.85f), 0.075f * s, SimClass::Human, legs, inst, 1.0f));
    add(capsule(at(0, 1.0f), at(0, 1.38f), 0.17f * s, SimClass::Human, torso, inst, 1.0f));
    for (float l : {-0.25f, 0.25f}) {
      add(capsule(at(l, 1.42f), at(l * 1.1f, 0.95f), 0.05f * s, SimClass::Human, torso, inst, 1.0f));
      add(shape(Shape::Ellipsoid, at(l * 1.1f, 0.88f), {0.045f * s, 0.045f * s, 0.06f * s}, 0, SimClass::Human,
                Material::Skin, inst, 1.0f));
    }
    add(shape(Shape::Ellipsoid, at(0, 1.64f), {0.1f * s, 0.1f * s, 0.125f * s}, yaw, SimClass::Human, Material::Skin,
              inst, 1.0f));
  }

  void vehicle() {
    const Vec3 b = site(2.0f);
    float heading = 0;
    trail_.centreAt(b.x, &heading);
    const float yaw = heading + (chance(0.5) ? 0.0f : static_cast<float>(M_PI / 2)) + uni(-0.2, 0.2);
    const std::uint32_t inst = newInstance();
    const float len = uni(3.9, 4.7), wid = uni(1.7, 1.9);
    const float t = tint();
    const Mat3 R = Mat3::rotZ(yaw);
    add(shape(Shape::Box, b + Vec3{0, 0, 0.75f}, {len * 0.5f, wid * 0.5f, 0.4f}, yaw, SimClass::Vehicle,
              Material::NirPaint, inst, t));
    add(shape(Shape::Box, b + R * Vec3{-0.2f * len, 0, 0} + Vec3{0, 0, 1.42f}, {len * 0.27f, wid * 0.45f, 0.28f}, yaw,
              SimClass::Vehicle, Material::DarkMetal, inst, 0.7f));
    for (float fx : {-0.33f, 0.33f})
      for (float fy : {-0.5f, 0.5f}) {
        const Vec3 c = b + R * Vec3{fx * len, fy * wid, 0} + Vec3{0, 0, 0.34f};
        const Vec3 ax = R * Vec3{0, 0.1f, 0};
        add(capsule(c - ax, c + ax, 0.3f, SimClass::Vehicle, Material::DarkMetal, inst, 1.0f));
      }
  }

  void rock() {
    const Vec3 b = site(0.5f);
    const float r = uni(0.15, 0.7);
    add(shape(Shape::Ellipsoid, b + Vec3{0, 0, 0.2f * r}, {r, r * uni(0.6, 1.0), r * uni(0.4, 0.7)}, uni(0.0, M_PI),
              SimClass::Rock, Material::Concrete, newInstance(), uni(0.55, 0.95)));
  }

  void puddle() {
    // On the trail (where water collects on a graded surface), 3..25 m ahead.
    const float x = uni(3.0, 25.0);
    const Vec3 c = trail_.centreAt(x, nullptr);
    const float y = c.y + uni(-0.5, 0.5) * trail_.halfWidth;
    const float rx = uni(0.4, 1.5), ry = std::min(rx * uni(0.5, 1.0), std::max(0.3f, trail_.halfWidth));
    float zmax = -kNoHit;
    for (float dx : {-rx, 0.0f, rx})
      for (float dy : {-ry, 0.0f, ry}) zmax = std::max(zmax, ground(x + dx, y + dy));
    add(shape(Shape::Disc, {x, y, zmax + 0.01f}, {rx, ry, 0}, 0, SimClass::Water, Material::Water, newInstance(), 1.0f));
  }

  const SceneDescription& d_;
  std::mt19937_64 eng_;
  std::vector<Primitive> prims_;
  std::vector<CoverLayer> cover_;
  Terrain terrain_;
  Trail trail_;
  std::uint32_t nextInstance_ = 1;
};

}  // namespace

Scene buildScene(const SceneDescription& description, std::uint64_t seed) {
  return Builder(description, seed).build();
}

}  // namespace sylva::sim
