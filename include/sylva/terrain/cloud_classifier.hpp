// CloudClassifier — the one interface of the terrain point-cloud classifiers (StructureClassifier,
// LalondeClassifier): classify a cloud into the classes of a LabelGrouping, produce the model as
// documents, and be rebuilt from them by loadCloudClassifier, which dispatches on the model's
// "method". New cloud methods implement this and add one line to loadCloudClassifier.
//
// Contract
// - classify(cloud): CloudClassification (cloud_model.hpp): one class index per input point, in
//   input order, kUnclassified for unusable points; class names / colours from grouping().
// - Methods take data, never files. toModelFiles(documentName) returns the model document (JSON,
//   cloud_model.hpp "Model documents") and its companion files as bytes, each named by a plain file
//   name (no folder) that the document refers to; `documentName` is the file name the document
//   will be stored under (companions are named after it: "<documentName>.classifier", ...). The
//   caller stores them side by side as one unit (io::AtomicFileSet).
// - loadCloudClassifier(document, readCompanion, subject): checks the document (format, version,
//   method), reads the companions it names through readCompanion(fileName) (which returns the
//   bytes or throws), and returns the classifier. Errors: sylva::Error(subject, ...) for a document
//   that is not a model or is malformed, an unknown method, or companions that do not match.
//   `expectedMethod` non-empty: a model of another method is an error too.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "sylva/core/label_grouping.hpp"
#include "sylva/core/point_cloud.hpp"
#include "sylva/terrain/cloud_model.hpp"

namespace sylva::terrain {

struct ModelFiles {
  nlohmann::json document;
  std::vector<std::pair<std::string, std::string>> companions;  // file name -> bytes
};

// Returns the bytes of the companion file `fileName` (stored beside the model document).
using CompanionReader = std::function<std::string(const std::string& fileName)>;

class CloudClassifier {
 public:
  virtual ~CloudClassifier() = default;

  virtual const char* method() const noexcept = 0;  // the model document's "method"
  virtual CloudClassification classify(const PointCloud& cloud) const = 0;
  virtual const LabelGrouping& grouping() const noexcept = 0;
  virtual ModelFiles toModelFiles(const std::string& documentName) const = 0;

 protected:
  CloudClassifier() = default;
  CloudClassifier(const CloudClassifier&) = default;
  CloudClassifier(CloudClassifier&&) = default;
  CloudClassifier& operator=(const CloudClassifier&) = default;
  CloudClassifier& operator=(CloudClassifier&&) = default;
};

std::unique_ptr<CloudClassifier> loadCloudClassifier(const nlohmann::json& document,
                                                     const CompanionReader& readCompanion,
                                                     const std::string& subject,
                                                     const std::string& expectedMethod = "");

}  // namespace sylva::terrain
