// features/texture — the Gabor bank of eq. 6.5 and the unstructured-texture features built on it
// (dissertation §6.3.2 eqs. 6.5–6.16, §5.4 "Texture Analysis", §9.4.2.2 HWoGF).
//
// Contract
// - Input: a single-channel grey image (any depth; converted to CV_32F without rescaling). The
//   thresholds below (t0, minMeanEnergy) assume grey values in [0, 1]; textureGray() builds such
//   an image from a MultispectralImage.
// - Kernel (eq. 6.5), sampled on the integer grid x, y in [-r, r], r = kernelSize / 2:
//     g(ω, φ, x, y) = exp(-(x² + y²) / λ²) · exp(i (2π ω (x cos φ + y sin φ) + ψ))
//   x to the right, y DOWN (image rows), so φ is measured from +x towards +y (clockwise on
//   screen). φ is the direction of the wave vector: stripes whose intensity varies along φ
//   (i.e. stripes running perpendicular to φ) give the largest response. φ_n = n·180°/N.
//   ω is in cycles per pixel. Scales ω_k = 2k·ω0, k = 1..S (eq. 6.5's "ω0 × 2 × k"); the
//   Geometric law ω_k = ω0·2^k is available but not the default.
// - Filtering is correlation (as cv::filter2D) with BORDER_REFLECT_101. Convolution would
//   conjugate the wave factor only, which leaves |G|² (eq. 6.7) unchanged; ψ is a constant phase
//   factor and does not change |G|² either — it only matters for responses().
// - Speed: each complex kernel is separable, g = hx(x)·hy(y)·e^{iψ}; orientations φ and 180°-φ
//   share hy and have conjugate hx, so a pair costs 2 row + 4 column real 1D passes. Work is split
//   into fixed 128x64 tiles (cv::parallel_for_); each output value is computed by exactly one
//   thread with the same arithmetic, so results are bit-identical for any thread count.
//   Region statistics are accumulated serially in double in raster order. Scratch memory (the
//   padded frame, ~0.5 MB of tile buffers) is per thread and kept for the thread's lifetime, so
//   per-frame calls do not pay page faults; use the `out`-parameter overloads to reuse outputs.
// - Regions: a sylva::Segmentation (labels CV_32S, -1 = no region). Pixels with label -1 get NaN
//   in per-pixel region-dependent maps and are not counted.
// Complexity: O(W·H·S·N·kernelSize) for the bank, O(W·H·N) for the region statistics.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <vector>

#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/core/segmentation.hpp"

namespace sylva::features {

enum class GaborScaleLaw { Linear, Geometric };

struct GaborBankParams {
  int kernelSize = 11;      // §6.3.2 (odd, >= 3)
  double lambda = 4.73;     // envelope exp(-(x²+y²)/λ²), pixels, §6.3.2
  double psiDegrees = 90.0; // phase offset ψ, §6.3.2
  // ω0 is not given by the text. 0.04 cycles/pixel puts the 5 linear scales at 0.08..0.40: the
  // lowest period (12.5 px) matches the 11-px kernel and the highest scale plus two standard
  // deviations of the envelope's spectrum (1/(2π·λ/√2) = 0.048) stays below Nyquist (0.5).
  double omega0 = 0.04;
  int scales = 5;           // M of eq. 6.8
  int orientations = 6;     // N of eq. 6.9 (ch. 6: 6; ch. 5: 18)
  GaborScaleLaw scaleLaw = GaborScaleLaw::Linear;
  // Subtract c·exp(-(x²+y²)/λ²) from each kernel, c chosen so the kernel sums to 0. Eq. 6.5 as
  // printed is not DC-free (a flat grey 0.5 gives E ≈ 22..24, varying by 7 % with orientation on
  // the pixel grid), which makes bright smooth surfaces look textured; §5.4 states that smooth
  // surfaces give "very low intensities", so the DC-free kernel is the default. false = eq. 6.5
  // literally.
  bool zeroMean = true;
  void validate() const;    // throws sylva::Error naming the field ("gabor.omega0", ...)
  static const ParamTable<GaborBankParams>& table();  // core/param_table.hpp

