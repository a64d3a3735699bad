// Contract: include/sylva/terrain/terrain_classifier.hpp.
#include "sylva/terrain/terrain_classifier.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>

#include "sylva/core/error.hpp"
#include "sylva/ml/forest.hpp"
#include "sylva/ml/svm.hpp"
#include "sylva/vegetation/detail/grid_searched_svm.hpp"
#include "terrain_detail.hpp"
#include "terrain_selection.hpp"

namespace sylva::terrain {

namespace detail {

// One learned machine: the multi-class SVM / forest over every class, or one one-vs-all SVM.
struct TerrainMachine {
  std::string className;             // "all" for multiclass / forest
  std::vector<std::string> groups;   // feature groups it reads
  std::vector<int> columns;          // their columns inside the full rows
  ml::GridSearchResult grid;
  std::unique_ptr<ml::Classifier> classifier;
};

struct TerrainModel {
  TerrainParams params;
  bool with3d = true;
  int hwogfDims = 0;
  std::vector<std::string> groups;
  std::vector<std::string> trained;  // class names learned (multiclass / forest: the classifier's order)
  ClassHistogramModels hsv;
  std::vector<features::VisualVocabulary> vocabularies;  // [0] RGB-SIFT, [1] opponent-SIFT
  std::vector<TerrainMachine> machines;

  void addWords(TerrainRegions& r) const {
    r.words.clear();
    for (std::size_t kind = 0; kind < vocabularies.size(); ++kind)
      r.words.push_back(features::regionWordHistograms(r.sift[kind], vocabularies[kind]));
  }
  std::vector<ClassSelection> selection;
  std::size_t regions = 0;

