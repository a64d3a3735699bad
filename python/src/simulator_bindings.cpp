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

template <class T>
py::array_t<T> vectorToArray(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

py::array_t<double> matrixToArray(const double* rowMajor, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> out({rows, cols});
  std::copy(rowMajor, rowMajor + rows * cols, out.mutable_data());
  return out;
}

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

  py::dict out;
  out["preset"] = preset;
  out["seed"] = seed;
  std::vector<std::string> classNames(256);
  for (const auto& c : sim::simOntology().classes())
    if (c.id >= 0 && c.id < 256) classNames[static_cast<std::size_t>(c.id)] = c.name;
  while (!classNames.empty() && classNames.back().empty()) classNames.pop_back();
  out["class_names"] = classNames;
  if (const CameraImage* camera = frame.camera()) {
    out["image"] = camera->image;
    if (camera->truth) {
      out["vegetation"] = matToArray(camera->truth->vegetation);
      out["classes"] = matToArray(camera->truth->classes);
      out["depth"] = matToArray(camera->truth->depth);
    }
  }
  if (const LidarSweep* scan = frame.scan()) {
    out["points"] = cloudToArray(scan->cloud);
    std::vector<std::uint32_t> classes(scan->cloud.labels.size());
    for (std::size_t i = 0; i < classes.size(); ++i) classes[i] = scan->cloud.labels[i] & 0xFFFFu;
    out["point_classes"] = vectorToArray(classes);
  }
  if (frame.calibration.rig) {
    const calibration::Rig& rig = *frame.calibration.rig;
    const double k[9] = {rig.camera.fx, 0, rig.camera.cx, 0, rig.camera.fy, rig.camera.cy, 0, 0, 1};
    out["camera_matrix"] = matrixToArray(k, 3, 3);
    double t[16] = {0};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t[4 * r + c] = rig.lidarToCamera.R(r, c);
      t[4 * r + 3] = rig.lidarToCamera.t(r);
    }
    t[15] = 1;
    out["lidar_to_camera"] = matrixToArray(t, 4, 4);
  }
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
