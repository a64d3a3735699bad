// Structure classifier (ch. 8). Contract: include/sylva/terrain/structure_classifier.hpp.
#include "sylva/terrain/structure_classifier.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"

namespace sylva::terrain {
namespace {

using Clock = std::chrono::steady_clock;

// scores (one row per entry of `rows`, the input index of each row) blended with the mean score
// of the row's segment: (1 - f) * own + f * mean. Sums in double, serial: deterministic.
void fuseSegmentScores(cv::Mat& scores, const std::vector<int>& rows, const StructureFeatures& f, double fusion) {
  const int k = scores.cols;
  std::vector<double> sum(static_cast<std::size_t>(f.segmentCount) * k, 0.0);
  std::vector<int> count(static_cast<std::size_t>(f.segmentCount), 0);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int s = f.segment[static_cast<std::size_t>(rows[r])];
    if (s < 0) continue;
    ++count[static_cast<std::size_t>(s)];
    const float* row = scores.ptr<float>(static_cast<int>(r));
    for (int c = 0; c < k; ++c) sum[static_cast<std::size_t>(s) * k + c] += row[c];
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int s = f.segment[static_cast<std::size_t>(rows[r])];
    if (s < 0) continue;
    float* row = scores.ptr<float>(static_cast<int>(r));
    for (int c = 0; c < k; ++c)
      row[c] = static_cast<float>((1 - fusion) * row[c] +
                                  fusion * sum[static_cast<std::size_t>(s) * k + c] / count[static_cast<std::size_t>(s)]);
  }
}

}  // namespace

const char* toString(StructureLearner learner) noexcept {
  return learner == StructureLearner::Svm ? "svm" : "forest";
}

StructureLearner parseStructureLearner(const std::string& text) {
  if (text == "svm") return StructureLearner::Svm;
  if (text == "forest") return StructureLearner::Forest;
  throw Error("structure.learner", "expected svm or forest, got '" + text + "'");
}

const ParamTable<StructureClassifierParams>& StructureClassifierParams::table() {
  using P = StructureClassifierParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .nested("features", &P::features, StructureFeatureParams::table())
          .choice("learner", &P::learner, {{"forest", StructureLearner::Forest}, {"svm", StructureLearner::Svm}},
                  "per-point classifier (random forest or RBF SVM, §8.2.3)")
          .integer("maxSamplesPerClass", &P::maxSamplesPerClass, Bounds::atLeast(0),
                   "training points per class (0 = the learner's default: forest 10000, SVM 4000)")
          .real("segmentFusion", &P::segmentFusion, Bounds::between(0, 1),
                "weight of the segment's mean score in each point's score (0 = per-point decisions)")
          .flag("tuneDecision", &P::tuneDecision, "tune per-class score scales by leave-one-cloud-out")
          .real("tunePrecisionKeep", &P::tunePrecisionKeep, Bounds::between(0, 1),
                "tuning keeps every class's precision >= this x its untuned precision")
          .integer("seed", &P::seed, Bounds::any(), "training-sample draw and learner seed");
  return t;
}

void StructureClassifierParams::validate() const {
  table().validate(*this, "structure");
  // The learners' own parameters (ml) name their fields "svm.C", "forest.trees": nest them.
  try {
    svm.validate();
    forest.validate();
  } catch (const Error& e) {
    throw Error("structure." + e.subject(), e.problem());
  }
}

std::size_t StructureClassifierParams::samplesPerClass() const {
  if (maxSamplesPerClass > 0) return maxSamplesPerClass;
  return learner == StructureLearner::Svm ? 4000 : 10000;
}

StructureClassifier::StructureClassifier(StructureClassifierParams params) : params_(std::move(params)) {
  params_.validate();
}
StructureClassifier::~StructureClassifier() = default;
StructureClassifier::StructureClassifier(StructureClassifier&&) noexcept = default;
StructureClassifier& StructureClassifier::operator=(StructureClassifier&&) noexcept = default;