  double omega(int k) const;           // k = 1..scales, cycles per pixel
  double orientationRadians(int n) const;  // n = 0..orientations-1
};

// One complex kernel of eq. 6.5 (zero-mean corrected when params.zeroMean) sampled as kernelSize x kernelSize CV_32F planes (re, im);
// element (row y+r, col x+r) holds g(x, y). Used as the direct 2D reference.
struct GaborKernel {
  cv::Mat re, im;
  double omega = 0.0;
  double phi = 0.0;  // radians
};
// Scale-major order: index = (k-1)·N + n.
std::vector<GaborKernel> makeGaborKernels(const GaborBankParams& params);

// Per-pixel output of the bank.
struct GaborEnergy {
  // CV_32FC(N): E_φ = (1/M) Σ_ω |G_{ω,φ}|² (eqs. 6.7, 6.8); channel n = orientation n.
  cv::Mat energy;
  cv::Mat dominant;   // CV_8UC1: θ = argmax_φ E_φ (lowest index on ties), eq. 6.10
  cv::Mat intensity;  // CV_32FC1: (1/N) Σ_φ E_φ, the "unstructured texture intensity" view
  // Only when requested: CV_32FC(S), channel k-1 = Σ_φ |G_{ω_k,φ}|² (orientation-pooled energy
  // per scale, used by HWoGF).
  cv::Mat scaleEnergy;
};

// The same E, θ and intensity computed the slow direct way: cv::filter2D (correlation,
// BORDER_REFLECT_101) with the 2·S·N real kernels of makeGaborKernels. The reference of the
// tests and benchmarks ("opencv_filter2d_gabor_bank"); same thread rules as OpenCV.
GaborEnergy directGaborEnergy(const cv::Mat& gray, const GaborBankParams& params);

namespace detail {
struct GaborPlan;  // the separable factorisation (src/features/gabor_plan.hpp)
}  // namespace detail

// Builds its separable plan once (constructor); calls share it. Thread-safe for concurrent calls.
class GaborBank {
 public:
  explicit GaborBank(GaborBankParams params);
  const GaborBankParams& params() const noexcept { return params_; }

  GaborEnergy energy(const cv::Mat& gray, bool withScaleEnergy = false) const;
  // The same into `out`, reusing its matrices when size and type match (per-frame loops).
  void energy(const cv::Mat& gray, GaborEnergy& out, bool withScaleEnergy = false) const;
  // Complex responses (Re, Im) of every kernel, scale-major order as makeGaborKernels; the same
  // separable path, for inspection and for checking against direct 2D filtering.
  std::vector<std::pair<cv::Mat, cv::Mat>> responses(const cv::Mat& gray) const;

 private:
  GaborBankParams params_;
  std::shared_ptr<const detail::GaborPlan> plan_;
};

// Grey image in [0, 1] for the texture features: the mean of the normalised visible bands present
// (red, green, blue); NIR alone when no visible band is present. With `band` given, that band
// alone (normalised). Invalid pixels are kept (their values still feed the filters); callers mask
// regions instead. Throws sylva::Error when the requested band is absent.
cv::Mat textureGray(const MultispectralImage& image);
cv::Mat textureGray(const MultispectralImage& image, Band band);

// ---- ch. 6: turbulence distance and unstructured-texture confidence ----------------------------
struct UnstructuredTextureParams {
  GaborBankParams bank;
  // T0 of eq. 6.15, in units of E (grey in [0, 1], zero-mean kernels). Not given by the text; see
  // docs/methods.md: T_d >= 0.15 needs a turbulent texture of roughly ±5 % full-scale amplitude
  // near a bank frequency, ~100x the T_d of 2-DN sensor noise.
  double t0 = 0.15;
  void validate() const;  // throws sylva::Error("texture.t0" | "texture.bank.<field>", ...)
  static const ParamTable<UnstructuredTextureParams>& table();  // core/param_table.hpp
};

struct UnstructuredTexture {
  GaborEnergy gabor;
  cv::Mat turbulence;     // CV_32FC1: T_d (eq. 6.14), NaN where label is -1
  cv::Mat confidenceMap;  // CV_32FC1: T_R of the pixel's region (eq. 6.15), NaN where label -1
  std::vector<int> regionOrientation;  // ξ per region (argmax of the region mean, eq. 6.11)
  std::vector<float> regionMeanEnergy; // count x N, Ē_φ per region (eq. 6.11)
  std::vector<float> confidence;       // T_R per region; 0 for an empty region
};

class UnstructuredTextureEstimator {
 public:
  explicit UnstructuredTextureEstimator(UnstructuredTextureParams params);
  const UnstructuredTextureParams& params() const noexcept { return params_; }
  // regions.labels must have gray's size. Throws sylva::Error("regions", ...) otherwise.
  UnstructuredTexture compute(const cv::Mat& gray, const Segmentation& regions) const;
  // The same into `out`, reusing its matrices when sizes match (no page faults per frame).
  void compute(const cv::Mat& gray, const Segmentation& regions, UnstructuredTexture& out) const;
  // The region part only, from an energy computed earlier (same N).
  UnstructuredTexture fromEnergy(GaborEnergy gabor, const Segmentation& regions) const;