  // Class index (terrainClassNames) per row.
  std::vector<int> predict(const cv::Mat& rows) const {
    std::vector<int> out(static_cast<std::size_t>(rows.rows), kTerrainOther);
    if (rows.rows == 0) return out;
    const auto& names = terrainClassNames();
    auto indexOf = [&](const std::string& n) {
      return static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
    };
    if (params.learner != TerrainLearner::OneVsAll) {
      const std::vector<int> cls = machines.front().classifier->predict(rows);
      for (std::size_t i = 0; i < cls.size(); ++i) out[i] = indexOf(trained[static_cast<std::size_t>(cls[i])]);
      return out;
    }
    cv::Mat best(rows.rows, 1, CV_32F, cv::Scalar(0.0f));
    for (const TerrainMachine& m : machines) {
      const cv::Mat s = m.classifier->predictScores(selectColumns(rows, m.columns));
      const int c = indexOf(m.className);
      for (int i = 0; i < rows.rows; ++i) {
        const float v = s.at<float>(i, 1);  // the class's own column (classes "rest", name)
        if (v > best.at<float>(i)) {
          best.at<float>(i) = v;
          out[static_cast<std::size_t>(i)] = c;
        }
      }
    }
    return out;
  }
};

namespace {

std::vector<double> balancedWeights(const ml::TrainingSet& data) {
  const auto counts = data.classCounts();
  std::vector<double> w;
  for (std::size_t c = 0; c < counts.size(); ++c)
    w.push_back(counts[c] > 0 ? static_cast<double>(data.size()) /
                                    (static_cast<double>(counts.size()) * static_cast<double>(counts[c]))
                              : 1.0);
  return w;
}

std::unique_ptr<ml::Classifier> gridSearchedSvm(const ml::TrainingSet& data, const ml::GridSearchParams& grid,
                                                ml::GridSearchResult& result) {
  ml::SvmParams base;
  base.classWeights = balancedWeights(data);
  return vegetation::detail::trainGridSearchedSvm(data, grid, result, base);
}

ml::TrainingSet columnsOf(const ml::TrainingSet& data, const std::vector<int>& cols) {
  ml::TrainingSet t;
  t.labels = data.labels;
  t.classNames = data.classNames;
  t.features = selectColumns(data.features, cols);
  for (int c : cols) t.featureNames.push_back(data.featureNames[static_cast<std::size_t>(c)]);
  return t;
}

}  // namespace
}  // namespace detail

TerrainClassifier TerrainClassifier::train(const std::vector<Frame>& frames, const std::vector<TerrainTruth>& truths,
                                           const TerrainParams& params) {
  params.validate();
  if (frames.empty()) throw Error("terrain", "no training frames");
  if (truths.size() != frames.size())
    throw Error("terrain", std::to_string(truths.size()) + " truths for " + std::to_string(frames.size()) + " frames");
  auto model = std::make_unique<detail::TerrainModel>();
  model->params = params;
  const bool anyScan = std::any_of(frames.begin(), frames.end(), [](const Frame& f) { return f.scan() != nullptr; });
  const bool allScans = std::all_of(frames.begin(), frames.end(), [](const Frame& f) { return f.scan() != nullptr; });
  if (anyScan && !allScans) throw Error("terrain", "some training frames have a scan and some do not");
  model->with3d = allScans && params.regions == TerrainRegionMode::Regions;
  model->groups = terrainFeatureGroups(model->with3d);
  const auto& names = terrainClassNames();
  const std::size_t classes = names.size();
  std::vector<detail::TerrainRegions> regions;
  std::vector<std::vector<int>> labels;
  std::vector<std::vector<std::vector<float>>> classHsv(classes);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    StageTimings ignored;
    regions.push_back(detail::terrainRegions(frames[i], params, model->with3d, ignored));
    labels.push_back(detail::terrainRegionLabels(regions.back(), truths[i]));
    for (int k = 0; k < regions.back().seg.count; ++k) {
      const int c = labels.back()[static_cast<std::size_t>(k)];
      if (c >= 0) classHsv[static_cast<std::size_t>(c)].push_back(regions.back().hsv.histogram(k));
    }
  }
  model->hwogfDims = regions.front().hwogfDims;
  // Visual vocabularies from the descriptors of the labelled training regions, then per-class
  // mean word histograms.
  model->hsv.wordModels.assign(2, std::vector<std::vector<float>>(classes - 1));
  for (std::size_t kind = 0; kind < 2; ++kind) {
    std::vector<cv::Mat> rows;
    for (std::size_t i = 0; i < regions.size(); ++i) {
      const features::RegionDescriptors& d = regions[i].sift[kind];
      for (int q = 0; q < d.sift.descriptors.rows; ++q) {
        const int region = d.region[static_cast<std::size_t>(q)];
        if (region >= 0 && labels[i][static_cast<std::size_t>(region)] >= 0) rows.push_back(d.sift.descriptors.row(q));
      }
    }
    cv::Mat all;
    if (!rows.empty()) cv::vconcat(rows, all);
    features::VocabularyParams vp;
    vp.words = params.siftWords;
    model->vocabularies.push_back(
        features::VisualVocabulary::learn(all, detail::kTerrainSiftKinds[kind], detail::terrainSiftParams(params), vp));
  }
  for (detail::TerrainRegions& r : regions) model->addWords(r);
  for (std::size_t kind = 0; kind < 2; ++kind)
    for (std::size_t c = 0; c + 1 < classes; ++c) {
      std::vector<std::vector<float>> hs;
      for (std::size_t i = 0; i < regions.size(); ++i)
        for (int k = 0; k < regions[i].seg.count; ++k)
          if (labels[i][static_cast<std::size_t>(k)] == static_cast<int>(c) && regions[i].words[kind].hasWords(k))
            hs.push_back(regions[i].words[kind].histograms.histogram(k));
      if (!hs.empty()) model->hsv.wordModels[kind][c] = features::histogramModel(hs);
    }
  model->hsv.models.assign(classes - 1, {});  // "other" has no model
  for (std::size_t c = 0; c + 1 < classes; ++c)
    if (!classHsv[c].empty()) model->hsv.models[c] = features::histogramModel(classHsv[c]);
  model->hsv.build();
  for (std::size_t c = 0; c < classes; ++c)
    if (!classHsv[c].empty()) model->trained.push_back(names[c]);
  if (model->trained.size() < 2)
    throw Error("terrain", "the training frames hold regions of " + std::to_string(model->trained.size()) +
                               " class(es); at least 2 are needed");
  ml::TrainingSet data;
  data.classNames = model->trained;
  for (const std::string& g : model->groups)
    for (const std::string& n : detail::groupFeatureNames(g, model->hwogfDims)) data.featureNames.push_back(n);
  std::vector<cv::Mat> rows;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const cv::Mat f = detail::terrainFeatureRows(regions[i], model->hsv, model->groups);
    for (int k = 0; k < f.rows; ++k) {
      const int c = labels[i][static_cast<std::size_t>(k)];
      if (c < 0) continue;
      rows.push_back(f.row(k));
      data.labels.push_back(static_cast<int>(
          std::find(model->trained.begin(), model->trained.end(), names[static_cast<std::size_t>(c)]) -
          model->trained.begin()));
    }
  }
  cv::vconcat(rows, data.features);
  model->regions = data.size();
  std::vector<int> all(static_cast<std::size_t>(data.features.cols));
  for (std::size_t j = 0; j < all.size(); ++j) all[j] = static_cast<int>(j);
  if (params.learner == TerrainLearner::MultiClass) {
    detail::TerrainMachine m{"all", model->groups, all, {}, nullptr};
    m.classifier = detail::gridSearchedSvm(data, params.grid, m.grid);
    model->machines.push_back(std::move(m));
  } else if (params.learner == TerrainLearner::Forest) {
    detail::TerrainMachine m{"all", model->groups, all, {}, nullptr};
    m.classifier = std::make_unique<ml::ForestClassifier>(ml::ForestParams{});
    m.classifier->train(data);
    model->machines.push_back(std::move(m));
  } else {
    for (std::size_t c = 0; c < model->trained.size(); ++c) {
      if (model->trained[c] == "other") continue;
      ml::TrainingSet binary = data;
      binary.classNames = {"rest", model->trained[c]};
      for (int& l : binary.labels) l = l == static_cast<int>(c) ? 1 : 0;
      ClassSelection sel{model->trained[c], {}};
      detail::TerrainMachine m;
      m.className = model->trained[c];
      m.groups = detail::forwardSelectGroups(binary, model->groups, model->hwogfDims, params, sel.steps);
      m.columns = detail::groupColumns(model->groups, m.groups, model->hwogfDims);
      m.classifier = detail::gridSearchedSvm(detail::columnsOf(binary, m.columns), params.grid, m.grid);
      model->selection.push_back(std::move(sel));
      model->machines.push_back(std::move(m));
    }
  }
  return TerrainClassifier(std::move(model));
}