const ml::Classifier& StructureClassifier::model() const {
  if (!model_) throw Error("structure classifier", "not trained");
  return *model_;
}

void StructureClassifier::train(const std::vector<PointCloud>& clouds, const LabelGrouping& grouping,
                                const ProgressFn& progress) {
  if (clouds.empty()) throw Error("structure classifier", "no training clouds");
  std::vector<StructureFeatures> feats;
  feats.reserve(clouds.size());
  std::vector<const StructureFeatures*> fp;
  std::vector<const std::vector<std::uint32_t>*> lp;
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    if (!clouds[c].hasLabels()) throw Error("cloud " + std::to_string(c), "training cloud has no labels");
    const auto t0 = Clock::now();
    feats.push_back(computeStructureFeatures(clouds[c], params_.features));
    if (progress) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "features of cloud %zu/%zu: %zu points, %d segments, %.1f s", c + 1,
                    clouds.size(), clouds[c].size(), feats.back().segmentCount,
                    std::chrono::duration<double>(Clock::now() - t0).count());
      progress(buf);
    }
  }
  for (std::size_t c = 0; c < clouds.size(); ++c) {
    fp.push_back(&feats[c]);
    lp.push_back(&clouds[c].labels);
  }
  trainFeatures(fp, lp, grouping, progress);
}

namespace {

// The training set: per cloud at most samplesPerClass() points per class (seed + cloud index),
// then the union capped again with the seed. `use` selects the clouds (cross-validation folds).
ml::TrainingSet drawDataset(const StructureClassifierParams& params, const std::vector<const StructureFeatures*>& features,
                        const std::vector<std::vector<int>>& classes, const std::vector<std::size_t>& use,
                        const LabelGrouping& grouping, const std::vector<std::string>& names) {
  const int k = static_cast<int>(grouping.classes.size());
  const int dims = static_cast<int>(names.size());
  cv::Mat pooled(0, dims, CV_32F);
  std::vector<int> pooledLabels;
  for (std::size_t c : use) {
    const StructureFeatures& f = *features[c];
    const std::vector<int>& cls = classes[c];
    for (int r : drawTrainingRows(cls, k, params.samplesPerClass(), params.seed + c)) {
      if (!f.usable[static_cast<std::size_t>(r)]) continue;
      pooled.push_back(f.matrix.row(r));
      pooledLabels.push_back(cls[static_cast<std::size_t>(r)]);
    }
  }
  const std::vector<int> keep = drawTrainingRows(pooledLabels, k, params.samplesPerClass(), params.seed);
  ml::TrainingSet data;
  data.features = cv::Mat(static_cast<int>(keep.size()), dims, CV_32F);
  data.labels.resize(keep.size());
  for (std::size_t i = 0; i < keep.size(); ++i) {
    pooled.row(keep[i]).copyTo(data.features.row(static_cast<int>(i)));
    data.labels[i] = pooledLabels[static_cast<std::size_t>(keep[i])];
  }
  for (const auto& c : grouping.classes) data.classNames.push_back(c.name);
  data.featureNames = names;
  return data;
}

std::unique_ptr<ml::Classifier> makeLearner(const StructureClassifierParams& params) {
  if (params.learner == StructureLearner::Svm) return std::make_unique<ml::SvmClassifier>(params.svm);
  return std::make_unique<ml::ForestClassifier>(params.forest);
}

}  // namespace

