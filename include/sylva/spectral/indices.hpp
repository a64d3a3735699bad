// Vegetation indices (dissertation ch. 3, §5.3, §6.2, §7.2) and RGB-only indices.
//
// Output: CV_32FC1 of the image size. NaN where the index is undefined (zero denominator, log of
// a non-positive value, a required band value that is NaN) and where image.validMask() is zero.
// Polarity: for every index except CIVE, higher = more vegetation-like (vegetationAbove()).
//
// Scales — the part users trip over:
// - Ratio indices (NDVI, IPVI, RVI, VARI, GLI, ExG, ExGR, CIVE on chromatic coordinates) do not
//   depend on the value scale.
// - Reflectance-difference indices (DVI, PVI, SAVI, MSAVI2) use normalised values
//   rho = value / image.sourceMax() in [0, 1].
// - MNDVI (eq. 3.11): (NIR - ln(Red + eps)) / (NIR + ln(Red + eps)), natural log, eps = 1, on raw
//   8-bit digital numbers, because the thresholds 0.961 / 0.956 of §6.4 were fitted on them.
//   Both bands are first mapped to [0, IndexParams::mndviFullScale] (default 255):
//   dn = value / sourceMax * mndviFullScale. A 16-bit file therefore gives the same MNDVI as its
//   8-bit version. Set mndviFullScale to another value only to reproduce other scalings.
// - VI_norm (§7.2.3): MNDVI where normalised red > T_expo (0.3), else NDVI.
//
// Equations (see docs/methods.md for sections and deviations):
//   NDVI  = (N - R) / (N + R)                         eq. 3.2
//   IPVI  = N / (N + R)                               eq. 5.5 (= (NDVI + 1) / 2)
//   RVI   = N / R                                     eq. 3.1
//   DVI   = rhoN - rhoR                               eq. 3.4
//   PVI   = sin(a) rhoN - cos(a) rhoR                 eq. 3.3, a = soil-line angle to the NIR axis
//   SAVI  = (rhoN - rhoR) / (rhoN + rhoR + L) (1 + L) eq. 3.5
//   MSAVI2= (2 rhoN + 1 - sqrt((2 rhoN + 1)^2 - 8 (rhoN - rhoR))) / 2   eq. 3.6 (Qi et al. 1994)
//   ExG   = 2g - r - b, ExR = 1.4r - g, ExGR = ExG - ExR, on chromatic coordinates r = R/(R+G+B)
//   CIVE  = 0.441 r - 0.811 g + 0.385 b + 18.78745 (Kataoka 2003, on 8-bit RGB; lower = plant)
//   VARI  = (G - R) / (G + R - B),  GLI = (2G - R - B) / (2G + R + B)
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string_view>
#include <vector>

#include "sylva/core/band.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/core/param_table.hpp"

namespace sylva::spectral {

enum class IndexKind { Ndvi, Ipvi, Rvi, Dvi, Pvi, Savi, Msavi2, Mndvi, ViNorm, ExG, ExGR, Cive, Vari, Gli };

struct IndexParams {
  double pviSoilAngleDeg = 45.0;  // a of eq. 3.3; 45 deg makes PVI = DVI / sqrt(2)
  double saviL = 0.5;             // L of eq. 3.5 (Huete 1988's intermediate-density value)
  double mndviEpsilon = 1.0;      // eps of eq. 3.11
  double mndviFullScale = 255.0;  // MNDVI works on digital numbers in [0, mndviFullScale]
  double viNormTexpo = 0.3;       // T_expo of §7.2.3, on normalised red
  void validate() const;          // throws sylva::Error("index.<field>", ...)
  static const ParamTable<IndexParams>& table();  // core/param_table.hpp
};

std::string_view indexName(IndexKind kind) noexcept;  // "ndvi", "mndvi", "vinorm", "exg", ...
std::optional<IndexKind> parseIndex(std::string_view name) noexcept;
std::vector<IndexKind> allIndices();
std::vector<Band> requiredBands(IndexKind kind);
bool vegetationAbove(IndexKind kind) noexcept;  // false only for CIVE

// Throws sylva::Error("<index>", "needs the nir band, which layout ... lacks") when a band is missing.
cv::Mat computeIndex(IndexKind kind, const MultispectralImage& image, const IndexParams& params = {});

// Raw-plane kernels (CV_32FC1 inputs of one size, any value scale unless stated; `valid` optional
// CV_8UC1). Hot loops over row pointers; they are what computeIndex calls.
void ndvi(const cv::Mat& nir, const cv::Mat& red, cv::Mat& out, const cv::Mat& valid = {});
// nirDn/redDn already in digital numbers of the intended scale.
void mndvi(const cv::Mat& nirDn, const cv::Mat& redDn, cv::Mat& out, double epsilon = 1.0,
           const cv::Mat& valid = {});
// 8-bit fast paths (the common camera case): same results as converting to float first.
void ndviU8(const cv::Mat& nir8, const cv::Mat& red8, cv::Mat& out);
void mndviU8(const cv::Mat& nir8, const cv::Mat& red8, cv::Mat& out, double epsilon = 1.0);

}  // namespace sylva::spectral
