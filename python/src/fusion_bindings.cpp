#include "fusion_bindings.hpp"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "conversions.hpp"
#include "sylva/calibration/rig.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/frame.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/vegetation/fusion_classifier.hpp"

namespace sylva::python {
namespace {

namespace fs = std::filesystem;

struct PyFusionClassifier {
  std::shared_ptr<const vegetation::FusionClassifier> model;
};

PyFusionClassifier loadFusion(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw Error(path.string(), "model file not found");
  return {std::make_shared<const vegetation::FusionClassifier>(
      vegetation::FusionClassifier::fromDocument(io::readJsonFile(path), path.string()))};
}

// A (rows, cols) float64 matrix from any array-like, named for errors.
py::array_t<double, py::array::c_style | py::array::forcecast> matrixOf(const py::object& given, py::ssize_t rows,
                                                                       py::ssize_t cols, const std::string& name) {
  const auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(given);
  if (!m || m.ndim() != 2 || m.shape(0) != rows || m.shape(1) != cols)
    throw Error(name, "expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix");
  return m;
}

// The camera + lidar Frame the classifier reads: one camera, one unorganised scan, the rig.
Frame frameOf(const MultispectralImage& image, const py::array& points, const py::object& cameraMatrix,
              const py::object& lidarToCamera, const py::object& distortion) {
  const auto k = matrixOf(cameraMatrix, 3, 3, "camera_matrix").unchecked<2>();
  const auto t = matrixOf(lidarToCamera, 4, 4, "lidar_to_camera").unchecked<2>();
  calibration::Rig rig;
  rig.camera.width = image.cols();
  rig.camera.height = image.rows();
  rig.camera.fx = k(0, 0);
  rig.camera.fy = k(1, 1);
  rig.camera.cx = k(0, 2);
  rig.camera.cy = k(1, 2);
  if (!distortion.is_none()) {
    const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(distortion);
    if (!d || d.ndim() != 1 || d.shape(0) != 5) throw Error("distortion", "expected k1, k2, p1, p2, k3 (plumb_bob)");
    rig.camera.k1 = d.at(0);
    rig.camera.k2 = d.at(1);
    rig.camera.p1 = d.at(2);
    rig.camera.p2 = d.at(3);
    rig.camera.k3 = d.at(4);
  }
  if (!(rig.camera.fx > 0 && rig.camera.fy > 0)) throw Error("camera_matrix", "focal lengths must be > 0");
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rig.lidarToCamera.R(r, c) = t(r, c);
    rig.lidarToCamera.t(r) = t(r, 3);
  }
  rig.cameraSource = rig.transformSource = "python";
  Frame frame;
  frame.id = "python";
  CameraImage camera;
  camera.name = "camera";
  camera.layout = "rgb";
  camera.image = image;
  frame.cameras.push_back(std::move(camera));
  LidarSweep scan;
  scan.name = "lidar";
  scan.cloud = cloudFromArray(points);
  frame.scans.push_back(std::move(scan));
  frame.calibration.rig = std::make_shared<const calibration::Rig>(rig);
  return frame;
}

py::dict classifyFusion(const PyFusionClassifier& c, const MultispectralImage& image, const py::array& points,
                        const py::object& cameraMatrix, const py::object& lidarToCamera, const py::object& distortion) {
  const Frame frame = frameOf(image, points, cameraMatrix, lidarToCamera, distortion);
  vegetation::FusionResult r;
  {
    py::gil_scoped_release release;
    r = c.model->classify(frame);
  }
  py::dict out;
  out["mask"] = matToArray(r.mask);
  out["known"] = matToArray(r.known);
  out["score"] = matToArray(r.score);
  py::array_t<std::uint8_t> labels(static_cast<py::ssize_t>(r.pointLabels.size()));
  std::copy(r.pointLabels.begin(), r.pointLabels.end(), labels.mutable_data());
  out["point_labels"] = labels;
  out["regions"] = r.regions;
  return out;
}

}  // namespace

void bindFusion(py::module_& m) {
  py::class_<PyFusionClassifier>(m, "FusionClassifier",
                                 "The camera + lidar vegetation classifier of ch. 4 (a model of `sylva train fusion`)")
      .def_static("load", &loadFusion, py::arg("path"), "Load the model file `sylva train fusion --out` wrote.")
      .def("classify", &classifyFusion, py::arg("image"), py::arg("points"), py::arg("camera_matrix"),
           py::arg("lidar_to_camera"), py::arg("distortion") = py::none(),
           "Classify one camera image (MultispectralImage with red, green, blue) and its scan ((N, 3+) array in "
           "the lidar frame) through the rig: camera_matrix 3x3 (fx, fy, cx, cy), lidar_to_camera 4x4 (x_cam = "
           "T x_lidar), distortion optional (k1, k2, p1, p2, k3). Returns {'mask': uint8 255 = vegetation, "
           "'known': uint8 255 = inside the image of interest, 'score': float32 (NaN outside), 'point_labels': "
           "uint8 per point (2 vegetation, 1 other, 0 not seen by the camera), 'regions': int}. Releases the GIL.");
}

}  // namespace sylva::python
