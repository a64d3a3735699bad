#include "frame_bindings.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "conversions.hpp"
#include "sylva/calibration/rig.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/frame_dataset.hpp"

namespace sylva::python {
namespace {

py::array_t<double> matrixToArray(const double* rowMajor, py::ssize_t rows, py::ssize_t cols) {
  py::array_t<double> out({rows, cols});
  std::copy(rowMajor, rowMajor + rows * cols, out.mutable_data());
  return out;
}

// A frame dataset opened once; frames are read on demand, with the rig attached when the frame
// has a camera + lidar calibration.
class PyFrameDataset {
 public:
  explicit PyFrameDataset(const std::string& spec) : dataset_(io::openFrameDataset(spec)) {}
  std::size_t size() const noexcept { return dataset_.items.size(); }
  std::vector<std::string> ids() const {
    std::vector<std::string> out;
    for (const auto& item : dataset_.items) out.push_back(item.id);
    return out;
  }
  const std::string& kind() const noexcept { return dataset_.kind; }
  py::dict frame(py::ssize_t index) const {
    const auto n = static_cast<py::ssize_t>(size());
    if (index < 0) index += n;
    if (index < 0 || index >= n) throw py::index_error("frame " + std::to_string(index) + " of " + std::to_string(n));
    Frame frame;
    {
      py::gil_scoped_release release;
      frame = io::loadFrame(dataset_, dataset_.items[static_cast<std::size_t>(index)]);
      if (frame.camera() != nullptr && frame.scan() != nullptr && frame.has(Sensor::Calibration))
        calibration::attachRig(frame);
    }
    py::dict out = frameToDict(frame);
    if (dataset_.pixelOntology) out["class_names"] = classNamesById(*dataset_.pixelOntology);
    if (dataset_.pointOntology) out["point_class_names"] = classNamesById(*dataset_.pointOntology);
    return out;
  }

 private:
  io::FrameDataset dataset_;
};

}  // namespace

std::vector<std::string> classNamesById(const Ontology& ontology) {
  int maxId = -1;
  for (const auto& c : ontology.classes()) maxId = std::max(maxId, c.id);
  std::vector<std::string> names(static_cast<std::size_t>(maxId + 1));
  for (const auto& c : ontology.classes())
    if (c.id >= 0) names[static_cast<std::size_t>(c.id)] = c.name;
  return names;
}

py::dict frameToDict(const Frame& frame) {
  py::dict out;
  out["id"] = frame.id;
  if (const CameraImage* camera = frame.camera()) {
    out["image"] = camera->image;
    if (camera->truth) {
      if (!camera->truth->vegetation.empty()) out["vegetation"] = matToArray(camera->truth->vegetation);
      if (!camera->truth->classes.empty()) out["classes"] = matToArray(camera->truth->classes);
      if (!camera->truth->depth.empty()) out["depth"] = matToArray(camera->truth->depth);
    }
  }
  if (const LidarSweep* scan = frame.scan()) {
    out["points"] = cloudToArray(scan->cloud);
    if (scan->cloud.hasLabels()) {
      py::array_t<std::uint32_t> classes(static_cast<py::ssize_t>(scan->cloud.labels.size()));
      std::uint32_t* c = classes.mutable_data();
      for (std::size_t i = 0; i < scan->cloud.labels.size(); ++i) c[i] = scan->cloud.labels[i] & 0xFFFFu;
      out["point_classes"] = classes;
    }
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
    if (rig.camera.hasDistortion()) {
      const double d[5] = {rig.camera.k1, rig.camera.k2, rig.camera.p1, rig.camera.p2, rig.camera.k3};
      py::array_t<double> dist(5);
      std::copy(d, d + 5, dist.mutable_data());
      out["distortion"] = dist;
    }
  }
  return out;
}

void bindFrames(py::module_& m) {
  py::class_<PyFrameDataset>(m, "FrameDataset",
                             "Frames of a dataset: sim:DIR, rellis:DIR, kitti:DIR, semantickitti:DIR, camvid:DIR, "
                             "cwfid:DIR, ... (the CLI's --dataset grammar)")
      .def(py::init<const std::string&>(), py::arg("spec"), "Open a dataset (lists its items; reads no sensor file).")
      .def("__len__", &PyFrameDataset::size)
      .def("__getitem__", &PyFrameDataset::frame, py::arg("index"),
           "One frame as a dict: 'id', 'image', 'vegetation', 'classes', 'depth', 'points', 'point_classes', "
           "'camera_matrix', 'lidar_to_camera', 'distortion', 'class_names', 'point_class_names' — the keys of "
           "the parts it has. Releases the GIL while it reads.")
      .def_property_readonly("ids", &PyFrameDataset::ids)
      .def_property_readonly("kind", &PyFrameDataset::kind);
}

}  // namespace sylva::python
