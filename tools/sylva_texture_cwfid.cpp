// sylva_texture_cwfid — measures §6.3.2's real-data claim "vegetation regions have a higher
// unstructured-texture confidence T_R (eq. 6.15) than soil regions" on CWFID, for a grid of
// settings, with a per-image breakdown (docs/methods.md "features — Gabor texture", "Results on
// data").
//
//   build/bin/sylva_texture_cwfid ../shared/data/cwfid [--per-image] [--ids 005,011,...]
//
// CWFID images are false colour (BGR channel 1 = NIR, channels 0 and 2 = red; mask 0 =
// vegetation). A region is "vegetation" when >= 90 % of its full-size pixels are vegetation in the
// mask, "soil" when <= 10 % are; mixed regions (and, at 1/2 size, regions that own no sampled
// pixel) are skipped. Per image the
// unweighted mean T_R over the vegetation regions and over the soil regions is taken (images with
// fewer than 3 regions of either class are skipped for that setting); the summary is the mean of
// the per-image means over the counted images and the win rate = share of counted images with
// veg mean > soil mean.
//
// Settings (all combinations):
// - regions: blocks16 (16x16 grid), fh (segmentation::segmentImage on the false-colour image,
//   default ImageParams: sigma 0.5, k 300, minSize 100), fh_large (k 1000, minSize 400);
// - grey: nir, red, int (mean of the three channels);
// - scale: 1 (full 1296x966) or 1/2 (one cv::pyrDown of the grey, regions segmented at full size
//   and reduced with reduceRegions(regions, 1));
// - pixels counted by eq. 6.15: all, or interior (the 11x11 kernel support lies inside the region,
//   so edges between regions do not count; the region mean of eq. 6.11 still uses all pixels);
// - T0: 0.05, 0.15 (default), 0.5;
// - mean: per region (unweighted mean of T_R over the regions of a class, the claim's "mean T_R of
//   superpixels") or, suffix "area", pixel-weighted (turbulent pixels / pixels over all pure
//   regions of a class, so many small regions do not outweigh one large one).
// Extra diagnostics per (regions, grey, scale): mean texture intensity (mean_φ E_φ) of the
// vegetation and soil region pixels, and the share of region pixels within the kernel radius of a
// region border.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sylva/features/texture.hpp"
#include "sylva/segmentation/graph_segmentation.hpp"

