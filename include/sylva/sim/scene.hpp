// 3D scene model of the simulator: primitives with class id, instance id and a measured material,
// a terrain height field, a BVH, and ray queries that the camera and lidar renderers (and later
// PMD, stereo and motion renderers) share.
//
// Contract
// - Classes: SimClass below; simOntology() gives names and BGR display colours. 0 = unlabelled
//   (lidar beams without a return), 1 = sky (camera rays that hit nothing).
// - Materials are synth::Material values (synth/spectral_library.hpp): every surface's R, G, B,
//   NIR response under sun, sky and the 870 nm LED comes from the band-integrated measured
//   spectra. Terrain hits get their material from the ground map (trail/road vs. soil) at the hit
//   point, so edges are exact; every other primitive carries its own.
// - Solid shapes: triangles (terrain mesh), capsules (trunks, branches, poles, wires, fence rails,
//   barbed wire, cornstalks, human limbs and torso), oriented boxes (walls, buildings, vehicles),
//   ellipsoids (rocks, heads), horizontal discs (puddles).
// - Porous shapes (bush, tree canopy, grass, tall grass, corn leaves): an ellipsoid, or a
//   terrain-following slab (ground height h(x, y) .. h + height inside an axis-aligned xy box),
//   with a leaf density ρ (1/m). A ray crossing a length L of the volume hits a leaf with
//   probability 1 - exp(-ρ L) (Beer-Lambert); where it hits is exponentially distributed, drawn
//   from a counter-based hash of (ray key, primitive index), so it is deterministic per ray.
//   Slabs use exact Poisson thinning inside their bounding box (at most 64 candidates per ray).
//   The leaf normal is a random unit vector from the same hash (turned to face the ray).
// - intersect(ray, tMax): nearest hit with t in (tMin, tMax). occluded(): any hit. Both are const
//   and thread-safe. Cost O(log n) per ray with the BVH (median split, leaves of <= 4 primitives).
// - buildScene(description, seed): every random choice comes from one std::mt19937_64 seeded with
//   `seed`, consumed in a fixed order: the same (description, seed) gives the same scene.
// - Scene descriptions are YAML (format in docs/simulator.md); parseSceneDescription() throws
//   sylva::Error(<file or "preset:<name>">, "<section.field>: <problem>") for any bad field.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/ontology.hpp"
#include "sylva/sim/geometry.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::sim {

enum class SimClass : std::uint8_t {
  Unlabelled = 0, Sky, Soil, Road, Grass, Bush, TreeCanopy, TreeTrunk, Human, Building,
  WirePole, Fence, Vehicle, Water, Rock
};
inline constexpr int kSimClassCount = 15;
const Ontology& simOntology();             // ids = SimClass values, snake_case names
bool isVegetationClass(SimClass c) noexcept;  // grass, bush, tree canopy (not trunks)

enum class Shape : std::uint8_t { Triangle, Capsule, Box, Ellipsoid, Disc, PorousEllipsoid, PorousSlab };

// One primitive. Field use by shape (all in world metres):
//   Triangle        a, b, c = vertices
//   Capsule         a, b = axis end points, radius
//   Box             a = centre, b = half extents (local x, y, z), yaw (local -> world about z)
//   Ellipsoid       a = centre, b = radii (local x, y, z), yaw
//   (Box, Ellipsoid, PorousEllipsoid: the Scene constructor overwrites c with cos, sin of yaw)
//   Disc            a = centre (its height), b.x, b.y = radii along world x, y (horizontal)
//   PorousEllipsoid a = centre, b = radii, yaw, density
//   PorousSlab      a = box min (x, y, zmin), b = box max (x, y, zmax), radius = slab height
//                   above the terrain, density; c.x = cover layer + 1 (0 = whole box), c.y = 1
//                   keeps leaves off the trail; sway = horizontal shear (wind, sim/motion.hpp):
//                   a leaf at relative height r in [0, 1] above the terrain sits sway * r^2 away
//                   from its rest position (the cover mask, ragged top and tile box are looked up
//                   at the rest position); sway = 0 is the rest state
struct Primitive {
  Shape shape = Shape::Triangle;
  SimClass cls = SimClass::Soil;
  synth::Material material = synth::Material::DrySoil;
  std::uint32_t instance = 0;  // object id; parts of one object (a tree's trunk and crown) share it
  float radius = 0.0f, yaw = 0.0f, density = 0.0f;
  float tint = 1.0f;           // albedo factor of this object (natural variation, 0.7..1.3)
  Vec3 a, b, c;
  Vec3 sway;                   // PorousSlab only: wind shear at the slab top (m), see above
};

// The terrain: heights on a regular grid (x0 + i*cell, y0 + j*cell), meshed as two triangles per
// cell; heightAt() interpolates on the same triangles, so slabs and objects sit on the mesh.
struct Terrain {
  float x0 = 0, y0 = 0, cell = 0.5f;
  int nx = 0, ny = 0;              // vertices per axis
  std::vector<float> height;       // nx * ny, row j major: height[j * nx + i]
  float heightAt(float x, float y) const noexcept;
};

// The trail / road: a polyline in xy with a half width; ground within it gets `material`, class
// Road. The robot drives along it (sim/frames.hpp).
struct Trail {
  std::vector<Vec3> points;        // z unused; ordered along +x
  float halfWidth = 0.0f;          // 0 = no trail
  synth::Material material = synth::Material::Sand;
  // Distance in xy from (x, y) to the polyline (infinity without points).
  float distance(float x, float y) const noexcept;
  // Point and heading (rad) of the trail centre at world x (clamped to its ends).
  Vec3 centreAt(float x, float* heading) const noexcept;
};

