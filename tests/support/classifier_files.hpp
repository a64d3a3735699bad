// Test helper: writes a classifier's model document (ml::Classifier::toFiles) to `path` and
// `path + ".json"` as the CLI does — model first, sidecar second, each atomically — so a crash in
// between leaves a sidecar whose checksum no longer matches. ml itself writes no files.
#pragma once

#include <filesystem>

#include "sylva/io/atomic_write.hpp"
#include "sylva/ml/classifier.hpp"

namespace sylva::test {

inline void saveClassifier(const ml::Classifier& classifier, const std::filesystem::path& path) {
  const ml::Classifier::Files files = classifier.toFiles(path.filename().string());
  io::writeFileAtomic(path, files.model);
  io::writeFileAtomic(std::filesystem::path(path.string() + ".json"), files.sidecar);
}

}  // namespace sylva::test
