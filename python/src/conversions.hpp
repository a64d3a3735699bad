// Conversions between numpy / Python objects and the library's types, shared by the binding
// files of the Python module (sylva_module.cpp, simulator_bindings.cpp).
//
// Arrays out share the library's buffers (a cv::Mat header kept alive by the numpy array's base
// capsule: zero-copy); arrays in are copied once into the library's layout (float32 planes).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <opencv2/core.hpp>

#include <string>

#include <nlohmann/json.hpp>

#include "sylva/core/band.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/point_cloud.hpp"

namespace sylva::python {

namespace py = pybind11;

// A numpy view of a cv::Mat (8U, 16U, 32S, 32F or 64F; 1 or more channels), sharing its buffer.
py::array matToArray(const cv::Mat& m);
// A 2-D numpy array as a CV_32FC1 matrix (copied; any numeric dtype). Errors name `name`.
cv::Mat planeFromArray(const py::array& a, const std::string& name);
// MultispectralImage.from_arrays: the given bands (None = absent), one shape, `maxValue` > 0.
MultispectralImage imageFromArrays(const py::object& red, const py::object& green, const py::object& blue,
                                   const py::object& nir, double maxValue);
Band bandFromName(const std::string& name);
py::object jsonToPython(const nlohmann::json& j);
// A point cloud as an (N, 4) float32 array: x, y, z, intensity (0 when the cloud has none).
py::array_t<float> cloudToArray(const PointCloud& c);
// An (N, 3+) array of x, y, z[, intensity] as an unorganised cloud.
PointCloud cloudFromArray(const py::array& a);

}  // namespace sylva::python