TerrainResult TerrainClassifier::classify(const Frame& frame) const {
  const auto start = std::chrono::steady_clock::now();
  TerrainResult out;
  detail::TerrainRegions r = detail::terrainRegions(frame, model_->params, model_->with3d, out.timings);
  const auto t0 = std::chrono::steady_clock::now();
  model_->addWords(r);
  const std::vector<int> cls = model_->predict(detail::terrainFeatureRows(r, model_->hsv, model_->groups));
  out.regions = r.seg.count;
  out.lidarRegions = r.lidarRegions;
  out.regionLabels = r.seg.labels;
  out.classes = cv::Mat(r.seg.labels.size(), CV_8UC1, cv::Scalar(kTerrainUnknown));
  for (int y = 0; y < out.classes.rows; ++y) {
    const int* l = r.seg.labels.ptr<int>(y);
    std::uint8_t* c = out.classes.ptr<std::uint8_t>(y);
    for (int x = 0; x < out.classes.cols; ++x)
      if (l[x] >= 0) c[x] = static_cast<std::uint8_t>(cls[static_cast<std::size_t>(l[x])]);
  }
  if (frame.scan() != nullptr) {
    out.pointClasses.assign(frame.scan()->cloud.size(), kTerrainUnknown);
    for (std::size_t i = 0; i < r.regionOfPoint.size(); ++i)
      if (r.regionOfPoint[i] >= 0)
        out.pointClasses[i] = static_cast<std::uint8_t>(cls[static_cast<std::size_t>(r.regionOfPoint[i])]);
  }
  const auto t1 = std::chrono::steady_clock::now();
  out.timings.add("classify", std::chrono::duration<double, std::milli>(t1 - t0).count());
  out.timings.setTotalMs(std::chrono::duration<double, std::milli>(t1 - start).count());
  return out;
}

