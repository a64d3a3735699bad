// The pictures and the moving-object check of docs/benchmarks.md "passability" from `sylva passable`
// output folders.
//
//   sylva_passable_docs OUT PICTURE.png [--gt GT_DIR --gt-first NUMBER --frames COUNT]
//
// PICTURE: one row of the run's first frame with the passable classes (passable.png) | the MAF
// over the frame | the mean flow magnitude (flow_magnitude.tiff, colour map, 0..99th percentile)
// | the superpixel resistance (black = 0 .. white = 1, blue = not vegetation), each at most 240 px
// wide. With --gt (CDnet ground truth gtNNNNNN.png, 255 = moving object): prints JSON with the
// moving-object pixels of the window (union over its frames) and the share of them the run
// classified as passable vegetation.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "sylva/io/atomic_write.hpp"

namespace fs = std::filesystem;

namespace {

cv::Mat readOrDie(const fs::path& p, int flags) {
  cv::Mat m = cv::imread(p.string(), flags);
  if (m.empty()) {
    std::fprintf(stderr, "sylva_passable_docs: error: %s: cannot read\n", p.string().c_str());
    std::exit(1);
  }
  return m;
}

cv::Mat colourMapped(const cv::Mat& f, double hi, int map) {
  cv::Mat u8, out;
  f.convertTo(u8, CV_8U, 255.0 / std::max(hi, 1e-9));
  cv::applyColorMap(u8, out, map);
  return out;
}

double percentile99(const cv::Mat& f) {
  std::vector<float> v;
  for (int y = 0; y < f.rows; ++y)
    for (int x = 0; x < f.cols; ++x)
      if (std::isfinite(f.at<float>(y, x))) v.push_back(f.at<float>(y, x));
  if (v.empty()) return 1.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() * 99 / 100), v.end());
  return v[v.size() * 99 / 100];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: sylva_passable_docs OUT PICTURE.png [--gt GT_DIR --gt-first N --frames COUNT]\n");
    return 64;
  }
  const fs::path out = argv[1];
  std::string gt;
  int gtFirst = 0, frames = 0;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--gt") gt = argv[i + 1];
    else if (a == "--gt-first") gtFirst = std::stoi(argv[i + 1]);
    else if (a == "--frames") frames = std::stoi(argv[i + 1]);
  }
  const cv::Mat passable = readOrDie(out / "passable.png", cv::IMREAD_COLOR);
  const cv::Mat maf = readOrDie(out / "maf.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat flow = readOrDie(out / "flow_magnitude.tiff", cv::IMREAD_UNCHANGED);
  const cv::Mat resistance = readOrDie(out / "superpixel_resistance.tiff", cv::IMREAD_UNCHANGED);
  const cv::Mat classes = readOrDie(out / "classes.png", cv::IMREAD_GRAYSCALE);

  cv::Mat grey, mafPicture;
  cv::cvtColor(passable, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey * 0.5, mafPicture, cv::COLOR_GRAY2BGR);
  mafPicture.setTo(cv::Scalar(255, 255, 255), maf);
  const cv::Mat flowPicture = colourMapped(flow, percentile99(flow), cv::COLORMAP_INFERNO);
  cv::Mat r = resistance.clone();
  cv::Mat undefined = r != r;  // NaN: not vegetation
  r.setTo(0, undefined);
  cv::Mat resistancePicture;
  cv::cvtColor(r, resistancePicture, cv::COLOR_GRAY2BGR);
  resistancePicture.convertTo(resistancePicture, CV_8UC3, 255.0);
  resistancePicture.setTo(cv::Scalar(120, 40, 0), undefined);

  const double scale = std::min(1.0, 240.0 / passable.cols);
  std::vector<cv::Mat> tiles;
  for (const cv::Mat* m : std::vector<const cv::Mat*>{&passable, &mafPicture, &flowPicture, &resistancePicture}) {
    cv::Mat t;
    cv::resize(*m, t, cv::Size(), scale, scale, cv::INTER_AREA);
    tiles.push_back(t);
  }
  cv::Mat row;
  cv::hconcat(tiles, row);
  sylva::io::writeImageAtomic(argv[2], row);

  if (!gt.empty()) {
    cv::Mat moving;
    for (int k = 0; k < frames; ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "gt%06d.png", gtFirst + k);
      const cv::Mat g = readOrDie(fs::path(gt) / name, cv::IMREAD_GRAYSCALE);
      moving = moving.empty() ? cv::Mat(g == 255) : cv::Mat(moving | (g == 255));
    }
    const int total = cv::countNonZero(moving);
    const int passableMoving = cv::countNonZero(moving & (classes == 1));
    const int vegetationMoving = cv::countNonZero(moving & (classes != 0));
    std::printf("{\"moving_object_pixels\": %d, \"passable\": %d, \"passable_share\": %.5f, \"vegetation_share\": %.5f}\n",
                total, passableMoving, total ? static_cast<double>(passableMoving) / total : 0.0,
                total ? static_cast<double>(vegetationMoving) / total : 0.0);
  }
  return 0;
}