namespace {

namespace fs = std::filesystem;
using sylva::Segmentation;
using namespace sylva::features;

const std::vector<std::string> kAllIds = {"002", "005", "006", "007", "008", "011", "012", "014",
                                          "016", "017", "018", "019", "020", "023", "024", "025",
                                          "027", "028", "031", "033", "034", "036", "037", "038",
                                          "040", "041", "042", "043", "045", "046", "049", "050",
                                          "051", "052", "053", "055", "056", "057", "058", "059"};
const std::vector<double> kT0 = {0.05, 0.15, 0.5};

struct ClassMeans {
  double veg = 0, soil = 0;
  int nVeg = 0, nSoil = 0;
  long vegPix = 0, soilPix = 0, vegTurb = 0, soilTurb = 0;  // for the area-weighted means
  bool counted() const { return nVeg >= 3 && nSoil >= 3; }
};

// 255 where the (2r+1)^2 window around the pixel holds one label only.
cv::Mat interiorMask(const cv::Mat& labels, int r) {
  cv::Mat f, lo, hi;
  labels.convertTo(f, CV_32F);
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1));
  cv::erode(f, lo, k);
  cv::dilate(f, hi, k);
  return lo == hi;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: sylva_texture_cwfid CWFID_DIR [--per-image] [--ids 005,011,...]\n"
                 "example: build/bin/sylva_texture_cwfid ../shared/data/cwfid --per-image\n");
    return 2;
  }
  try {
    const fs::path dir = argv[1];
    bool perImage = false;
    std::vector<std::string> ids = kAllIds;
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--per-image") {
        perImage = true;
      } else if (a == "--ids" && i + 1 < argc) {
        ids.clear();
        std::stringstream ss(argv[++i]);
        for (std::string id; std::getline(ss, id, ',');) ids.push_back(id);
      } else {
        std::fprintf(stderr, "unknown argument %s\n", a.c_str());
        return 2;
      }
    }
    const UnstructuredTextureParams tp;
    const int radius = tp.bank.kernelSize / 2;
    const GaborBank bank(tp.bank);
    const UnstructuredTextureEstimator est(tp);
    sylva::segmentation::ImageParams fhLarge;
    fhLarge.k = 1000;
    fhLarge.minSize = 400;
    const std::vector<std::string> regionNames = {"blocks16", "fh", "fh_large"};
    const std::vector<std::string> greyNames = {"nir", "red", "int"};

    // setting key -> per-image results (in `ids` order)
    std::map<std::string, std::vector<std::pair<std::string, ClassMeans>>> results;
    std::map<std::string, std::vector<double>> diag;  // key -> sums {Eveg, Esoil, border share}
    std::vector<std::string> order;
    for (const std::string& id : ids) {
      const cv::Mat bgr = cv::imread((dir / "images" / (id + "_image.png")).string());
      const cv::Mat mask0 =
          cv::imread((dir / "masks" / (id + "_mask.png")).string(), cv::IMREAD_GRAYSCALE);
      if (bgr.empty() || mask0.size() != bgr.size()) {
        std::fprintf(stderr, "cannot read image/mask %s\n", id.c_str());
        return 1;
      }
      const std::vector<Segmentation> full = {
          blockSegmentation(bgr.size(), 16),
          sylva::segmentation::segmentImage(bgr, sylva::segmentation::ImageParams{}),
          sylva::segmentation::segmentImage(bgr, fhLarge)};
      // Class per region from the full-size mask (region ids survive reduceRegions).
      std::vector<std::vector<int>> fullCls;
      for (const auto& seg : full) {
        std::vector<int> veg(static_cast<std::size_t>(seg.count), 0);
        for (int y = 0; y < mask0.rows; ++y)
          for (int x = 0; x < mask0.cols; ++x)
            if (mask0.at<unsigned char>(y, x) == 0) ++veg[static_cast<std::size_t>(seg.labels.at<int>(y, x))];
        std::vector<int> cls(static_cast<std::size_t>(seg.count), -1);  // 0 veg, 1 soil
        for (std::size_t r = 0; r < cls.size(); ++r) {
          const double f = static_cast<double>(veg[r]) / seg.size[r];
          cls[r] = f >= 0.9 ? 0 : f <= 0.1 ? 1 : -1;
        }
        fullCls.push_back(std::move(cls));
      }
      std::vector<cv::Mat> ch;
      cv::split(bgr, ch);
      std::vector<cv::Mat> greys(3);
      ch[1].convertTo(greys[0], CV_32F, 1.0 / 255);
      ch[2].convertTo(greys[1], CV_32F, 1.0 / 255);
      cv::Mat sum;
      cv::add(ch[0], ch[1], sum, cv::noArray(), CV_32F);
      cv::add(sum, ch[2], sum, cv::noArray(), CV_32F);
      greys[2] = sum / (3.0 * 255);
      for (int scale = 1; scale <= 2; ++scale) {
        std::vector<Segmentation> regs = full;
        if (scale == 2) {
          cv::Mat g;
          cv::pyrDown(greys[0], g);
          for (auto& r : regs) r = reduceRegions(r, 1);
        }
        std::vector<cv::Mat> interior;
        for (const auto& r : regs) interior.push_back(interiorMask(r.labels, radius));
        for (std::size_t gi = 0; gi < greys.size(); ++gi) {
          cv::Mat g = greys[gi];
          if (scale == 2) cv::pyrDown(greys[gi], g);
          const GaborEnergy energy = bank.energy(g);
          for (std::size_t ri = 0; ri < regs.size(); ++ri) {
            const Segmentation& seg = regs[ri];
            const UnstructuredTexture t = est.fromEnergy(energy, seg);
            const auto count = static_cast<std::size_t>(seg.count);
            std::vector<int> all(count, 0), inner(count, 0);
            std::vector<std::vector<int>> turb(2 * kT0.size(), std::vector<int>(count, 0));
            double eSum[2] = {0, 0};
            long eN[2] = {0, 0};
            for (int y = 0; y < g.rows; ++y) {
              const int* l = seg.labels.ptr<int>(y);
              const float* td = t.turbulence.ptr<float>(y);
              const unsigned char* in = interior[ri].ptr<unsigned char>(y);
              for (int x = 0; x < g.cols; ++x) {
                if (l[x] < 0) continue;
                const auto r = static_cast<std::size_t>(l[x]);
                ++all[r];
                if (in[x]) ++inner[r];
                for (std::size_t k = 0; k < kT0.size(); ++k)
                  if (td[x] >= kT0[k]) {
                    ++turb[2 * k][r];
                    if (in[x]) ++turb[2 * k + 1][r];
                  }
              }
            }
            // Per-class texture intensity and border share over pure regions.
            std::vector<int> cls = fullCls[ri];
            for (std::size_t r = 0; r < count; ++r)
              if (all[r] == 0) cls[r] = -1;  // owns no pixel at this scale
            long border[2] = {0, 0}, pix[2] = {0, 0};
            for (int y = 0; y < g.rows; ++y) {
              const int* l = seg.labels.ptr<int>(y);
              const float* it = energy.intensity.ptr<float>(y);
              const unsigned char* in = interior[ri].ptr<unsigned char>(y);
              for (int x = 0; x < g.cols; ++x) {
                if (l[x] < 0) continue;
                const int c = cls[static_cast<std::size_t>(l[x])];
                if (c < 0) continue;
                eSum[c] += it[x];
                ++eN[c];
                ++pix[c];
                if (!in[x]) ++border[c];
              }
            }
            const std::string base = regionNames[ri] + " " + greyNames[gi] + " s1/" +
                                     std::to_string(scale);
            auto& d = diag[base];
            if (d.empty()) d.assign(5, 0.0);
            d[0] += eN[0] ? eSum[0] / eN[0] : 0;
            d[1] += eN[1] ? eSum[1] / eN[1] : 0;
            d[2] += pix[0] ? static_cast<double>(border[0]) / pix[0] : 0;
            d[3] += pix[1] ? static_cast<double>(border[1]) / pix[1] : 0;
            d[4] += 1;
            for (std::size_t k = 0; k < kT0.size(); ++k)
              for (int interiorOnly = 0; interiorOnly <= 1; ++interiorOnly) {
                ClassMeans cm;
                for (std::size_t r = 0; r < count; ++r) {
                  if (cls[r] < 0) continue;
                  const int denom = interiorOnly ? inner[r] : all[r];
                  if (denom == 0) continue;  // no interior pixel: region not scored
                  const double tr =
                      static_cast<double>(turb[2 * k + static_cast<std::size_t>(interiorOnly)][r]) /
                      denom;
                  const int turbN = turb[2 * k + static_cast<std::size_t>(interiorOnly)][r];
                  if (cls[r] == 0) {
                    cm.veg += tr;
                    ++cm.nVeg;
                    cm.vegPix += denom;
                    cm.vegTurb += turbN;
                  } else {
                    cm.soil += tr;
                    ++cm.nSoil;
                    cm.soilPix += denom;
                    cm.soilTurb += turbN;
                  }
                }
                if (cm.nVeg) cm.veg /= cm.nVeg;
                if (cm.nSoil) cm.soil /= cm.nSoil;
                char t0[16];
                std::snprintf(t0, sizeof t0, "%.2f", kT0[k]);
                const std::string key =
                    base + (interiorOnly ? " interior" : " all") + " T0=" + t0;
                if (!results.count(key)) order.push_back(key);
                results[key].emplace_back(id, cm);
                // Area-weighted: share of turbulent pixels over all pure-region pixels of a class
                // (what a per-pixel reading of eq. 6.15 sees; small regions weigh less).
                ClassMeans area = cm;
                area.veg = cm.vegPix ? static_cast<double>(cm.vegTurb) / cm.vegPix : 0;
                area.soil = cm.soilPix ? static_cast<double>(cm.soilTurb) / cm.soilPix : 0;
                const std::string areaKey = key + " area";
                if (!results.count(areaKey)) order.push_back(areaKey);
                results[areaKey].emplace_back(id, area);
              }
          }
        }
      }
      std::fprintf(stderr, "image %s done\n", id.c_str());
    }
    std::printf("# regions grey scale pixels T0 | veg_mean soil_mean | win_rate images | "
                "min_margin max_margin\n");
    for (const std::string& key : order) {
      double v = 0, s = 0, lo = 1e9, hi = -1e9;
      int n = 0, wins = 0;
      for (const auto& [id, cm] : results[key]) {
        if (!cm.counted()) continue;
        ++n;
        v += cm.veg;
        s += cm.soil;
        wins += cm.veg > cm.soil;
        lo = std::min(lo, cm.veg - cm.soil);
        hi = std::max(hi, cm.veg - cm.soil);
      }
      if (n == 0) {
        std::printf("%-40s | no image counted\n", key.c_str());
        continue;
      }
      std::printf("%-40s | %.3f %.3f | %2d/%2d | %+.3f %+.3f\n", key.c_str(), v / n, s / n, wins,
                  n, lo, hi);
    }
    std::printf("\n# regions grey scale | mean texture intensity veg soil | border-pixel share "
                "veg soil (pure regions)\n");
    for (const auto& [key, d] : diag)
      std::printf("%-20s | %.4f %.4f | %.2f %.2f\n", key.c_str(), d[0] / d[4], d[1] / d[4],
                  d[2] / d[4], d[3] / d[4]);
    if (perImage) {
      std::printf("\n# per image: setting | id veg soil nVeg nSoil (* = not counted)\n");
      for (const std::string& key : order) {
        std::printf("%s |", key.c_str());
        for (const auto& [id, cm] : results[key])
          std::printf(" %s %.3f %.3f %d %d%s;", id.c_str(), cm.veg, cm.soil, cm.nVeg, cm.nSoil,
                      cm.counted() ? "" : "*");
        std::printf("\n");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva_texture_cwfid: %s\n", e.what());
    return 1;
  }
  return 0;
}
