// The Python module `sylva._sylva` (re-exported by python/sylva/__init__.py): numpy arrays in and
// out, sylva::Error as sylva.Error carrying the CLI's "<subject>: <problem>" text.
//
// Arrays out share the library's buffers (a cv::Mat header kept alive by the numpy array's base
// capsule: zero-copy); arrays in are copied once into the library's layout (float32 planes),
// so a numpy array may be changed or freed after the call.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <opencv2/core.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sylva/core/band.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/io/point_cloud_io.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"
#include "sylva/spectral/indices.hpp"
#include "sylva/terrain/cloud_classifier.hpp"
#include "sylva/terrain/cloud_model.hpp"
#include "sylva/vegetation/detector.hpp"
#include "sylva/version.hpp"

namespace py = pybind11;

namespace {

using sylva::Band;
using sylva::Error;
using sylva::MultispectralImage;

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
    if (!obj->is_none()) planes.emplace_back(band, planeFromArray(py::array::ensure(*obj), std::string(sylva::bandName(band))));
  if (planes.empty()) throw Error("image", "give at least one band");
  if (!(maxValue > 0)) throw Error("max", "must be > 0 (the value of a fully exposed sample)");
  MultispectralImage img(planes.front().second.size(), maxValue);
  for (auto& [band, plane] : planes) {
    if (plane.size() != img.size())
      throw Error(std::string(sylva::bandName(band)), "shape differs from the first band's");
    img.setBand(band, plane);
  }
  return img;
}

Band bandFromName(const std::string& name) {
  const auto b = sylva::parseBand(name);
  if (!b) throw Error(name, "not a band (red, green, blue, nir)");
  return *b;
}