 private:
  void regionPart(UnstructuredTexture& out, const Segmentation& regions) const;
  UnstructuredTextureParams params_;
  GaborBank bank_;
};

// T_d of one pixel (eq. 6.14): e = the pixel's E (N values), theta = its own argmax, xi = the
// region's dominant orientation. Both vectors are the pixel's own E, circularly shifted by theta
// and by xi (eqs. 6.10, 6.12), so theta == xi gives exactly 0. Float arithmetic, as the maps.
double turbulenceDistance(const float* e, int n, int theta, int xi);

// Eq. 6.16, signed as printed: T_ij = T_R(region of i) - T_R(region of j). Use |T_ij| where a
// distance is needed.
inline double textureDissimilarity(const UnstructuredTexture& t, int regionI, int regionJ) {
  return static_cast<double>(t.confidence.at(static_cast<std::size_t>(regionI))) -
         static_cast<double>(t.confidence.at(static_cast<std::size_t>(regionJ)));
}

// ---- ch. 5 variant: percentage of unstructured pixels and the texture map uTexf ---------------
struct UnstructuredPercentageParams {
  GaborBankParams bank = [] {
    GaborBankParams p;
    p.orientations = 18;  // §5.4: "18 orientations instead of 36"
    return p;
  }();
  // "If the averages are small, remove the ROI": a region whose largest mean AGR is below this
  // (units of E, grey in [0, 1]) is smooth and gets percentage 0.
  double minMeanEnergy = 0.02;
  void validate() const;
};

struct UnstructuredPercentage {
  GaborEnergy gabor;               // the 18 average Gabor responses (AGRs)
  std::vector<float> percentage;   // per region: #(θ != α) / size, 0 for smooth/empty regions
  std::vector<unsigned char> smooth;  // per region: 1 when removed as smooth
  std::vector<int> regionOrientation; // α per region
  std::vector<float> regionTexture;   // per region: percentage · region mean of intensity
  cv::Mat unstructured;  // CV_8UC1: 255 where θ != α of the pixel's (non-smooth) region
  cv::Mat uTexf;         // CV_32FC1: intensity(x,y) · percentage(region), NaN where label -1
};

class UnstructuredPercentageEstimator {
 public:
  explicit UnstructuredPercentageEstimator(UnstructuredPercentageParams params);
  UnstructuredPercentage compute(const cv::Mat& gray, const Segmentation& regions) const;

 private:
  UnstructuredPercentageParams params_;
  GaborBank bank_;
};

// ---- HWoGF (§9.4.2.2): Haar wavelet of Gabor responses -------------------------------------
// Our definition (the text only names the feature): for each scale k, P_k = Σ_φ |G_{ω_k,φ}|²
// (orientation pooling, rotation invariant up to the 180°/N sampling). One undecimated level of
// the orthonormal 2D Haar transform of P_k on the 2x2 block whose top-left pixel is (x, y)
// (replicated at the last row/column) gives LL_k and the detail magnitude
// D_k = sqrt(LH² + HL² + HH²). Per region: mean LL_k and mean D_k over its pixels, divided by
// Z = Σ_k mean LL_k (a global contrast change cancels). Output: count x 2S floats,
// [LL_1, D_1, LL_2, D_2, ...]; a region with Z = 0 or no pixels gets zeros.
struct HwogfParams {
  GaborBankParams bank;
  void validate() const { bank.validate(); }
};
std::vector<float> hwogf(const cv::Mat& gray, const Segmentation& regions, const HwogfParams& params);
std::vector<float> hwogfFromScaleEnergy(const cv::Mat& scaleEnergy, const Segmentation& regions);

// ---- regions helpers ------------------------------------------------------------------------
// A regular grid of cell x cell blocks (the last row/column of blocks may be smaller), as a
// Segmentation with size/bbox filled and mean left zero. Region ids in raster order.
Segmentation blockSegmentation(cv::Size size, int cell);
// Throws sylva::Error("regions", ...) unless labels is CV_32SC1 of `size` with ids in
// [-1, count).
void checkRegions(const Segmentation& regions, cv::Size size);

// ---- analysis scale (recommended usage for frames larger than ~640 px) --------------------------
// The bank's passband (periods 2.5..12.5 px, envelope σ = λ/√2 = 3.3 px) and T0 were chosen for
// 640x480-class frames (the dissertation's MultiCam frames; our speed budgets). For larger frames
// reduce the grey with cv::pyrDown textureLevels(size) times and run the estimator on
// reduceRegions(superpixels, levels): region ids are kept, so confidence[r] is T_R of the
// full-size superpixel r (eq. 6.16 needs nothing else). docs/methods.md "Results on data" shows
// why: on CWFID (1296x966) vegetation superpixels beat soil ones in every image at one level, not
// at full size.
// textureLevels = max(0, round(log2(width / 640))): 0 for 640 px, 1 for CWFID's 1296 px.
int textureLevels(cv::Size size);
// Labels for a grid reduced `levels` times by cv::pyrDown (size ((w+1)/2, (h+1)/2) per level):
// reduced pixel (x, y) takes the label of full-size pixel (x·2^L, y·2^L), clamped to the last
// row/column. count and ids are kept; size and bbox are recomputed on the reduced grid (a region
// that owns no sampled pixel gets size 0, hence T_R 0 — skip such regions); mean is copied.
// levels = 0 returns a copy. Throws sylva::Error("regions.levels", ...) for levels outside 0..8.
Segmentation reduceRegions(const Segmentation& regions, int levels);

}  // namespace sylva::features
