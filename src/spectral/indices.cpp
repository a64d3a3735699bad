// computeIndex and the index catalogue of indices.hpp. Formulas live in index_kernels.hpp.
#include "sylva/spectral/indices.hpp"

#include <cctype>
#include <cmath>
#include <numbers>
#include <string>

#include "index_kernels.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"

namespace sylva::spectral {


namespace {

struct NamedIndex {
  IndexKind kind;
  std::string_view name;
};

constexpr NamedIndex kIndexNames[] = {
    {IndexKind::Ndvi, "ndvi"},   {IndexKind::Ipvi, "ipvi"},     {IndexKind::Rvi, "rvi"},
    {IndexKind::Dvi, "dvi"},     {IndexKind::Pvi, "pvi"},       {IndexKind::Savi, "savi"},
    {IndexKind::Msavi2, "msavi2"}, {IndexKind::Mndvi, "mndvi"}, {IndexKind::ViNorm, "vinorm"},
    {IndexKind::ExG, "exg"},     {IndexKind::ExGR, "exgr"},     {IndexKind::Cive, "cive"},
    {IndexKind::Vari, "vari"},   {IndexKind::Gli, "gli"},
};

// value / sourceMax * fullScale, evaluated as (value * fullScale) / sourceMax in double: a 16-bit
// value that is an exact multiple (v8 * 257) then maps back to exactly v8, so the MNDVI of a
// 16-bit file equals that of its 8-bit version bit for bit.
cv::Mat toDigitalNumbers(const cv::Mat& plane, double sourceMax, double fullScale) {
  if (sourceMax == fullScale) return plane;
  cv::Mat dn(plane.size(), CV_32FC1);
  for (int y = 0; y < plane.rows; ++y) {
    const float* in = plane.ptr<float>(y);
    float* o = dn.ptr<float>(y);
    for (int x = 0; x < plane.cols; ++x) o[x] = static_cast<float>(static_cast<double>(in[x]) * fullScale / sourceMax);
  }
  return dn;
}

std::string bandList(const MultispectralImage& image) {
  std::string s;
  for (Band b : image.bands()) {
    if (!s.empty()) s += ", ";
    s += bandName(b);
  }
  return s.empty() ? "no bands" : s;
}

// Chromatic coordinates c / (R + G + B); every RGB index is written on them, so none depends on the
// value scale. A black pixel (sum 0) has no chromaticity: NaN.
struct Chroma {
  float r, g, b;
  bool defined;
};
inline Chroma chroma(float R, float G, float B) {
  const float s = R + G + B;
  return {R / s, G / s, B / s, s != 0.f};
}

}  // namespace

const ParamTable<IndexParams>& IndexParams::table() {
  using P = IndexParams;
  // The text asks for mndviEpsilon >= 1 (§3.2); any eps > 0 keeps ln(Red + eps) defined on
  // non-negative input, so we allow it (docs/methods.md).
  static const ParamTable<P> t =
      ParamTable<P>()
          .real("pviSoilAngleDeg", &P::pviSoilAngleDeg, Bounds::between(0, 90), "soil line angle a of eq. 3.3 (degrees)")
          .real("saviL", &P::saviL, Bounds::atLeast(0), "L of eq. 3.5")
          .real("mndviEpsilon", &P::mndviEpsilon, Bounds::above(0), "eps of eq. 3.11 (digital numbers)")
          .real("mndviFullScale", &P::mndviFullScale, Bounds::above(0), "MNDVI works on digital numbers in [0, this]")
          .real("viNormTexpo", &P::viNormTexpo, Bounds::between(0, 1), "T_expo of §7.2.3 (normalised red)");
  return t;
}

void IndexParams::validate() const { table().validate(*this, "index"); }

std::string_view indexName(IndexKind kind) noexcept {
  for (const auto& e : kIndexNames)
    if (e.kind == kind) return e.name;
  return "unknown";
}

std::optional<IndexKind> parseIndex(std::string_view name) noexcept {
  std::string s;
  for (char c : name)
    if (c != '_' && c != '-') s += toLowerAscii(c);
  for (const auto& e : kIndexNames)
    if (e.name == s) return e.kind;
  return std::nullopt;
}

std::vector<IndexKind> allIndices() {
  std::vector<IndexKind> v;
  for (const auto& e : kIndexNames) v.push_back(e.kind);
  return v;
}

std::vector<Band> requiredBands(IndexKind kind) {
  switch (kind) {
    case IndexKind::ExG:
    case IndexKind::ExGR:
    case IndexKind::Cive:
    case IndexKind::Vari:
    case IndexKind::Gli:
      return {Band::Red, Band::Green, Band::Blue};
    default:
      return {Band::Red, Band::Nir};
  }
}

bool vegetationAbove(IndexKind kind) noexcept { return kind != IndexKind::Cive; }

cv::Mat computeIndex(IndexKind kind, const MultispectralImage& image, const IndexParams& params) {
  params.validate();
  const std::string name(indexName(kind));
  for (Band b : requiredBands(kind))
    if (!image.has(b))
      throw Error(name, "needs the " + std::string(bandName(b)) + " band, which the image lacks (it has " +
                            bandList(image) + ")");
  const cv::Mat& valid = image.validMask();
  const float maxV = static_cast<float>(image.sourceMax());
  cv::Mat out;

  if (requiredBands(kind).size() == 3) {
    const cv::Mat &R = image.band(Band::Red), &G = image.band(Band::Green), &B = image.band(Band::Blue);
    switch (kind) {
      case IndexKind::ExG:
        detail::map3(R, G, B, valid, out, [](float r, float g, float b) {
          const Chroma c = chroma(r, g, b);
          const float v = 2.f * c.g - c.r - c.b;
          return detail::orNaN(c.defined, v);
        });
        break;
      case IndexKind::ExGR:  // ExG - ExR, ExR = 1.4 r - g (Meyer & Neto 2008)
        detail::map3(R, G, B, valid, out, [](float r, float g, float b) {
          const Chroma c = chroma(r, g, b);
          const float v = (2.f * c.g - c.r - c.b) - (1.4f * c.r - c.g);
          return detail::orNaN(c.defined, v);
        });
        break;
      case IndexKind::Cive:
        detail::map3(R, G, B, valid, out, [](float r, float g, float b) {
          const Chroma c = chroma(r, g, b);
          const float v = 0.441f * c.r - 0.811f * c.g + 0.385f * c.b + 18.78745f;
          return detail::orNaN(c.defined, v);
        });
        break;
      case IndexKind::Vari:
        detail::map3(R, G, B, valid, out, [](float r, float g, float b) {
          const float d = g + r - b;
          const float q = (g - r) / d;
          return detail::orNaN(d != 0.f, q);
        });
        break;
      default:  // Gli
        detail::map3(R, G, B, valid, out, [](float r, float g, float b) {
          const float d = 2.f * g + r + b;
          const float q = (2.f * g - r - b) / d;
          return detail::orNaN(d != 0.f, q);
        });
        break;
    }
    return out;
  }

  const cv::Mat &N = image.band(Band::Nir), &R = image.band(Band::Red);
  switch (kind) {
    case IndexKind::Ndvi:
      ndvi(N, R, out, valid);
      break;
    case IndexKind::Ipvi:
      detail::map2(N, R, valid, out, [](float n, float r) {
        const float d = n + r;
        const float q = n / d;
        return detail::orNaN(d != 0.f, q);
      });
      break;
    case IndexKind::Rvi:
      detail::map2(N, R, valid, out, [](float n, float r) {
        const float q = n / r;
        return detail::orNaN(r != 0.f, q);
      });
      break;
    case IndexKind::Dvi:
      detail::map2(N, R, valid, out, [maxV](float n, float r) { return n / maxV - r / maxV; });
      break;
    case IndexKind::Pvi: {
      const double a = params.pviSoilAngleDeg * std::numbers::pi / 180.0;
      const float s = static_cast<float>(std::sin(a)), c = static_cast<float>(std::cos(a));
      detail::map2(N, R, valid, out, [maxV, s, c](float n, float r) { return s * (n / maxV) - c * (r / maxV); });
      break;
    }
    case IndexKind::Savi: {
      const float L = static_cast<float>(params.saviL);
      detail::map2(N, R, valid, out, [maxV, L](float n, float r) {
        const float rn = n / maxV, rr = r / maxV;
        const float d = rn + rr + L;
        const float q = (rn - rr) / d * (1.f + L);
        return detail::orNaN(d != 0.f, q);
      });
      break;
    }
    case IndexKind::Msavi2:
      // Qi et al. 1994's closed form; the dissertation's eq. 3.6 numerator "2(rho_NIR-Red + 1)" is
      // a typo for 2 rho_NIR + 1 (docs/methods.md). The radicand equals (2 rhoN - 1)^2 + 8 rhoR, so
      // it is non-negative for physical input; a negative one yields NaN from sqrt.
      detail::map2(N, R, valid, out, [maxV](float n, float r) {
        const float rn = n / maxV, rr = r / maxV;
        const float a = 2.f * rn + 1.f;
        return (a - std::sqrt(a * a - 8.f * (rn - rr))) / 2.f;
      });
      break;
    case IndexKind::Mndvi:
      mndvi(toDigitalNumbers(N, image.sourceMax(), params.mndviFullScale),
            toDigitalNumbers(R, image.sourceMax(), params.mndviFullScale), out, params.mndviEpsilon, valid);
      break;
    default: {  // ViNorm: MNDVI where normalised red > T_expo, else NDVI (§7.2.3, eq. 7.3)
      cv::Mat nd, md;
      ndvi(N, R, nd, valid);
      mndvi(toDigitalNumbers(N, image.sourceMax(), params.mndviFullScale),
            toDigitalNumbers(R, image.sourceMax(), params.mndviFullScale), md, params.mndviEpsilon, valid);
      const float t = static_cast<float>(params.viNormTexpo);
      out = nd;
      for (int y = 0; y < out.rows; ++y) {
        const float* r = R.ptr<float>(y);
        const float* m = md.ptr<float>(y);
        float* o = out.ptr<float>(y);
        for (int x = 0; x < out.cols; ++x) o[x] = (r[x] / maxV > t) ? m[x] : o[x];  // both computed: a plain blend
      }
      break;
    }
  }
  return out;
}

}  // namespace sylva::spectral
