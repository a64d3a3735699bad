// features/visual_words — RGB-SIFT and opponent-SIFT descriptors and their bags of visual words
// per region (dissertation §9.4.2.2, eq. 9.14; descriptors after van de Sande et al. 2010).
//
// Contract
// - Input image: a MultispectralImage with red, green and blue (sylva::Error names the missing
//   band otherwise). Values are read as normalised() (value / sourceMax, so [0, 1]); each channel
//   of the descriptor's colour space is mapped affinely to 8 bits, because cv::SIFT (OpenCV 4.6
//   main module; Debian has no xfeatures2d) accepts only CV_8U:
//     RGB-SIFT       channels R, G, B                      → 255·c
//     opponent-SIFT  channels of eq. 9.14 (opponentSift()), O = (O1, O2, O3):
//                    O1 = (R - G)/√2        → 127.5 + 127.5·(R - G)
//                    O2 = (R + G - 2B)/√6   → 127.5 + 63.75·(R + G - 2B)
//                    O3 = (R + G + B)/√3    → 85·(R + G + B)
//   (each map sends the channel's full range onto [0, 255] and rounds). A NaN pixel gives 0 in
//   every channel computed from it. validMask() is not consulted: invalid pixels belong to no
//   region (label -1) in the caller's segmentation, and keypoints there count for no region.
//   SIFT is a function of the channel's gradients, normalised per descriptor, so an affine map of a
//   channel changes its 128 values only through rounding; the maps above therefore are no choice.
// - Invariance (van de Sande et al. 2010, Table 1), exact up to 8-bit rounding and saturation:
//     RGB-SIFT: each channel's 128 values are invariant to a gain and an offset of that channel,
//       hence to light intensity and light colour changes (a diagonal gain, per-channel offsets).
//     opponent-SIFT: a global gain a·(R, G, B) scales O1, O2, O3 by a → invariant (intensity
//       change); an equal offset on R, G, B leaves O1, O2 unchanged and shifts O3 → invariant.
//       A per-channel gain (light colour change) changes O1's and O2's structure → NOT invariant.
// - Keypoints: a dense grid, the same for both kinds, deterministic, upright (angle 0: terrain
//   images are gravity-aligned, and an orientation per keypoint would discard the "vertical trunk,
//   horizontal road edge" cue). Why dense and not detected: the regions to describe (sky, road,
//   wall) are mostly homogeneous, where the DoG detector fires rarely or never, so detected
//   keypoints would leave most such regions without words; a dense grid gives every region of
//   about step² pixels or more at least one descriptor, and a flat patch's descriptor (all zeros)
//   is itself a word. Grid: x = step/2 + i·step (columns), y = step/2 + j·step (rows), for every
//   x < width and y < height; points are (x, y) pixel coordinates, row-major order.
//   regionColourSift() adds, for every non-empty region that the grid misses, one keypoint at that
//   region's pixel closest to the region's centroid (ties: first in raster order), so every
//   non-empty region has a word.
// - Descriptor support: cv::SIFT's descriptor covers 4 × 4 cells of 3σ each around a keypoint of
//   size 2σ; DenseSiftParams::patchSize is that whole side (12σ pixels), keypoint size = patchSize/6.
//   Points near the border keep their descriptor (samples outside the image are skipped, as in SIFT).
// - Descriptors: CV_32FC1, one row per keypoint, 3 × 128 = 384 columns = [channel 0 | channel 1 |
//   channel 2] in the orders above, each block as cv::SIFT returns it (L2-normalised, clipped at
//   0.2, renormalised, scaled to [0, 255]; a flat patch gives 128 zeros).
// - VisualVocabulary: k centres (words) learned by cv::kmeans (k-means++ init, cv::RNG seeded with
//   params.seed, one attempt) on at most params.maxDescriptors rows (an evenly strided subset when
//   there are more, deterministic); the learned centres are rounded to multiples of 1/16 (SIFT
//   values span 0..255, so ≤ 1/32 per value; it keeps the document's decimals short). Learning
//   needs rows ≥ k (else sylva::Error("vocabulary.words", ...)). The caller's cv::theRNG() state is
//   restored afterwards.
//   assign(): index of the nearest centre in squared Euclidean distance, computed as
//   |c|² - 2·d·c (|d|² is constant per row) with a float matrix product over fixed blocks of 256
//   rows; exact ties go to the lower index. Exact nearest up to float
//   rounding of the product (the naive per-pair distance, assignNaive(), is the reference).
// - Model document (nlohmann::json), stored with the classifier that uses the vocabulary:
//     {"kind": "sylva-visual-vocabulary", "version": 1, "descriptor": "rgb-sift"|"opponent-sift",
//      "words": k, "dimensions": 384, "sift": {"step": .., "patchSize": ..},
//      "centres": [[384 floats], ... k rows]}
//   Floats are written as JSON numbers with enough digits that fromJson(toJson(v)) is bit-exact.
//   fromJson throws sylva::Error(subject, problem) for a wrong kind, an unsupported version, a
//   missing or mistyped field, centres that are not k × 384 finite numbers, and — through
//   requireCompatible() — a vocabulary that is not the one a model expects, with a message naming
//   both: "vocabulary has 200 words, model expects 100", "vocabulary is opponent-sift, model
//   expects rgb-sift".
// - Region histograms: region r's histogram counts the words of the keypoints whose pixel
//   (rounded point) has label r, divided by their number (L1 = 1). A region with no keypoint (only
//   possible when it has no pixel at all, see above) gives all zeros and keypoints[r] = 0: check
//   keypoints[r] (or hasWords(r)), never the sum, to tell "no evidence" from a histogram.
//   Keypoints on label -1 count for no region.
// - Thread safety and determinism: every function is const / free of globals except the seeded RNG
//   above; work is split with cv::parallel_for_ into fixed blocks (per keypoint, per 256 rows), and
//   results are bit-identical for any thread count (cv::setNumThreads).
// Complexity: descriptors O(W·H) per channel (SIFT's Gaussian smoothing) + O(keypoints ·
// patchSize²); assignment O(keypoints · k · 384); learning O(iterations · rows · k · 384).
#pragma once