// Ground-cover patches (grass, tall grass): a smooth noise field thresholded so that about
// `cover` of the ground is inside; slabs tagged with the layer accept leaf hits only inside.
struct CoverLayer {
  std::uint64_t key = 0;
  float cell = 6.0f;           // patch scale, m
  float threshold = 2.0f;      // field > threshold = covered
  float field(float x, float y) const noexcept;
  bool covers(float x, float y) const noexcept { return field(x, y) > threshold; }
};

struct SunSky {
  float sunElevationDeg = 45.0f;
  float sunAzimuthDeg = 135.0f;    // from +x towards +y (135 = behind-left of the robot)
  Vec3 toSun() const noexcept;     // unit vector towards the sun
};

// Parsed scene description: what to place (counts and size ranges); see docs/simulator.md.
struct Range2 {
  double lo = 0, hi = 0;
};
struct SceneDescription {
  std::string name;
  // terrain
  double extentM = 80.0;            // square side; the robot starts near x = -extent/2 + 10
  double cellM = 0.5;
  double slopeX = 0.0, slopeY = 0.0;
  int bumps = 0;
  Range2 bumpHeight{0.1, 0.4}, bumpRadius{1.0, 4.0};
  int ditches = 0;
  Range2 ditchDepth{0.3, 0.6}, ditchWidth{0.8, 1.5};
  synth::Material ground = synth::Material::DrySoil;
  // trail
  double trailWidth = 0.0;          // 0 = none
  synth::Material trailMaterial = synth::Material::Sand;
  double trailWiggle = 1.0;         // lateral amplitude, m
  // grass / tall grass (porous slabs in tiles), corn rows
  double grassCover = 0.0;          // fraction of 4x4 m tiles with short grass
  Range2 grassHeight{0.1, 0.3};
  double grassDensity = 40.0;       // 1/m
  synth::Material grassMaterial = synth::Material::GreenGrass;
  double tallGrassCover = 0.0;
  Range2 tallGrassHeight{0.8, 1.5};
  double tallGrassDensity = 12.0;
  synth::Material tallGrassMaterial = synth::Material::DryGrass;
  int cornRows = 0;
  double cornRowSpacing = 0.75, cornPlantSpacing = 0.3;
  Range2 cornHeight{1.8, 2.5};
  // objects (counts; placed off the trail at random)
  int trees = 0;
  Range2 treeHeight{6.0, 14.0}, canopyRadius{1.5, 3.5};
  double canopyDensity = 3.0;
  int bushes = 0;
  Range2 bushRadius{0.4, 1.2};
  double bushDensity = 6.0;
  int buildings = 0, walls = 0, fences = 0, poles = 0, humans = 0, vehicles = 0, rocks = 0, puddles = 0;
  bool barbedWire = false;
  double placementRadius = 35.0;    // objects within this distance of the trail start region
  SunSky sun;
};

// Parses YAML text. `source` names the file (or "preset:<name>") in errors.
SceneDescription parseSceneDescription(std::string_view yamlText, const std::string& source);
SceneDescription loadSceneDescription(const std::filesystem::path& file);
// Presets: "forest-trail", "corn-field", "campus", "off-road-tall-grass".
std::vector<std::string> presetNames();
std::string presetYaml(std::string_view name);   // throws sylva::Error("preset", ...) when unknown
SceneDescription presetDescription(std::string_view name);

class Scene {
 public:
  Scene() = default;
  Scene(std::vector<Primitive> primitives, Terrain terrain, Trail trail, SunSky sun,
        synth::Material ground);

  Hit intersect(const Ray& ray, float tMin, float tMax) const noexcept;
  bool occluded(const Ray& ray, float tMin, float tMax) const noexcept;

  const std::vector<Primitive>& primitives() const noexcept { return prims_; }
  // Replaces the primitives by displaced copies of primitives() (same count, order and shapes;
  // only positions / sway changed, as sim/motion.hpp does per frame) and refits the BVH bounds
  // bottom-up in O(n). Primitive indices stay valid, so a hit's index names the same primitive
  // in every frame. Traversal stays exact for any displacement; only its speed degrades when
  // primitives move far from where the tree was built. Throws sylva::Error on a count mismatch.
  void refit(std::vector<Primitive> displaced);
  const Terrain& terrain() const noexcept { return terrain_; }
  const Trail& trail() const noexcept { return trail_; }
  const SunSky& sun() const noexcept { return sun_; }
  const std::vector<CoverLayer>& coverLayers() const noexcept { return cover_; }
  void setCoverLayers(std::vector<CoverLayer> layers) { cover_ = std::move(layers); }

  // Class and material of a hit (terrain hits look up the ground map at the hit point).
  struct Surface {
    SimClass cls;
    synth::Material material;
    std::uint32_t instance;
    float tint;
  };
  Surface surfaceAt(const Hit& hit, Vec3 point) const noexcept;

 private:
  struct Node {
    Vec3 lo, hi;
    std::uint32_t first = 0, count = 0;  // count > 0: leaf with prims [first, first+count)
    std::uint32_t right = 0;             // inner: left child = this + 1, right child index
  };
  void build();
  template <bool AnyHit>
  Hit traverse(const Ray& ray, float tMin, float tMax) const noexcept;
  float intersectPrimitive(const Primitive& p, std::uint32_t index, const Ray& ray, float tMin,
                           float tMax, Vec3* normal) const noexcept;

  bool insideCover(const Primitive& p, Vec3 q) const noexcept;

  std::vector<Primitive> prims_;
  std::vector<Node> nodes_;
  std::vector<CoverLayer> cover_;
  Terrain terrain_;
  Trail trail_;
  SunSky sun_;
  synth::Material ground_ = synth::Material::DrySoil;
};

Scene buildScene(const SceneDescription& description, std::uint64_t seed);

}  // namespace sylva::sim
