#include "simulator_bindings.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include "conversions.hpp"
#include "frame_bindings.hpp"
#include "sylva/calibration/rig.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/frame.hpp"
#include "sylva/io/frame_dataset.hpp"
#include "sylva/sim/frames.hpp"
#include "sylva/sim/scene.hpp"

namespace sylva::python {
namespace {

namespace fs = std::filesystem;

// The simulator writes its frames as files (the same code path as the CLI); they go to a private
// temporary folder that is removed however the call ends.
class ScratchFolder {
 public:
  ScratchFolder() {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() /
            ("sylva_synth_scene_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const fs::path& path() const noexcept { return path_; }

 private:
  fs::path path_;
};

py::dict synthScene(const std::string& preset, std::uint64_t seed, const std::string& sensors,
                    const std::vector<int>& size) {
  if (size.size() != 2 || size[0] <= 0 || size[1] <= 0)
    throw Error("size", "expected (width, height) in pixels, both > 0");
  sim::SimulationParams params;
  params.preset = preset;
  params.seed = seed;
  params.width = size[0];
  params.height = size[1];
  sim::parseSensors(sensors, params);
  params.validate();

  ScratchFolder scratch;
  Frame frame;
  {
    py::gil_scoped_release release;
    sim::writeFrames(params, scratch.path());
    const io::FrameDataset dataset = io::openFrameDataset("sim:" + scratch.path().string());
    frame = io::loadFrame(dataset, dataset.items.at(0));
    if (params.camera && params.lidar) calibration::attachRig(frame);
  }

  py::dict out = frameToDict(frame);
  out["preset"] = preset;
  out["seed"] = seed;
  out["class_names"] = classNamesById(sim::simOntology());
  return out;
}

}  // namespace

void bindSimulator(py::module_& m) {
  m.def("synth_scene", &synthScene, py::arg("preset") = "forest-trail", py::arg("seed") = 1,
        py::arg("sensors") = "camera,lidar", py::arg("size") = std::vector<int>{640, 480},
        "One frame of the 3D simulator (as `sylva synth scene --preset P --seed S --sensors ...`): a dict with "
        "'image' (MultispectralImage: red, green, blue, nir), 'vegetation' (uint8, 255 = vegetation), 'classes' "
        "(uint8 class ids, names in 'class_names'), 'depth' (float32 z-depth in m, inf = sky), 'points' ((N, 4) "
        "float32 x, y, z, intensity in the lidar frame), 'point_classes' (uint32 class id per point), and with "
        "both sensors 'camera_matrix' (3x3) and 'lidar_to_camera' (4x4). `sensors`: camera, lidar or "
        "camera,lidar. Releases the GIL while it renders.");
}

}  // namespace sylva::python
