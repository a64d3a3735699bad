// The factory of the terrain cloud classifiers. Contract: include/sylva/terrain/cloud_classifier.hpp.
#include "sylva/terrain/cloud_classifier.hpp"

#include "sylva/core/error.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"

namespace sylva::terrain {

std::unique_ptr<CloudClassifier> loadCloudClassifier(const nlohmann::json& document,
                                                     const CompanionReader& readCompanion,
                                                     const std::string& subject,
                                                     const std::string& expectedMethod) {
  const std::string method = cloudModelMethod(document, subject);
  if (!expectedMethod.empty() && method != expectedMethod)
    throw Error(subject, "model method is '" + method + "', expected '" + expectedMethod + "'");
  if (method == "structure")
    return std::make_unique<StructureClassifier>(StructureClassifier::fromModelFiles(document, readCompanion, subject));
  if (method == "lalonde") return std::make_unique<LalondeClassifier>(LalondeClassifier::fromModelFiles(document, subject));
  throw Error(subject, "unknown cloud model method '" + method + "' (known: structure, lalonde)");
}

}  // namespace sylva::terrain