#include <opencv2/core.hpp>

#include <nlohmann/json_fwd.hpp>

#include <string>
#include <string_view>
#include <vector>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/core/segmentation.hpp"
#include "sylva/features/color.hpp"

namespace sylva::features {

enum class ColourSiftKind { Rgb, Opponent };

// "rgb-sift" / "opponent-sift", the names used in documents and messages.
std::string_view colourSiftName(ColourSiftKind kind) noexcept;
// Parses those names (case-insensitive); throws sylva::Error(subject, "unknown descriptor ...").
ColourSiftKind parseColourSiftKind(std::string_view name, const std::string& subject);

inline constexpr int kSiftLength = 128;                     // one channel's SIFT descriptor
inline constexpr int kColourSiftLength = 3 * kSiftLength;   // RGB-SIFT and opponent-SIFT

struct DenseSiftParams {
  // Step 8 and a 16-px patch (4-px cells, σ = 1.33: the usual dense-SIFT bin size), measured
  // on CamVid (docs/methods.md "visual words (ch. 9)"): with k = 200 it gives the best mean
  // separation of the sweep for both kinds (0.784 / 0.764, the latter tied with 24 px) at the lowest descriptor cost but one;
  // larger patches (24–48 px) cost 1.5–3× the time and helped only RGB-SIFT at k = 100 (up to
  // +0.03 mean at 36 px, step 12); step 12 with a 24-px patch is cheaper and the worst setting.
  int step = 8;             // grid step (pixels)
  double patchSize = 16.0;  // side of the descriptor's 4 × 4-cell support (pixels); σ = patchSize/12
  void validate() const;    // throws sylva::Error naming the field ("sift.step", ...)
  static const ParamTable<DenseSiftParams>& table();
};

// The dense grid of the contract for an image of the given size (row-major).
std::vector<cv::Point2f> denseSiftGrid(cv::Size size, const DenseSiftParams& params);

// The three 8-bit channels the descriptor is computed on (see the contract's maps).
std::vector<cv::Mat> colourSiftChannels(const MultispectralImage& image, ColourSiftKind kind);

struct ColourSiftDescriptors {
  ColourSiftKind kind = ColourSiftKind::Rgb;
  std::vector<cv::Point2f> points;  // keypoint centres, (x = column, y = row)
  cv::Mat descriptors;              // CV_32FC1, points.size() × kColourSiftLength
};

// Descriptors at the given points (any order; kept) with the support of params.patchSize. Every
// point must lie in [0, cols - 1] × [0, rows - 1] (sylva::Error("keypoints", ...) names the first
// that does not; NaN included).
ColourSiftDescriptors colourSift(const MultispectralImage& image, ColourSiftKind kind,
                                 const std::vector<cv::Point2f>& points, const DenseSiftParams& params);
// Descriptors at denseSiftGrid(image.size(), params).
ColourSiftDescriptors colourSift(const MultispectralImage& image, ColourSiftKind kind,
                                 const DenseSiftParams& params);

struct RegionDescriptors {
  ColourSiftDescriptors sift;
  std::vector<int> region;  // per row of sift.descriptors: the label at the point (-1 = none)
  int regionCount = 0;      // regions.count of the segmentation they were computed for
};
// Grid + one keypoint per missed non-empty region (contract), each row tagged with its region.
// regions.labels must have the image's size (sylva::Error otherwise).
RegionDescriptors regionColourSift(const MultispectralImage& image, const Segmentation& regions,
                                   ColourSiftKind kind, const DenseSiftParams& params);

// ---- the vocabulary ---------------------------------------------------------------------------
struct VocabularyParams {
  // k. 200: on CamVid (docs/methods.md "visual words (ch. 9)") k = 200 separated the class
  // pairs best on average (mean balanced accuracy over four pairs 0.78 / 0.76 for RGB- /
  // opponent-SIFT against 0.75 at k = 100 and 0.74–0.75 at k = 50) at twice the assignment cost
  // (~10 ms of one core per 640 × 480 frame and kind at k = 100). Regions of a few hundred
  // pixels hold few descriptors, so much larger vocabularies make their histograms sparse.
  int words = 200;
  int maxDescriptors = 20000;  // k-means sample cap (rows; evenly strided subset beyond it)
  int iterations = 20;         // k-means iteration cap
  double epsilon = 1e-3;       // k-means stops when no centre moves more than this (descriptor units)
  int seed = 20100101;         // cv::RNG seed of the k-means++ initialisation
  void validate() const;       // throws sylva::Error naming the field ("vocabulary.words", ...)
  static const ParamTable<VocabularyParams>& table();
};

class VisualVocabulary {
 public:
  // Learns k = params.words centres from descriptors (CV_32FC1, kColourSiftLength columns) that
  // were computed with `sift` (stored, so that regionWordHistograms describes new images the
  // same way). Throws sylva::Error on too few rows, a wrong width or non-finite values.
  static VisualVocabulary learn(const cv::Mat& descriptors, ColourSiftKind kind,
                                const DenseSiftParams& sift, const VocabularyParams& params);
  // A vocabulary from given centres (k × kColourSiftLength CV_32FC1, finite).
  static VisualVocabulary fromCentres(cv::Mat centres, ColourSiftKind kind, const DenseSiftParams& sift);