py::object jsonToPython(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// A point cloud as an (N, 4) float32 array: x, y, z, intensity (0 when the file has none).
py::array_t<float> cloudToArray(const sylva::PointCloud& c) {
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

sylva::PointCloud cloudFromArray(const py::array& a) {
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!f || f.ndim() != 2 || f.shape(1) < 3)
    throw Error("points", "expected an (N, 3) or (N, 4) array of x, y, z[, intensity]");
  const auto v = f.unchecked<2>();
  sylva::PointCloud c;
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

struct PyCloudClassifier {
  std::shared_ptr<const sylva::terrain::CloudClassifier> model;
};

// As the CLI's --model: a folder holds model.json; a bare name that is not a path is a shipped
// model of the source tree's data/models/.
std::filesystem::path modelPath(const std::filesystem::path& given) {
  if (std::filesystem::is_directory(given)) return given / "model.json";
  const std::string text = given.string();
  if (!std::filesystem::exists(given) && text.find('/') == std::string::npos && !given.has_extension()) {
    const std::filesystem::path shipped = std::filesystem::path(SYLVA_SOURCE_DATA_DIR) / "models" / text / "model.json";
    if (std::filesystem::is_regular_file(shipped)) return shipped;
  }
  return given;
}

PyCloudClassifier loadCloudClassifierFile(const std::filesystem::path& given) {
  const std::filesystem::path path = modelPath(given);
  if (!std::filesystem::is_regular_file(path)) throw Error(path.string(), "model file not found");
  const nlohmann::json document = sylva::io::readJsonFile(path);
  const std::filesystem::path folder = path.parent_path();
  auto model = sylva::terrain::loadCloudClassifier(
      document, [&](const std::string& name) { return sylva::io::readFileBytes(folder / name); }, path.string());
  return {std::shared_ptr<const sylva::terrain::CloudClassifier>(std::move(model))};
}

}  // namespace

PYBIND11_MODULE(_sylva, m) {
  m.doc() = "sylva: vegetation detection and terrain classification for outdoor robots (C++ core)";
  m.attr("__version__") = sylva::kVersion;
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    }
  });

  py::class_<MultispectralImage>(m, "MultispectralImage",
                                 "Co-registered bands (red, green, blue, nir) in source units, float32 planes")
      .def_static("from_arrays", &imageFromArrays, py::arg("red") = py::none(), py::arg("green") = py::none(),
                  py::arg("blue") = py::none(), py::arg("nir") = py::none(), py::arg("max") = 255.0,
                  "Image from 2-D arrays of one shape (copied as float32); `max` = the value of a fully exposed "
                  "sample (255 for 8-bit data, 65535 for 16-bit, 1.0 for normalised floats).")
      .def_property_readonly("shape", [](const MultispectralImage& i) { return py::make_tuple(i.rows(), i.cols()); })
      .def_property_readonly("max", &MultispectralImage::sourceMax)
      .def_property_readonly("bands",
                             [](const MultispectralImage& i) {
                               std::vector<std::string> names;
                               for (Band b : i.bands()) names.emplace_back(sylva::bandName(b));
                               return names;
                             })
      .def(
          "band", [](const MultispectralImage& i, const std::string& name) { return matToArray(i.band(bandFromName(name))); },
          py::arg("name"), "The band's float32 plane in source units (shares the image's memory).")
      .def("__repr__", [](const MultispectralImage& i) {
        std::string bands;
        for (Band b : i.bands()) bands += (bands.empty() ? "" : ",") + std::string(sylva::bandName(b));
        return "<sylva.MultispectralImage " + std::to_string(i.cols()) + "x" + std::to_string(i.rows()) + " " + bands + ">";
      });

  m.def(
      "read_image",
      [](const std::vector<std::filesystem::path>& files, const std::string& layout) {
        return sylva::io::readImage(layout, files);
      },
      py::arg("files"), py::arg("layout"),
      "Read an image in a band layout (as `--layout` of the CLI: rgb, rgb+nir, cwfid, red+nir, ...): one file "
      "per slot of the layout. Errors name the file.");
  m.def(
      "imread", [](const std::filesystem::path& file) { return matToArray(sylva::io::readImageFile(file)); },
      py::arg("file"), "Decode one image file as stored (8/16-bit or float; channels in OpenCV's BGR order).");
  m.def(
      "index",
      [](const MultispectralImage& img, const std::string& name) {
        const auto kind = sylva::spectral::parseIndex(name);
        if (!kind) throw Error(name, "not an index (ndvi, mndvi, vinorm, exg, exgr, ...)");
        return matToArray(sylva::spectral::computeIndex(*kind, img));
      },
      py::arg("image"), py::arg("name"), "A vegetation index map (float32, NaN where undefined).");

  py::class_<sylva::vegetation::Detector, std::shared_ptr<sylva::vegetation::Detector>>(m, "Detector")
      .def_property_readonly("name", &sylva::vegetation::Detector::name)
      .def_property_readonly("parameters",
                             [](const sylva::vegetation::Detector& d) { return jsonToPython(d.parameters()); })
      .def(
          "detect",
          [](const sylva::vegetation::Detector& d, const MultispectralImage& img) {
            sylva::vegetation::VegetationDetection r;
            {
              py::gil_scoped_release release;
              r = d.detect(img);
            }
            py::dict out;
            out["mask"] = matToArray(r.mask);
            out["score"] = r.score.empty() ? py::object(py::none()) : py::object(matToArray(r.score));
            out["info"] = jsonToPython(r.info);
            out["milliseconds"] = r.milliseconds;
            return out;
          },
          py::arg("image"),
          "Detect vegetation: {'mask': uint8 (255 = vegetation), 'score': float32 or None, 'info': dict, "
          "'milliseconds': float}. Releases the GIL while it runs.");
  m.def(
      "detector",
      [](const std::string& spec) {
        return std::shared_ptr<sylva::vegetation::Detector>(sylva::vegetation::makeDetector(spec));
      },
      py::arg("spec"),
      ("A vegetation detector from a method spec, the grammar of the CLI's --methods: " +
       sylva::vegetation::detectorSpecSummary())
          .c_str());

  m.def(
      "superpixels",
      [](const MultispectralImage& img, double sigma, double k, int minSize) {
        sylva::segmentation::ImageParams p;
        p.sigma = sigma;
        p.k = k;
        p.minSize = minSize;
        return matToArray(sylva::segmentation::segmentImage(img, img.bands(), p).labels);
      },
      py::arg("image"), py::arg("sigma") = 0.5, py::arg("k") = 300.0, py::arg("min_size") = 100,
      "Felzenszwalb-Huttenlocher superpixels over all bands: int32 labels 0..n-1 (-1 = invalid pixel).");

  m.def(
      "read_cloud", [](const std::filesystem::path& file) { return cloudToArray(sylva::io::readPointCloud(file)); },
      py::arg("file"), "Read a point cloud (KITTI .bin, PLY, PCD, Oakland ASCII) as an (N, 4) float32 array x, y, z, intensity.");
  m.def(
      "read_labels",
      [](const std::filesystem::path& file) {
        const std::vector<std::uint32_t> v = sylva::io::readLabelFile(file);
        py::array_t<std::uint32_t> out(static_cast<py::ssize_t>(v.size()));
        std::copy(v.begin(), v.end(), out.mutable_data());
        return out;
      },
      py::arg("file"), "Read a .label file (uint32 per point, SemanticKITTI layout).");

  py::class_<PyCloudClassifier>(m, "CloudClassifier", "A lidar structure classifier from `sylva train structure`")
      .def_static("load", &loadCloudClassifierFile, py::arg("path"),
                  "Load a model file, the folder `sylva train structure --out` wrote, or a shipped model by name "
                  "(oakland-structure, oakland-munoz, rellis-ouster-structure).")
      .def_property_readonly("method", [](const PyCloudClassifier& c) { return c.model->method(); })
      .def_property_readonly("classes",
                             [](const PyCloudClassifier& c) {
                               std::vector<std::string> names;
                               for (const auto& k : c.model->grouping().classes) names.push_back(k.name);
                               return names;
                             })
      .def(
          "classify",
          [](const PyCloudClassifier& c, const py::array& points) {
            const sylva::PointCloud cloud = cloudFromArray(points);
            sylva::terrain::CloudClassification r;
            {
              py::gil_scoped_release release;
              r = c.model->classify(cloud);
            }
            py::array_t<std::int32_t> out(static_cast<py::ssize_t>(r.classOfPoint.size()));
            std::copy(r.classOfPoint.begin(), r.classOfPoint.end(), out.mutable_data());
            return out;
          },
          py::arg("points"),
          "Class index per point (into .classes), -1 for unusable points. `points`: (N, 3+) array, an "
          "unorganised cloud.");
  m.attr("StructureClassifier") = m.attr("CloudClassifier");
}