nlohmann::json TerrainClassifier::toDocument() const {
  const detail::TerrainModel& m = *model_;
  nlohmann::json hsv = nlohmann::json::object();
  for (std::size_t c = 0; c < m.hsv.models.size(); ++c)
    if (!m.hsv.models[c].empty()) hsv[terrainClassNames()[c]] = m.hsv.models[c];
  nlohmann::json vocabularies = nlohmann::json::array();
  for (const features::VisualVocabulary& v : m.vocabularies) vocabularies.push_back(v.toJson());
  nlohmann::json wordModels = nlohmann::json::object();
  for (std::size_t kind = 0; kind < m.hsv.wordModels.size(); ++kind) {
    nlohmann::json perClass = nlohmann::json::object();
    for (std::size_t c = 0; c < m.hsv.wordModels[kind].size(); ++c)
      if (!m.hsv.wordModels[kind][c].empty()) perClass[terrainClassNames()[c]] = m.hsv.wordModels[kind][c];
    wordModels[std::string(features::colourSiftName(detail::kTerrainSiftKinds[kind]))] = perClass;
  }
  nlohmann::json machines = nlohmann::json::array();
  for (const detail::TerrainMachine& t : m.machines) {
    const ml::Classifier::Files files = t.classifier->toFiles("terrain." + t.className);
    machines.push_back({{"class", t.className},
                        {"groups", t.groups},
                        {"grid_search", {{"C", t.grid.bestC}, {"gamma", t.grid.bestGamma}, {"score", t.grid.bestScore}}},
                        {"sidecar", nlohmann::json::parse(files.sidecar)},
                        {"model", files.model}});
  }
  nlohmann::json selection = nlohmann::json::array();
  for (const ClassSelection& s : m.selection) {
    nlohmann::json steps = nlohmann::json::array();
    for (const SelectionStep& st : s.steps) steps.push_back({{"group", st.group}, {"cv_balanced_accuracy", st.score}});
    selection.push_back({{"class", s.className}, {"steps", steps}});
  }
  nlohmann::json groups = nlohmann::json::object();
  for (const std::string& g : m.groups) groups[g] = detail::groupFeatureNames(g, m.hwogfDims);
  return {{"format", kTerrainModelFormat},
          {"version", 1},
          {"method", "terrain"},
          {"params", TerrainParams::table().toJson(m.params)},
          {"classes", terrainClassNames()},
          {"trained_classes", m.trained},
          {"uses_3d", m.with3d},
          {"feature_groups", m.groups},
          {"features", groups},
          {"hwogf_dims", m.hwogfDims},
          {"hsv_bins", features::HsvHistogramParams{}.bins()},
          {"hsv_models", hsv},
          {"vocabularies", vocabularies},
          {"word_models", wordModels},
          {"classifiers", machines},
          {"selection", selection},
          {"training_regions", m.regions}};
}

namespace {

std::string joinNames(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s + "]";
}

}  // namespace