  ColourSiftKind kind() const noexcept { return kind_; }
  int words() const noexcept { return centres_.rows; }
  const DenseSiftParams& siftParams() const noexcept { return sift_; }
  const cv::Mat& centres() const noexcept { return centres_; }  // words() × kColourSiftLength

  // Nearest word of every row (see contract). descriptors: CV_32FC1 with kColourSiftLength columns.
  std::vector<int> assign(const cv::Mat& descriptors) const;
  // The reference: per-pair squared distance, row by row (for tests and the benchmark).
  std::vector<int> assignNaive(const cv::Mat& descriptors) const;

  nlohmann::json toJson() const;
  static VisualVocabulary fromJson(const nlohmann::json& document, const std::string& subject);
  // Throws sylva::Error(subject, "vocabulary has A words, model expects B") or
  // "vocabulary is opponent-sift, model expects rgb-sift" when this is not the expected one.
  void requireCompatible(ColourSiftKind expectedKind, int expectedWords, const std::string& subject) const;

 private:
  VisualVocabulary(cv::Mat centres, ColourSiftKind kind, DenseSiftParams sift);
  cv::Mat centres_;                // CV_32FC1
  std::vector<float> squaredNorms_;  // |c|² per centre
  ColourSiftKind kind_ = ColourSiftKind::Rgb;
  DenseSiftParams sift_;
};

// ---- bags of words per region -----------------------------------------------------------------
struct RegionWordHistograms {
  RegionHistograms histograms;  // bins = words, count = regions; rows L1-normalised or all zero
  std::vector<int> keypoints;   // per region: descriptors that fell in it (0 = no evidence)
  bool hasWords(int region) const { return keypoints[static_cast<std::size_t>(region)] > 0; }
};

// One histogram of vocabulary.words() words per region of `regions` (contract), descriptors of
// vocabulary.kind() computed with vocabulary.siftParams().
RegionWordHistograms regionWordHistograms(const MultispectralImage& image, const Segmentation& regions,
                                          const VisualVocabulary& vocabulary);
// The same from descriptors already computed (e.g. those the vocabulary was learned on); their
// kind must be the vocabulary's (sylva::Error otherwise).
RegionWordHistograms regionWordHistograms(const RegionDescriptors& descriptors,
                                          const VisualVocabulary& vocabulary);

}  // namespace sylva::features
