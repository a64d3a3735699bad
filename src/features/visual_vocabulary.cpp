// The visual vocabulary: seeded k-means over colour-SIFT descriptors, nearest-word assignment by a
// blocked matrix product, and the JSON model document. Contract:
// include/sylva/features/visual_words.hpp.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/features/visual_words.hpp"

namespace sylva::features {

namespace {

constexpr const char* kVocabularyDocumentKind = "sylva-visual-vocabulary";
constexpr int kVocabularyDocumentVersion = 1;
// Rows per assignment block: fixed, so each row's arithmetic is the same for any thread count.
constexpr int kAssignBlockRows = 256;
// Learned centres are stored as multiples of 1 / kCentreQuantum (see learn()).
constexpr double kCentreQuantum = 16.0;

void requireDescriptorMatrix(const cv::Mat& m, const std::string& subject) {
  if (m.type() != CV_32FC1 || m.cols != kColourSiftLength)
    throw Error(subject, "expected CV_32FC1 descriptors with " + std::to_string(kColourSiftLength) +
                             " columns, found " + std::to_string(m.channels()) + "-channel depth " +
                             std::to_string(m.depth()) + " with " + std::to_string(m.cols) + " columns");
  if (!cv::checkRange(m)) throw Error(subject, "descriptors hold NaN or infinite values");
}

// Restores the calling thread's cv::theRNG() when leaving scope (cv::kmeans draws from it).
class SeededOpenCvRng {
 public:
  explicit SeededOpenCvRng(int seed) : saved_(cv::theRNG()) { cv::theRNG() = cv::RNG(static_cast<std::uint64_t>(seed)); }
  ~SeededOpenCvRng() { cv::theRNG() = saved_; }
  SeededOpenCvRng(const SeededOpenCvRng&) = delete;
  SeededOpenCvRng& operator=(const SeededOpenCvRng&) = delete;

 private:
  cv::RNG saved_;
};

}  // namespace

const ParamTable<VocabularyParams>& VocabularyParams::table() {
  using P = VocabularyParams;
  static const ParamTable<P> t =
      ParamTable<P>()
          .integer("words", &P::words, Bounds::between(2, 100000), "vocabulary size k (visual words)")
          .integer("maxDescriptors", &P::maxDescriptors, Bounds::atLeast(2),
                   "k-means sample cap (rows; an evenly strided subset beyond it)")
          .integer("iterations", &P::iterations, Bounds::between(1, 10000), "k-means iteration cap")
          .real("epsilon", &P::epsilon, Bounds::atLeast(0), "k-means stops when no centre moves more than this")
          .integer("seed", &P::seed, Bounds::atLeast(0), "cv::RNG seed of the k-means++ initialisation")
          .rule("maxDescriptors", [](const P& p) { return p.maxDescriptors >= p.words; },
                "must be at least vocabulary.words");
  return t;
}

void VocabularyParams::validate() const { table().validate(*this, "vocabulary"); }

VisualVocabulary::VisualVocabulary(cv::Mat centres, ColourSiftKind kind, DenseSiftParams sift)
    : centres_(std::move(centres)), kind_(kind), sift_(sift) {
  squaredNorms_.resize(static_cast<std::size_t>(centres_.rows));
  for (int j = 0; j < centres_.rows; ++j) {
    const cv::Mat row = centres_.row(j);
    squaredNorms_[static_cast<std::size_t>(j)] = static_cast<float>(row.dot(row));
  }
}

VisualVocabulary VisualVocabulary::fromCentres(cv::Mat centres, ColourSiftKind kind, const DenseSiftParams& sift) {
  sift.validate();
  requireDescriptorMatrix(centres, "vocabulary.centres");
  if (centres.rows < 2) throw Error("vocabulary.centres", "a vocabulary needs at least 2 words");
  return VisualVocabulary(centres.clone(), kind, sift);
}

VisualVocabulary VisualVocabulary::learn(const cv::Mat& descriptors, ColourSiftKind kind,
                                         const DenseSiftParams& sift, const VocabularyParams& params) {
  params.validate();
  sift.validate();
  requireDescriptorMatrix(descriptors, "vocabulary descriptors");
  if (descriptors.rows < params.words)
    throw Error("vocabulary.words", std::to_string(params.words) + " words need at least as many descriptors, found " +
                                        std::to_string(descriptors.rows));
  cv::Mat sample;
  if (descriptors.rows <= params.maxDescriptors) {
    sample = descriptors.clone();
  } else {
    sample.create(params.maxDescriptors, kColourSiftLength, CV_32F);
    for (int i = 0; i < params.maxDescriptors; ++i) {
      const int source = static_cast<int>(static_cast<std::int64_t>(i) * descriptors.rows / params.maxDescriptors);
      descriptors.row(source).copyTo(sample.row(i));
    }
  }
  cv::Mat labels, centres;
  {
    const SeededOpenCvRng seeded(params.seed);
    cv::kmeans(sample, params.words, labels,
               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, params.iterations, params.epsilon), 1,
               cv::KMEANS_PP_CENTERS, centres);
  }
  // Multiples of 1/16: the shortest decimal form of every value has at most 4 decimals, so the
  // model document is ~3x smaller than with the floats' 17-digit forms; a centre moves by at most
  // 1/32 per value on a 0..255 scale.
  centres.convertTo(centres, CV_32F, kCentreQuantum);
  for (int j = 0; j < centres.rows; ++j) {
    float* row = centres.ptr<float>(j);
    for (int t = 0; t < centres.cols; ++t) row[t] = std::nearbyint(row[t]) / static_cast<float>(kCentreQuantum);
  }
  return VisualVocabulary(centres, kind, sift);
}

