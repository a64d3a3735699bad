// Example 1: detect vegetation in one image.
//
//   example_detect_vegetation IMAGE LAYOUT OUT_MASK.png [METHOD]
//
// IMAGE is read with a band layout (io/band_layout.hpp: "cwfid" for the red + NIR false-colour
// CWFID files, "rgb" for a colour photo, ...); METHOD is a detector spec (vegetation/detector.hpp,
// default "index:ndvi@0.3" for images with NIR, "index:exgr" for RGB-only images; the spreading
// detector of §6.4 with the parameters learned on CWFID is
// "spreading@params=data/params/spreading_cwfid.json"). The mask (255 =
// vegetation) is written atomically; the vegetation share is printed.
#include <cstdio>
#include <exception>
#include <string>

#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/vegetation/detector.hpp"

int main(int argc, char** argv) {
  if (argc < 4 || argc > 5) {
    std::fprintf(stderr, "usage: %s IMAGE LAYOUT OUT_MASK.png [METHOD]\n", argv[0]);
    return 2;
  }
  try {
    // Band roles, never channel numbers: the layout says where red, green, blue and NIR are.
    const sylva::MultispectralImage image = sylva::io::readImage(argv[2], {argv[1]});
    const std::string method = argc == 5 ? argv[4] : image.has(sylva::Band::Nir) ? "index:ndvi@0.3" : "index:exgr";
    const auto detector = sylva::vegetation::makeDetector(method);
    const sylva::vegetation::VegetationDetection result = detector->detect(image);
    sylva::io::writeImageAtomic(argv[3], result.mask);
    std::printf("%s: %s found vegetation in %.1f %% of %dx%d pixels (%.1f ms)\n", argv[1], detector->name().c_str(),
                100.0 * cv::countNonZero(result.mask) / static_cast<double>(result.mask.total()), image.cols(),
                image.rows(), result.milliseconds);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sylva: error: %s\n", e.what());
    return 1;
  }
}
