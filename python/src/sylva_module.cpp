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
#include "conversions.hpp"
#include "frame_bindings.hpp"
#include "fusion_bindings.hpp"
#include "simulator_bindings.hpp"

namespace py = pybind11;

namespace {

using sylva::Band;
using sylva::Error;
using sylva::MultispectralImage;
using namespace sylva::python;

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

  bindSimulator(m);
  bindFusion(m);
  bindFrames(m);
}
