// Model files for the terrain tests: what the CLI does (apps/sylva/cloud_support.cpp) — the
// classifier's documents stored side by side through io::AtomicFileSet, read back through
// terrain::loadCloudClassifier or a method's fromModelFiles.
#pragma once

#include <filesystem>
#include <string>

#include "sylva/io/file_set.hpp"
#include "sylva/terrain/cloud_classifier.hpp"
#include "sylva/terrain/lalonde_classifier.hpp"
#include "sylva/terrain/structure_classifier.hpp"

namespace sylva::terrain::model_files {

inline void saveModel(const CloudClassifier& classifier, const std::filesystem::path& path) {
  ModelFiles files = classifier.toModelFiles(path.filename().string());
  io::AtomicFileSet set;
  for (auto& [name, bytes] : files.companions) set.add(path.parent_path() / name, std::move(bytes));
  set.addJson(path, files.document);
  set.commit();
}

inline CompanionReader companionsBeside(const std::filesystem::path& path) {
  return [folder = path.parent_path()](const std::string& name) { return io::readFileBytes(folder / name); };
}

inline StructureClassifier loadStructure(const std::filesystem::path& path) {
  return StructureClassifier::fromModelFiles(io::readJsonFile(path), companionsBeside(path), path.string());
}

inline LalondeClassifier loadLalonde(const std::filesystem::path& path) {
  return LalondeClassifier::fromModelFiles(io::readJsonFile(path), path.string());
}

inline std::unique_ptr<CloudClassifier> loadAny(const std::filesystem::path& path, const std::string& method = "") {
  return loadCloudClassifier(io::readJsonFile(path), companionsBeside(path), path.string(), method);
}

}  // namespace sylva::terrain::model_files