void StructureClassifier::trainFeatures(const std::vector<const StructureFeatures*>& features,
                                        const std::vector<const std::vector<std::uint32_t>*>& labels,
                                        const LabelGrouping& grouping, const ProgressFn& progress) {
  if (features.empty() || features.size() != labels.size())
    throw Error("structure classifier", "need one label vector per feature set (and at least one)");
  const int k = static_cast<int>(grouping.classes.size());
  const std::vector<std::string> names = structureFeatureNames(params_.features);
  const int dims = static_cast<int>(names.size());
  std::vector<std::vector<int>> classes;
  std::vector<std::size_t> all;
  for (std::size_t c = 0; c < features.size(); ++c) {
    const StructureFeatures& f = *features[c];
    const std::string subject = "cloud " + std::to_string(c);
    if (f.names != names) throw Error(subject, "features were computed with other parameters");
    if (labels[c]->size() != f.usable.size()) throw Error(subject, "labels and features differ in length");
    classes.push_back(classesOfLabels(*labels[c], grouping, subject));
    all.push_back(c);
  }
  if (params_.tuneDecision && features.size() < 2)
    throw Error("structure.tuneDecision", "needs at least two training clouds (leave-one-cloud-out)");
  ml::TrainingSet data = drawDataset(params_, features, classes, all, grouping, names);
  std::unique_ptr<ml::Classifier> model = makeLearner(params_);
  // A class absent from the data (RELLIS 000104 has no pole / log points) is fine for the forest
  // (it is then never predicted, and said so); the SVM needs every class.
  const auto counts = data.classCounts();
  for (int c = 0; c < k; ++c)
    if (counts[static_cast<std::size_t>(c)] == 0) {
      const std::string& name = grouping.classes[static_cast<std::size_t>(c)].name;
      if (!model->acceptsEmptyClasses())
        throw Error("structure classifier", "class '" + name + "' has no training points");
      if (progress) progress("class '" + name + "' has no training points: the model will never predict it");
    }
  const auto t0 = Clock::now();
  model->train(data);
  if (progress) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s trained on %zu samples x %d features in %.1f s", toString(params_.learner),
                  data.labels.size(), dims, std::chrono::duration<double>(Clock::now() - t0).count());
    progress(buf);
  }
  tuning_ = DecisionTuning{};
  if (params_.tuneDecision) {
    // Leave-one-cloud-out: out-of-fold fused scores of every training cloud, then the per-class
    // scales that maximise their balanced accuracy (cloud_model.hpp tuneDecisionScales).
    cv::Mat oof(0, k, CV_32F);
    std::vector<int> oofClass;
    for (std::size_t held = 0; held < features.size(); ++held) {
      const auto tf = Clock::now();
      std::vector<std::size_t> use;
      for (std::size_t c : all)
        if (c != held) use.push_back(c);
      ml::TrainingSet fold = drawDataset(params_, features, classes, use, grouping, names);
      std::unique_ptr<ml::Classifier> m = makeLearner(params_);
      m->train(fold);
      std::vector<int> rows;
      const cv::Mat sc = fusedScores(*m, *features[held], rows);
      oof.push_back(sc);
      for (int r : rows) oofClass.push_back(classes[held][static_cast<std::size_t>(r)]);
      if (progress) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "decision tuning: fold %zu/%zu (cloud %zu held out) in %.1f s", held + 1,
                      features.size(), held, std::chrono::duration<double>(Clock::now() - tf).count());
        progress(buf);
      }
    }
    ml::DecisionRule rule = tuneDecisionScales(oof, oofClass, &tuning_.balancedAfter, &tuning_.balancedBefore,
                                               params_.tunePrecisionKeep);
    tuning_.tuned = true;
    tuning_.scale = rule.scale;
    model->setDecisionRule(rule);
    if (progress) {
      std::string msg = "decision tuning: cross-validated balanced accuracy " + std::to_string(tuning_.balancedBefore) +
                        " -> " + std::to_string(tuning_.balancedAfter) + ", scales";
      for (double v : rule.scale) msg += " " + std::to_string(v);
      progress(msg);
    }
  }
  model_ = std::move(model);
  trainingSamples_ = data.labels.size();
  grouping_ = grouping;
}