std::vector<int> VisualVocabulary::assign(const cv::Mat& descriptors) const {
  requireDescriptorMatrix(descriptors, "descriptors");
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const cv::Mat d = descriptors.isContinuous() ? descriptors : descriptors.clone();
  const Eigen::Map<const RowMajor> c(centres_.ptr<float>(), centres_.rows, centres_.cols);
  const Eigen::Map<const Eigen::VectorXf> norms(squaredNorms_.data(), static_cast<Eigen::Index>(squaredNorms_.size()));
  std::vector<int> word(static_cast<std::size_t>(d.rows), 0);
  const int blocks = (d.rows + kAssignBlockRows - 1) / kAssignBlockRows;
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    RowMajor scores;
    for (int b = range.start; b < range.end; ++b) {
      const int first = b * kAssignBlockRows, rows = std::min(kAssignBlockRows, d.rows - first);
      const Eigen::Map<const RowMajor> block(d.ptr<float>(first), rows, d.cols);
      // |d - c|² - |d|² = |c|² - 2 d·c: the row's argmin without its constant |d|².
      scores.noalias() = block * c.transpose();
      for (int i = 0; i < rows; ++i) {
        int best = 0;
        float bestScore = std::numeric_limits<float>::infinity();
        for (int j = 0; j < c.rows(); ++j) {
          const float s = norms[j] - 2.0f * scores(i, j);
          if (s < bestScore) bestScore = s, best = j;
        }
        word[static_cast<std::size_t>(first + i)] = best;
      }
    }
  });
  return word;
}

std::vector<int> VisualVocabulary::assignNaive(const cv::Mat& descriptors) const {
  requireDescriptorMatrix(descriptors, "descriptors");
  std::vector<int> word(static_cast<std::size_t>(descriptors.rows), 0);
  for (int i = 0; i < descriptors.rows; ++i) {
    const float* x = descriptors.ptr<float>(i);
    float bestDistance = std::numeric_limits<float>::infinity();
    for (int j = 0; j < centres_.rows; ++j) {
      const float* y = centres_.ptr<float>(j);
      float distance = 0.0f;
      for (int t = 0; t < kColourSiftLength; ++t) distance += (x[t] - y[t]) * (x[t] - y[t]);
      if (distance < bestDistance) bestDistance = distance, word[static_cast<std::size_t>(i)] = j;
    }
  }
  return word;
}