TerrainClassifier TerrainClassifier::fromDocument(const nlohmann::json& doc, const std::string& subject) {
  if (!doc.is_object() || !doc.contains("format")) throw Error(subject, "not a sylva model document (no \"format\")");
  const std::string format = doc["format"].is_string() ? doc["format"].get<std::string>() : "?";
  if (format != kTerrainModelFormat) {
    const std::string method = doc.contains("method") && doc["method"].is_string() ? doc["method"].get<std::string>() : "";
    throw Error(subject, "is a " + format + (method.empty() ? "" : " (method " + method + ")") +
                             " document, not a terrain model (train one with sylva train terrain)");
  }
  try {
    if (doc.at("version").get<int>() != 1)
      throw Error(subject, "terrain model version " + doc.at("version").dump() + " is not supported (1)");
    const auto classes = doc.at("classes").get<std::vector<std::string>>();
    if (classes != terrainClassNames())
      throw Error(subject, "model classes " + joinNames(classes) + " differ from this build's terrain classes " +
                               joinNames(terrainClassNames()));
    const int bins = doc.at("hsv_bins").get<int>();
    if (bins != features::HsvHistogramParams{}.bins())
      throw Error(subject, "model HSV histograms have " + std::to_string(bins) + " bins, this build uses " +
                               std::to_string(features::HsvHistogramParams{}.bins()) + " (20:4:3)");
    auto model = std::make_unique<detail::TerrainModel>();
    TerrainParams::table().readJson(model->params, doc.at("params"), "params");
    model->params.validate("params");
    model->with3d = doc.at("uses_3d").get<bool>();
    model->hwogfDims = doc.at("hwogf_dims").get<int>();
    model->groups = doc.at("feature_groups").get<std::vector<std::string>>();
    if (model->groups != terrainFeatureGroups(model->with3d))
      throw Error(subject, "feature groups " + joinNames(model->groups) + " differ from " +
                               joinNames(terrainFeatureGroups(model->with3d)));
    model->trained = doc.at("trained_classes").get<std::vector<std::string>>();
    for (const std::string& c : model->trained)
      if (std::find(classes.begin(), classes.end(), c) == classes.end())
        throw Error(subject, "trained class '" + c + "' is not a terrain class");
    model->hsv.models.assign(terrainClassNames().size() - 1, {});
    for (const auto& [name, values] : doc.at("hsv_models").items()) {
      const auto it = std::find(classes.begin(), classes.end(), name);
      if (it == classes.end() || name == "other") throw Error(subject, "hsv_models: unknown class '" + name + "'");
      auto h = values.get<std::vector<float>>();
      if (static_cast<int>(h.size()) != bins)
        throw Error(subject, "hsv_models." + name + " has " + std::to_string(h.size()) + " bins, expected " +
                                 std::to_string(bins));
      for (float v : h)
        if (!std::isfinite(v)) throw Error(subject, "hsv_models." + name + " holds a non-finite value");
      model->hsv.models[static_cast<std::size_t>(it - classes.begin())] = std::move(h);
    }
    model->hsv.build();
    const nlohmann::json& vocabs = doc.at("vocabularies");
    if (!vocabs.is_array() || vocabs.size() != 2) throw Error(subject, "vocabularies: expected 2 (rgb-sift, opponent-sift)");
    model->hsv.wordModels.assign(2, std::vector<std::vector<float>>(classes.size() - 1));
    for (std::size_t kind = 0; kind < 2; ++kind) {
      features::VisualVocabulary v = features::VisualVocabulary::fromJson(vocabs[kind], subject);
      v.requireCompatible(detail::kTerrainSiftKinds[kind], model->params.siftWords, subject);
      const std::string name(features::colourSiftName(detail::kTerrainSiftKinds[kind]));
      for (const auto& [cls, values] : doc.at("word_models").at(name).items()) {
        const auto it = std::find(classes.begin(), classes.end(), cls);
        if (it == classes.end() || cls == "other") throw Error(subject, "word_models: unknown class '" + cls + "'");
        auto h = values.get<std::vector<float>>();
        if (static_cast<int>(h.size()) != v.words())
          throw Error(subject, "word_models." + name + "." + cls + " has " + std::to_string(h.size()) +
                                   " bins, the vocabulary " + std::to_string(v.words()) + " words");
        model->hsv.wordModels[kind][static_cast<std::size_t>(it - classes.begin())] = std::move(h);
      }
      model->vocabularies.push_back(std::move(v));
    }
    for (const nlohmann::json& c : doc.at("classifiers")) {
      detail::TerrainMachine m;
      m.className = c.at("class").get<std::string>();
      m.groups = c.at("groups").get<std::vector<std::string>>();
      m.columns = detail::groupColumns(model->groups, m.groups, model->hwogfDims);
      const nlohmann::json& gs = c.at("grid_search");
      m.grid.bestC = gs.at("C").get<double>();
      m.grid.bestGamma = gs.at("gamma").get<double>();
      m.grid.bestScore = gs.at("score").get<double>();
      m.classifier = ml::loadClassifierFromBytes(c.at("sidecar").dump(), c.at("model").get<std::string>(), subject);
      if (m.classifier->dims() != static_cast<int>(m.columns.size()))
        throw Error(subject, "classifier '" + m.className + "' has " + std::to_string(m.classifier->dims()) +
                                 " features, its groups give " + std::to_string(m.columns.size()));
      model->machines.push_back(std::move(m));
    }
    if (model->machines.empty()) throw Error(subject, "the model holds no classifier");
    if (model->params.learner != TerrainLearner::OneVsAll &&
        model->machines.front().classifier->classCount() != static_cast<int>(model->trained.size()))
      throw Error(subject, "classifier has " + std::to_string(model->machines.front().classifier->classCount()) +
                               " classes, trained_classes lists " + std::to_string(model->trained.size()));
    for (const nlohmann::json& s : doc.at("selection")) {
      ClassSelection sel{s.at("class").get<std::string>(), {}};
      for (const nlohmann::json& st : s.at("steps"))
        sel.steps.push_back({st.at("group").get<std::string>(), st.at("cv_balanced_accuracy").get<double>()});
      model->selection.push_back(std::move(sel));
    }
    model->regions = doc.at("training_regions").get<std::size_t>();
    return TerrainClassifier(std::move(model));
  } catch (const nlohmann::json::exception& e) {
    throw Error(subject, std::string("damaged terrain model: ") + e.what());
  } catch (const Error& e) {
    if (e.subject() == subject) throw;
    throw Error(subject, e.what());
  }
}

const TerrainParams& TerrainClassifier::params() const noexcept { return model_->params; }
bool TerrainClassifier::uses3d() const noexcept { return model_->with3d; }
std::vector<std::string> TerrainClassifier::trainedClasses() const { return model_->trained; }
std::vector<std::string> TerrainClassifier::featureNames() const {
  std::vector<std::string> out;
  for (const std::string& g : model_->groups)
    for (const std::string& n : detail::groupFeatureNames(g, model_->hwogfDims)) out.push_back(n);
  return out;
}
const std::vector<ClassSelection>& TerrainClassifier::selection() const noexcept { return model_->selection; }
std::size_t TerrainClassifier::trainingRegions() const noexcept { return model_->regions; }
TerrainClassifier::TerrainClassifier(std::unique_ptr<detail::TerrainModel> model) : model_(std::move(model)) {}
TerrainClassifier::TerrainClassifier(TerrainClassifier&&) noexcept = default;
TerrainClassifier& TerrainClassifier::operator=(TerrainClassifier&&) noexcept = default;
TerrainClassifier::~TerrainClassifier() = default;

}  // namespace sylva::terrain