CloudClassification StructureClassifier::classify(const PointCloud& cloud) const {
  model();  // throws when untrained, before the feature pass
  return classifyFeatures(computeStructureFeatures(cloud, params_.features));
}

cv::Mat StructureClassifier::fusedScores(const ml::Classifier& m, const StructureFeatures& f,
                                         std::vector<int>& rows) const {
  const std::size_t n = f.usable.size();
  // Rows are scored once per representative (points of one voxel share a row), then expanded.
  std::vector<int> unique, slotOfRow;
  rows.clear();
  rows.reserve(n);
  std::vector<int> slot(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!f.usable[i]) continue;
    const std::size_t rep = f.representative.size() == n && f.representative[i] >= 0
                                ? static_cast<std::size_t>(f.representative[i])
                                : i;
    if (slot[rep] < 0) {
      slot[rep] = static_cast<int>(unique.size());
      unique.push_back(static_cast<int>(rep));
    }
    rows.push_back(static_cast<int>(i));
    slotOfRow.push_back(slot[rep]);
  }
  const int classes = static_cast<int>(m.classCount());
  cv::Mat scores(static_cast<int>(rows.size()), classes, CV_32F);
  if (rows.empty()) return scores;
  // Blocks of representatives: the per-call buffers (copied rows, scaled doubles, votes) stay a
  // few MB and are reused, instead of N x D copies of fresh memory (page faults dominate on a
  // shared VM).
  constexpr std::size_t kBlock = 8192;
  const std::size_t rowBytes = static_cast<std::size_t>(f.matrix.cols) * sizeof(float);
  cv::Mat uniqueScores(static_cast<int>(unique.size()), classes, CV_32F);
  cv::Mat x;
  for (std::size_t b0 = 0; b0 < unique.size(); b0 += kBlock) {
    const std::size_t nb = std::min(kBlock, unique.size() - b0);
    x.create(static_cast<int>(nb), f.matrix.cols, CV_32F);
    for (std::size_t r = 0; r < nb; ++r)
      std::memcpy(x.ptr<float>(static_cast<int>(r)), f.matrix.ptr<float>(unique[b0 + r]), rowBytes);
    m.predictScores(x).copyTo(uniqueScores.rowRange(static_cast<int>(b0), static_cast<int>(b0 + nb)));
  }
  const std::size_t scoreBytes = static_cast<std::size_t>(classes) * sizeof(float);
  for (std::size_t r = 0; r < rows.size(); ++r)
    std::memcpy(scores.ptr<float>(static_cast<int>(r)), uniqueScores.ptr<float>(slotOfRow[r]), scoreBytes);
  if (params_.segmentFusion > 0) fuseSegmentScores(scores, rows, f, params_.segmentFusion);
  return scores;
}

CloudClassification StructureClassifier::classifyFeatures(const StructureFeatures& f) const {
  const ml::Classifier& m = model();
  if (f.names != structureFeatureNames(params_.features))
    throw Error("structure classifier", "features were computed with other parameters than the model's");
  CloudClassification out;
  out.timings = f.times;
  const auto t0 = Clock::now();
  const std::size_t n = f.usable.size();
  std::vector<int> rows;
  const cv::Mat scores = fusedScores(m, f, rows);
  std::vector<int> pred;
  if (!rows.empty()) pred = m.decide(scores);
  out.classOfPoint.assign(n, kUnclassified);
  for (std::size_t r = 0; r < rows.size(); ++r) out.classOfPoint[static_cast<std::size_t>(rows[r])] = pred[r];
  out.timings.record("classify", millisecondsSince(t0));
  for (const auto& c : grouping_.classes) {
    out.classNames.push_back(c.name);
    out.classColors.push_back(c.colorBgr);
  }
  return out;
}

