#include "sylva/synth/relight.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "sylva/core/error.hpp"
#include "sylva/synth/spectral_library.hpp"

namespace sylva::synth {

namespace {

struct FieldRange {
  const char* name;
  double RelightParams::*member;
  double lo, hi;
  bool loOpen, hiOpen;
};

// The numeric fields and their ranges (one table drives validate()).
constexpr FieldRange kRanges[] = {
    {"fullWellElectrons", &RelightParams::fullWellElectrons, 1.0, 1e9, false, false},
    {"readNoiseElectrons", &RelightParams::readNoiseElectrons, 0.0, 1e6, false, false},
    {"whiteLevel", &RelightParams::whiteLevel, 0.0, 1.0, true, false},
    {"underGain", &RelightParams::underGain, 0.0, 1.0, true, true},
    {"overGain", &RelightParams::overGain, 1.0, 64.0, true, false},
    {"shadowDepth", &RelightParams::shadowDepth, 0.0, 1.0, true, false},
    {"shadowCoverage", &RelightParams::shadowCoverage, 0.0, 1.0, true, true},
    {"shadowSize", &RelightParams::shadowSize, 0.0, 4.0, true, false},
    {"penumbra", &RelightParams::penumbra, 0.0, 0.2, false, false},
    {"shadowVegetationLight", &RelightParams::shadowVegetationLight, 0.0, 1.0, false, false},
    {"sunBoost", &RelightParams::sunBoost, 0.0, 16.0, true, false},
    {"sunPatchCoverage", &RelightParams::sunPatchCoverage, 0.0, 1.0, true, true},
    {"sunPatchSize", &RelightParams::sunPatchSize, 0.0, 4.0, true, false},
    {"glintCoverage", &RelightParams::glintCoverage, 0.0, 0.5, false, false},
    {"glintSize", &RelightParams::glintSize, 1.0, 64.0, false, false},
    {"glintStrength", &RelightParams::glintStrength, 0.0, 16.0, false, false},
};

std::string rangeText(const FieldRange& r) {
  auto num = [](double v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  };
  return std::string(r.loOpen ? "(" : "[") + num(r.lo) + ", " + num(r.hi) + (r.hiOpen ? ")" : "]");
}

// A smooth random field in [0, 1]: uniform values on a grid of `cell` pixels, bicubic upsampling.
cv::Mat smoothField(std::mt19937_64& rng, cv::Size size, double cell) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int gw = std::max(2, static_cast<int>(std::ceil(size.width / cell)) + 1);
  const int gh = std::max(2, static_cast<int>(std::ceil(size.height / cell)) + 1);
  cv::Mat grid(gh, gw, CV_32F);
  for (int y = 0; y < gh; ++y)
    for (int x = 0; x < gw; ++x) grid.at<float>(y, x) = static_cast<float>(uniform(rng));
  cv::Mat out;
  cv::resize(grid, out, size, 0, 0, cv::INTER_CUBIC);
  cv::min(out, 1.0, out);
  cv::max(out, 0.0, out);
  return out;
}

// The value above which `coverage` of the field's pixels lie.
float coverageThreshold(const cv::Mat& field, double coverage) {
  std::vector<float> values(field.begin<float>(), field.end<float>());
  const auto k = static_cast<std::ptrdiff_t>(
      std::clamp((1.0 - coverage) * static_cast<double>(values.size()), 0.0,
                 static_cast<double>(values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[static_cast<std::size_t>(k)];
}

// Field above its coverage threshold as 1, else 0, with edges blurred over `sigmaPx` (the
// penumbra). Pixels farther than 3 sigma from the region stay exactly 0.
cv::Mat softRegion(const cv::Mat& field, double coverage, double sigmaPx) {
  const float t = coverageThreshold(field, coverage);
  cv::Mat binary;
  cv::compare(field, t, binary, cv::CMP_GT);
  cv::Mat soft;
  binary.convertTo(soft, CV_32F, 1.0 / 255.0);
  if (sigmaPx >= 0.3) {
    const int radius = static_cast<int>(std::ceil(3.0 * sigmaPx));
    cv::GaussianBlur(soft, soft, cv::Size(2 * radius + 1, 2 * radius + 1), sigmaPx, sigmaPx,
                     cv::BORDER_REFLECT);
    cv::min(soft, 1.0, soft);
    cv::max(soft, 0.0, soft);
  }
  return soft;
}

// Glint radiance (white-under-sun units): a ramp above the coverage threshold of a fine field,
// reaching `strength` a quarter of the way to the field's maximum.
cv::Mat glintField(std::mt19937_64& rng, cv::Size size, const RelightParams& p) {
  cv::Mat g(size, CV_32F, cv::Scalar(0));
  if (p.glintCoverage <= 0.0 || p.glintStrength <= 0.0) return g;
  const cv::Mat field = smoothField(rng, size, p.glintSize);
  const float t = coverageThreshold(field, p.glintCoverage);
  const double span = std::max(1e-3, 1.0 - static_cast<double>(t));
  for (int y = 0; y < size.height; ++y) {
    const float* f = field.ptr<float>(y);
    float* out = g.ptr<float>(y);
    for (int x = 0; x < size.width; ++x)
      if (f[x] > t)
        out[x] = static_cast<float>(p.glintStrength * std::min(1.0, (f[x] - t) / span * 4.0));
  }
  return g;
}

double srgbDecode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double srgbEncode(double l) { return l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055; }

struct BandGain {
  // gain = base + slope * map(x); additive glint radiance in linear source units = glintScale *
  // glint(x) * (1 + sunBoost * map(x)).
  double base = 1.0;
  double slope = 0.0;
  double glintScale = 0.0;
};

class Renderer : public cv::ParallelLoopBody {
 public:
  Renderer(const MultispectralImage& in, MultispectralImage& out, const std::array<BandGain, kBandCount>& gains,
           const cv::Mat& map, const cv::Mat& glints, const RelightParams& p, std::uint64_t key)
      : in_(in), out_(out), gains_(gains), map_(map), glints_(glints), p_(p), key_(key) {}

  void operator()(const cv::Range& rows) const override {
    const double full = in_.sourceMax();
    const bool integer = full == 255.0 || full == 65535.0;
    const double electronsPerUnit = p_.fullWellElectrons / full;
    const double read2 = p_.readNoiseElectrons * p_.readNoiseElectrons;
    const bool srgb = p_.transfer == TransferCurve::Srgb;
    for (Band band : in_.bands()) {
      const int b = static_cast<int>(band);
      const BandGain& g = gains_[b];
      const cv::Mat& src = in_.band(band);
      cv::Mat dst = out_.band(band);  // shares the plane the caller allocated
      for (int y = rows.start; y < rows.end; ++y) {
        const float* s = src.ptr<float>(y);
        float* d = dst.ptr<float>(y);
        const float* m = map_.empty() ? nullptr : map_.ptr<float>(y);
        const float* gl = glints_.empty() ? nullptr : glints_.ptr<float>(y);
        for (int x = 0; x < src.cols; ++x) {
          const double mapValue = m ? m[x] : 0.0;
          const double gain = g.base + g.slope * mapValue;
          const double glint = gl ? g.glintScale * gl[x] * (1.0 + p_.sunBoost * mapValue) : 0.0;
          if (gain == 1.0 && glint == 0.0) {
            d[x] = s[x];
            continue;
          }
          const std::uint64_t counter =
              (static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(src.cols) + static_cast<std::uint64_t>(x)) *
                  kBandCount +
              static_cast<std::uint64_t>(b);
          double v = s[x];
          if (integer) v += unitFromBits(splitmix64(key_ + 2 * counter)) - 0.5;  // dequantise
          v = std::clamp(v, 0.0, full);
          const double linear = srgb ? full * srgbDecode(v / full) : v;
          double mean = gain * linear + glint;
          const double electrons = linear * electronsPerUnit;
          double variance = glint * electronsPerUnit;  // shot noise of the glint's electrons
          if (gain < 1.0) variance += (gain - gain * gain) * electrons + (1.0 - gain * gain) * read2;
          if (variance > 0.0)
            mean += std::sqrt(variance) * normalFromBits(splitmix64(key_ + 2 * counter + 1)) / electronsPerUnit;
          mean = std::clamp(mean, 0.0, full);
          double value = srgb ? full * srgbEncode(mean / full) : mean;
          if (integer) value = std::nearbyint(value);
          d[x] = static_cast<float>(value);
        }
      }
    }
  }

 private:
  const MultispectralImage& in_;
  MultispectralImage& out_;
  const std::array<BandGain, kBandCount>& gains_;
  const cv::Mat& map_;
  const cv::Mat& glints_;
  const RelightParams& p_;
  std::uint64_t key_;
};

}  // namespace

std::string_view relightEffectName(RelightEffect e) noexcept {
  switch (e) {
    case RelightEffect::Good: return "good";
    case RelightEffect::Under: return "under";
    case RelightEffect::Over: return "over";
    case RelightEffect::Shadow: return "shadow";
    case RelightEffect::Shining: return "shining";
  }
  return "?";
}

std::optional<RelightEffect> parseRelightEffect(std::string_view name) noexcept {
  for (RelightEffect e : allRelightEffects())
    if (name == relightEffectName(e) || name == lightingName(relightLighting(e))) return e;
  return std::nullopt;
}

std::vector<RelightEffect> allRelightEffects() {
  return {RelightEffect::Good, RelightEffect::Under, RelightEffect::Over, RelightEffect::Shadow,
          RelightEffect::Shining};
}

Lighting relightLighting(RelightEffect e) noexcept {
  switch (e) {
    case RelightEffect::Good: return Lighting::Good;
    case RelightEffect::Under: return Lighting::UnderExposure;
    case RelightEffect::Over: return Lighting::OverExposure;
    case RelightEffect::Shadow: return Lighting::Shadow;
    case RelightEffect::Shining: return Lighting::Shining;
  }
  return Lighting::Good;
}

std::string_view transferCurveName(TransferCurve t) noexcept {
  return t == TransferCurve::Srgb ? "srgb" : "linear";
}

void RelightParams::validate() const {
  for (const FieldRange& r : kRanges) {
    const double v = this->*r.member;
    const bool below = r.loOpen ? !(v > r.lo) : !(v >= r.lo);
    const bool above = r.hiOpen ? !(v < r.hi) : !(v <= r.hi);
    if (!std::isfinite(v) || below || above)
      throw Error(std::string("relight.") + r.name, "must be in " + rangeText(r) + ", got " + std::to_string(v));
  }
}

double RelightParams::strength(RelightEffect e) const noexcept {
  switch (e) {
    case RelightEffect::Under: return underGain;
    case RelightEffect::Over: return overGain;
    case RelightEffect::Shadow: return shadowDepth;
    case RelightEffect::Shining: return sunBoost;
    case RelightEffect::Good: break;
  }
  return 0.0;
}

void RelightParams::setStrength(RelightEffect e, double value) noexcept {
  switch (e) {
    case RelightEffect::Under: underGain = value; break;
    case RelightEffect::Over: overGain = value; break;
    case RelightEffect::Shadow: shadowDepth = value; break;
    case RelightEffect::Shining: sunBoost = value; break;
    case RelightEffect::Good: break;
  }
}

std::string_view RelightParams::strengthField(RelightEffect e) noexcept {
  switch (e) {
    case RelightEffect::Under: return "underGain";
    case RelightEffect::Over: return "overGain";
    case RelightEffect::Shadow: return "shadowDepth";
    case RelightEffect::Shining: return "sunBoost";
    case RelightEffect::Good: break;
  }
  return {};
}

std::array<double, kBandCount> directShare() {
  const BandTable& table = bakedBandTable();
  std::array<double, kBandCount> share{};
  for (Band band : kAllBands) {
    const double sky = table.at(Material::Sky, Illuminant::Sky, band) / kSkyRadianceScale;
    share[static_cast<int>(band)] = 1.0 / (1.0 + sky);
  }
  return share;
}

std::array<double, kBandCount> shadowTransmission(const RelightParams& p) {
  const BandTable& table = bakedBandTable();
  std::array<double, kBandCount> gain{};
  for (Band band : kAllBands) {
    // White reflector under the sky illuminant, relative to the direct sun (the Sky "material" is
    // the sky's radiance, kSkyRadianceScale times that).
    const double sky = table.at(Material::Sky, Illuminant::Sky, band) / kSkyRadianceScale;
    const double veg = 0.5 * (table.at(Material::GreenGrass, Illuminant::Sun, band) +
                              table.at(Material::GreenLeaves, Illuminant::Sun, band));
    const double f = p.shadowVegetationLight;
    const double diffuse = (1.0 - f) * sky + f * veg * (1.0 + sky);
    gain[static_cast<int>(band)] = ((1.0 - p.shadowDepth) + diffuse) / (1.0 + sky);
  }
  return gain;
}

RelightResult relight(const MultispectralImage& image, RelightEffect effect, const RelightParams& params,
                      std::uint64_t seed) {
  if (image.empty() || image.bands().empty()) throw Error("relight", "image has no pixels or no bands");
  params.validate();
  RelightResult result;
  if (effect == RelightEffect::Good) {
    result.image = image.clone();
    return result;
  }
  const cv::Size size = image.size();
  std::mt19937_64 rng(splitmix64(seed ^ 0x52454c4947485431ull));  // shapes: one stream per call
  std::array<BandGain, kBandCount> gains{};
  switch (effect) {
    case RelightEffect::Under:
      for (BandGain& g : gains) g.base = params.underGain;
      break;
    case RelightEffect::Over:
      for (BandGain& g : gains) g.base = params.overGain;
      break;
    case RelightEffect::Shadow: {
      result.lightMap = softRegion(smoothField(rng, size, params.shadowSize * size.width), params.shadowCoverage,
                                   params.penumbra * size.width);
      const auto umbra = shadowTransmission(params);
      for (int b = 0; b < kBandCount; ++b) gains[b].slope = umbra[b] - 1.0;
      break;
    }
    case RelightEffect::Shining: {
      result.lightMap = softRegion(smoothField(rng, size, params.sunPatchSize * size.width),
                                   params.sunPatchCoverage, params.penumbra * size.width);
      result.glints = glintField(rng, size, params);
      const auto share = directShare();
      // Glints are spectrally flat: the same radiance in every white-balanced band.
      const double glintScale = params.whiteLevel * image.sourceMax();
      for (int b = 0; b < kBandCount; ++b) {
        gains[b].slope = params.sunBoost * share[b];
        gains[b].glintScale = glintScale;
      }
      break;
    }
    case RelightEffect::Good: break;
  }

  MultispectralImage out(size, image.sourceMax());
  for (Band band : image.bands()) out.setBand(band, cv::Mat(size, CV_32F));
  if (!image.validMask().empty()) out.setValidMask(image.validMask().clone());
  const std::uint64_t key = splitmix64(seed ^ 0x4e4f495345ull);  // per-pixel noise stream
  cv::parallel_for_(cv::Range(0, size.height),
                    Renderer(image, out, gains, result.lightMap, result.glints, params, key));
  result.image = std::move(out);
  return result;
}

}  // namespace sylva::synth
