// MultiCam region features of ch. 5 (§5.2-5.4): the input view of one MultiCam frame, the colour
// superpixels mapped onto the PMD grid, and per superpixel NDVI (IPVI, eq. 5.5), brightness,
// S_smooth, P_noise, the HSV histogram (for HI / HQ against the learned colour models) and uTexf.
//
// Contract
// - MultiCamView (multiCamView(frame)): the colour image (red, green, blue of camera "multicam"),
//   the PMD samples A1..A4 decoded again with calibration::decodePmd (eq. 2.7-2.10) when the
//   modulation frequency is known, else the decoded products the frame carries, the intrinsics and
//   mount from the frame's "multicam" calibration table (sim: multicam_calib.yaml: pmd.camera_matrix,
//   registration.block / offset_x / offset_y, mount.height_m / pitch_deg) and, when the camera has
//   class truth, the vegetation truth (SimClass grass, bush, tree canopy = 255) on the colour grid.
//   A flat-ground reference is attached by the caller (view.reference) — methods read no files.
// - NIR reflectance of the active 870 nm source per PMD pixel: rho = a * d^2 / whiteAmplitudeAt1m
//   (a = amplitude eq. 2.9, d = radial distance; the LED's inverse-square fall-off removed, so a
//   white Lambertian target facing the camera reads 1 at any distance; the incidence angle is not
//   corrected). Red = camera red / sourceMax. NDVI feature = IPVI = rho / (rho + red) (eq. 5.5) of
//   the region means (valid PMD pixels for rho, all colour pixels for red); NaN without a valid
//   PMD pixel.
// - Regions: Felzenszwalb-Huttenlocher on the RGB image reduced `segmentation.pyramidLevels` times
//   (§5.2 "down-sample the colour image beforehand using Pyramid technique"), labels at full size.
//   PMD pixel (i, j) belongs to the region of the centre colour pixel of its block.
// - Brightness: region mean of (R + G + B) / 3 / sourceMax.
// - 3D points: calibration::reconstructFlatGround (view.reference required) or
//   reconstructFromIntrinsics, of the valid PMD pixels (calibration::pmdValidity).
// - S_smooth: least-squares plane (PCA) through the region's valid 3D points; the MEAN absolute
//   point-to-plane distance (m) (the text's "total sum" grows with region size; the mean does not).
//   NaN with fewer than 4 points.
// - P_noise: (invalid PMD pixels + defects) / PMD pixels of the region; a defect is a valid point
//   whose plane distance exceeds 3x the mean distance of the region's other points (§5.2, the
//   3x-mean rule of eq. 2.15) and by more than defectMinM (1 cm: on a near-perfect plane the 3x rule
//   alone flags rounding noise). Regions with fewer than 4 valid points count only invalid pixels.
//   NaN when the region covers no PMD pixel centre.
// - uTexf: features::UnstructuredPercentageEstimator (18 orientations, §5.4) on the grey image
//   reduced textureLevels times, regions reduced alike; the region's value is
//   percentage x mean Gabor intensity (UnstructuredPercentage::regionTexture).
// - HSV: features::regionHsvHistograms (20:4:3) of the full-size colour image.
// Errors: sylva::Error(frame id or the PMD file, ...) for a frame without a multicam camera, PMD
// samples or calibration, PMD images whose size disagrees with the calibration, a flat-ground
// method without reference.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <string>
#include <vector>

#include "sylva/calibration/multicam_geometry.hpp"
#include "sylva/core/frame.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/core/segmentation.hpp"
#include "sylva/core/stage_timings.hpp"
#include "sylva/features/color.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace sylva::vegetation {

struct MultiCamView {
  std::string id;
  MultispectralImage colour;                    // red, green, blue
  std::array<cv::Mat, 4> samples;               // A1..A4, CV_32FC1
  cv::Mat amplitude, distance;                  // CV_32FC1, PMD size
  calibration::MultiCamIntrinsics intrinsics;
  calibration::MultiCamMount mount;             // heightM 0 = unknown
  calibration::FlatGroundReference reference;   // range empty = none
  cv::Mat vegetationTruth;                      // CV_8UC1 colour size, empty = none
  std::string pmdSource;                        // file of A1 (errors name it)
  std::string calibrationSource;                // multicam_calib.yaml (errors about the mount name it)
};
MultiCamView multiCamView(const Frame& frame);

enum class MultiCamGeometry { FlatGround, Intrinsics };

struct MultiCamFeatureParams {
  MultiCamGeometry geometry = MultiCamGeometry::FlatGround;  // §5.2's method by default
  segmentation::ImageParams segmentation = [] {
    segmentation::ImageParams p;
    p.sigma = 0.5;
    p.k = 200.0;        // 8-bit colour units x full-size pixels
    p.minSize = 100;    // full-size pixels: one PMD pixel
    p.pyramidLevels = 1;
    return p;
  }();
  calibration::PmdValidityParams validity;
  double whiteAmplitudeAt1m = 50000.0;  // amplitude of a white target at 1 m (simulator: c_d x LED x t)
  double kappa = 0.05;                  // HSV Value threshold
  double textureMinEnergy = 0.02;       // uTexf: smooth-region cut (§5.4 "if the averages are small")
  double defectMinM = 0.01;             // P_noise: a point this close to the plane is never a defect
  int textureLevels = 1;                // pyramid levels of the texture grey image
  static const ParamTable<MultiCamFeatureParams>& table();
  void validate(const std::string& prefix = "multicam.features") const;
};

struct MultiCamRegions {
  Segmentation seg;                       // colour size
  cv::Mat pmdRegion;                      // CV_32SC1 PMD size: region of the block centre
  calibration::PmdValidity validity;
  calibration::MultiCamPoints points;     // vehicle frame
  cv::Mat nirReflectance;                 // CV_32FC1 PMD size (all pixels)
  std::vector<float> ndvi, brightness, sSmooth, pNoise, uTexf;  // per region
  features::RegionHistograms hsv;
};

MultiCamRegions multiCamRegions(const MultiCamView& view, const MultiCamFeatureParams& params, bool withTexture,
                                StageTimings* timings = nullptr);

// Vegetation mask (255) of a pixel truth: its vegetation plane, else its classes named grass, bush
// or tree_canopy (the simulator's vegetation classes); empty when it has neither.
cv::Mat vegetationTruthOf(const PixelTruth& truth);

// Region labels from a colour-grid vegetation mask: 1 when more than half of the region's pixels
// are vegetation.
std::vector<int> majorityLabels(const Segmentation& seg, const cv::Mat& vegetation);

// Per-pixel NIR reflectance of the PMD resampled onto the colour grid (nearest: the PMD pixel
// covering each colour pixel; 0 outside the PMD grid).
cv::Mat nirOnColourGrid(const cv::Mat& nirReflectance, const calibration::MultiCamIntrinsics& intrinsics);
// rho = a d^2 / white (see contract); non-finite d gives 0.
cv::Mat nirReflectance(const cv::Mat& amplitude, const cv::Mat& distance, double whiteAmplitudeAt1m);

}  // namespace sylva::vegetation