ModelFiles StructureClassifier::toModelFiles(const std::string& documentName) const {
  const ml::Classifier& m = model();
  const std::string classifierFile = documentName + ".classifier";
  ml::Classifier::Files learner = m.toFiles(classifierFile);
  nlohmann::json j = {{"format", kCloudModelFormat},
                      {"version", 1},
                      {"method", "structure"},
                      {"learner", toString(params_.learner)},
                      {"classifier_file", classifierFile},
                      {"features", params_.features.toJson()},
                      {"feature_names", structureFeatureNames(params_.features)},
                      {"training_samples", trainingSamples_},
                      {"max_samples_per_class", params_.samplesPerClass()},
                      {"seed", params_.seed},
                      {"segment_fusion", params_.segmentFusion},
                      {"grouping", grouping_.toJson()}};
  // The scales themselves live in the classifier's decision rule (its sidecar); this records how
  // they were learned.
  if (tuning_.tuned)
    j["decision_tuning"] = {{"method", "leave-one-cloud-out"},
                            {"precision_keep", params_.tunePrecisionKeep},
                            {"cv_balanced_accuracy_before", tuning_.balancedBefore},
                            {"cv_balanced_accuracy_after", tuning_.balancedAfter},
                            {"scale", tuning_.scale}};
  ModelFiles files;
  files.document = std::move(j);
  files.companions.emplace_back(classifierFile, std::move(learner.model));
  files.companions.emplace_back(classifierFile + ".json", std::move(learner.sidecar));
  return files;
}

StructureClassifier StructureClassifier::fromModelFiles(const nlohmann::json& j, const CompanionReader& readCompanion,
                                                        const std::string& subject) {
  checkCloudModelDocument(j, "structure", subject);
  StructureClassifierParams p;
  std::string classifierFile;
  std::vector<std::string> names;
  DecisionTuning tuning;
  try {
    p.learner = parseStructureLearner(j.at("learner").get<std::string>());
    p.features = StructureFeatureParams::fromJson(j.at("features"), subject);
    classifierFile = j.at("classifier_file").get<std::string>();
    names = j.at("feature_names").get<std::vector<std::string>>();
    p.seed = j.at("seed").get<std::uint64_t>();
    p.segmentFusion = j.value("segment_fusion", 0.0);  // absent in models from before the option
    if (j.contains("decision_tuning")) {
      const nlohmann::json& t = j.at("decision_tuning");
      p.tuneDecision = true;
      p.tunePrecisionKeep = t.at("precision_keep").get<double>();
      tuning.tuned = true;
      tuning.balancedBefore = t.at("cv_balanced_accuracy_before").get<double>();
      tuning.balancedAfter = t.at("cv_balanced_accuracy_after").get<double>();
      tuning.scale = t.at("scale").get<std::vector<double>>();
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(subject, std::string("malformed structure model: ") + e.what());
  }
  if (names != structureFeatureNames(p.features))
    throw Error(subject, "feature_names do not match the feature parameters");
  if (classifierFile.empty() || classifierFile.find_first_of("/\\") != std::string::npos)
    throw Error(subject, "classifier_file must be a plain file name beside the model");
  StructureClassifier sc(p);
  sc.grouping_ = readModelGrouping(j, subject);
  sc.trainingSamples_ = j.value("training_samples", std::size_t{0});
  sc.tuning_ = tuning;
  const std::string learnerModel = readCompanion(classifierFile);
  const std::string learnerSidecar = readCompanion(classifierFile + ".json");
  // Errors about the companion name it beside the document (the subject's folder), as the user sees it.
  const std::string companionSubject = (std::filesystem::path(subject).parent_path() / classifierFile).string();
  sc.model_ = ml::loadClassifierFromBytes(learnerSidecar, learnerModel, companionSubject);
  if (sc.model_->featureNames() != names)
    throw Error(subject, "the classifier file's features differ from the model's");
  if (sc.model_->classCount() != static_cast<int>(sc.grouping_.classes.size()))
    throw Error(subject, "the classifier file's classes differ from the grouping's");
  return sc;
}

}  // namespace sylva::terrain