nlohmann::json VisualVocabulary::toJson() const {
  nlohmann::json rows = nlohmann::json::array();
  for (int j = 0; j < centres_.rows; ++j) {
    const float* row = centres_.ptr<float>(j);
    nlohmann::json values = nlohmann::json::array();
    for (int t = 0; t < centres_.cols; ++t) values.push_back(static_cast<double>(row[t]));
    rows.push_back(std::move(values));
  }
  return {{"kind", kVocabularyDocumentKind},
          {"version", kVocabularyDocumentVersion},
          {"descriptor", std::string(colourSiftName(kind_))},
          {"words", centres_.rows},
          {"dimensions", centres_.cols},
          {"sift", DenseSiftParams::table().toJson(sift_)},
          {"centres", std::move(rows)}};
}

VisualVocabulary VisualVocabulary::fromJson(const nlohmann::json& doc, const std::string& subject) {
  if (!doc.is_object()) throw Error(subject, "vocabulary is not a JSON object");
  const auto field = [&](const char* key) -> const nlohmann::json& {
    if (!doc.contains(key)) throw Error(subject, std::string("vocabulary has no \"") + key + "\"");
    return doc.at(key);
  };
  const nlohmann::json& kind = field("kind");
  if (!kind.is_string() || kind.get<std::string>() != kVocabularyDocumentKind)
    throw Error(subject, "not a visual vocabulary (kind " + kind.dump() + ", expected \"" + kVocabularyDocumentKind + "\")");
  const nlohmann::json& version = field("version");
  if (!version.is_number_integer() || version.get<int>() != kVocabularyDocumentVersion)
    throw Error(subject, "vocabulary version " + version.dump() + " is not supported (" +
                             std::to_string(kVocabularyDocumentVersion) + ")");
  const nlohmann::json& descriptor = field("descriptor");
  if (!descriptor.is_string()) throw Error(subject, "vocabulary \"descriptor\" is not a string");
  const ColourSiftKind siftKind = parseColourSiftKind(descriptor.get<std::string>(), subject);
  const nlohmann::json& words = field("words");
  const nlohmann::json& dimensions = field("dimensions");
  if (!words.is_number_integer() || words.get<long long>() < 2 || words.get<long long>() > 100000)
    throw Error(subject, "vocabulary \"words\" must be an integer in [2, 100000], found " + words.dump());
  if (!dimensions.is_number_integer() || dimensions.get<long long>() != kColourSiftLength)
    throw Error(subject, "vocabulary has " + dimensions.dump() + " dimensions, expected " + std::to_string(kColourSiftLength));
  DenseSiftParams sift;
  try {
    DenseSiftParams::table().readJson(sift, field("sift"), "sift");
    sift.validate();
  } catch (const Error& e) {
    throw Error(subject, "vocabulary " + std::string(e.what()));
  }
  const int k = words.get<int>();
  const nlohmann::json& rows = field("centres");
  if (!rows.is_array() || rows.size() != static_cast<std::size_t>(k))
    throw Error(subject, "vocabulary has " + std::to_string(k) + " words but " +
                             (rows.is_array() ? std::to_string(rows.size()) : std::string("no array of")) + " centres");
  cv::Mat centres(k, kColourSiftLength, CV_32F);
  for (int j = 0; j < k; ++j) {
    const nlohmann::json& row = rows[static_cast<std::size_t>(j)];
    if (!row.is_array() || row.size() != static_cast<std::size_t>(kColourSiftLength))
      throw Error(subject, "vocabulary centre " + std::to_string(j) + " does not hold " +
                               std::to_string(kColourSiftLength) + " numbers");
    float* out = centres.ptr<float>(j);
    for (int t = 0; t < kColourSiftLength; ++t) {
      const nlohmann::json& v = row[static_cast<std::size_t>(t)];
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        throw Error(subject, "vocabulary centre " + std::to_string(j) + " value " + std::to_string(t) + " is not a finite number");
      out[t] = static_cast<float>(v.get<double>());
    }
  }
  return VisualVocabulary(centres, siftKind, sift);
}

void VisualVocabulary::requireCompatible(ColourSiftKind expectedKind, int expectedWords, const std::string& subject) const {
  if (kind_ != expectedKind)
    throw Error(subject, "vocabulary is " + std::string(colourSiftName(kind_)) + ", model expects " +
                             std::string(colourSiftName(expectedKind)));
  if (words() != expectedWords)
    throw Error(subject, "vocabulary has " + std::to_string(words()) + " words, model expects " +
                             std::to_string(expectedWords));
}

}  // namespace sylva::features
