#include "conversions.hpp"

#include <string>
#include <utility>
#include <vector>

#include "sylva/core/error.hpp"

namespace sylva::python {

// A numpy view of a cv::Mat (any depth, 1 or more channels), sharing its buffer.
py::array matToArray(const cv::Mat& m) {
  if (m.empty()) return py::array();
  py::dtype dtype;
  switch (m.depth()) {
    case CV_8U: dtype = py::dtype::of<std::uint8_t>(); break;
    case CV_16U: dtype = py::dtype::of<std::uint16_t>(); break;
    case CV_32S: dtype = py::dtype::of<std::int32_t>(); break;
    case CV_32F: dtype = py::dtype::of<float>(); break;
    case CV_64F: dtype = py::dtype::of<double>(); break;
    default: throw Error("array", "unsupported cv::Mat depth " + std::to_string(m.depth()));
  }
  auto* keep = new cv::Mat(m);
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  const auto elem = static_cast<py::ssize_t>(m.elemSize1());
  std::vector<py::ssize_t> shape{m.rows, m.cols}, strides{static_cast<py::ssize_t>(m.step[0]),
                                                           static_cast<py::ssize_t>(m.elemSize())};
  if (m.channels() > 1) {
    shape.push_back(m.channels());
    strides.push_back(elem);
  }
  return py::array(dtype, shape, strides, keep->data, owner);
}

// A 2-D numpy array as a CV_32FC1 matrix (copied; any numeric dtype).
cv::Mat planeFromArray(const py::array& a, const std::string& name) {
  if (a.ndim() != 2) throw Error(name, "expected a 2-D array, got " + std::to_string(a.ndim()) + " dimensions");
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!f) throw Error(name, "not a numeric array");
  cv::Mat view(static_cast<int>(f.shape(0)), static_cast<int>(f.shape(1)), CV_32FC1,
               const_cast<float*>(f.data()));
  return view.clone();
}

MultispectralImage imageFromArrays(const py::object& red, const py::object& green, const py::object& blue,
                                   const py::object& nir, double maxValue) {
  std::vector<std::pair<Band, cv::Mat>> planes;
  const std::pair<Band, const py::object*> given[] = {
      {Band::Red, &red}, {Band::Green, &green}, {Band::Blue, &blue}, {Band::Nir, &nir}};
  for (const auto& [band, obj] : given)
    if (!obj->is_none()) planes.emplace_back(band, planeFromArray(py::array::ensure(*obj), std::string(bandName(band))));
  if (planes.empty()) throw Error("image", "give at least one band");
  if (!(maxValue > 0)) throw Error("max", "must be > 0 (the value of a fully exposed sample)");
  MultispectralImage img(planes.front().second.size(), maxValue);
  for (auto& [band, plane] : planes) {
    if (plane.size() != img.size())
      throw Error(std::string(bandName(band)), "shape differs from the first band's");
    img.setBand(band, plane);
  }
  return img;
}

Band bandFromName(const std::string& name) {
  const auto b = parseBand(name);
  if (!b) throw Error(name, "not a band (red, green, blue, nir)");
  return *b;
}

py::object jsonToPython(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// A point cloud as an (N, 4) float32 array: x, y, z, intensity (0 when the file has none).
py::array_t<float> cloudToArray(const PointCloud& c) {
  py::array_t<float> out({static_cast<py::ssize_t>(c.size()), static_cast<py::ssize_t>(4)});
  auto v = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto r = static_cast<py::ssize_t>(i);
    v(r, 0) = c.x[i];
    v(r, 1) = c.y[i];
    v(r, 2) = c.z[i];
    v(r, 3) = c.hasIntensity() ? c.intensity[i] : 0.0f;
  }
  return out;
}

PointCloud cloudFromArray(const py::array& a) {
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!f || f.ndim() != 2 || f.shape(1) < 3)
    throw Error("points", "expected an (N, 3) or (N, 4) array of x, y, z[, intensity]");
  const auto v = f.unchecked<2>();
  PointCloud c;
  c.reserve(static_cast<std::size_t>(f.shape(0)));
  const bool withIntensity = f.shape(1) >= 4;
  if (withIntensity) c.intensity.reserve(static_cast<std::size_t>(f.shape(0)));
  for (py::ssize_t i = 0; i < f.shape(0); ++i) {
    c.x.push_back(v(i, 0));
    c.y.push_back(v(i, 1));
    c.z.push_back(v(i, 2));
    if (withIntensity) c.intensity.push_back(v(i, 3));
  }
  return c;
}

}  // namespace sylva::python
