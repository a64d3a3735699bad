#include "segment_support.hpp"

#include "cli_util.hpp"

#include <set>
#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/core/multispectral_image.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::cli {

std::string knownLayoutList() {
  std::string s;
  for (const std::string& n : io::layoutNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void addSegmentParamOptions(CLI::App& cmd, segmentation::ImageParams& params) {
  const std::string group = "Segmentation";
  cmd.add_option("--sigma", params.sigma, "Gaussian pre-smoothing, pixels")
      ->capture_default_str()
      ->group(group);
  cmd.add_option("--k", params.k,
                 "Threshold constant, tau(C) = k/|C| (weights in the input's value units)")
      ->capture_default_str()
      ->group(group);
  cmd.add_option("--min-size", params.minSize, "Minimum region size, pixels")
      ->capture_default_str()
      ->group(group);
  cmd.add_option("--connectivity", params.connectivity, "Pixel neighbourhood: 4 or 8")
      ->capture_default_str()
      ->group(group);
  cmd.add_option("--pyramid-levels", params.pyramidLevels,
                 "Segment after this many Gaussian-pyramid reductions (labels return to full size)")
      ->capture_default_str()
      ->group(group);
}

void validateSegmentParams(const segmentation::ImageParams& params) {
  try {
    params.validate();
  } catch (const Error& e) {
    static const std::pair<const char*, const char*> kOptions[] = {
        {"segmentation.sigma", "--sigma"},
        {"segmentation.k", "--k"},
        {"segmentation.minSize", "--min-size"},
        {"segmentation.connectivity", "--connectivity"},
        {"segmentation.pyramidLevels", "--pyramid-levels"}};
    for (const auto& [field, option] : kOptions)
      if (e.subject() == field) throw Error(option, e.problem());
    throw;
  }
}

std::vector<SegmentInput> segmentInputs(const std::vector<std::string>& inputs,
                                        const std::string& layout, const std::string& bands) {
  std::vector<Band> bandList;
  if (!bands.empty()) {
    if (layout.empty()) throw Error("--bands", "needs --layout (without one all channels are used)");
    std::stringstream ss(bands);
    std::string name;
    while (std::getline(ss, name, ',')) {
      const auto b = parseBand(name);
      if (!b) throw Error("--bands", "unknown band '" + name + "' (known: red, green, blue, nir)");
      bandList.push_back(*b);
    }
    if (bandList.size() > 4) throw Error("--bands", "at most 4 bands");
  }
  std::size_t per = 1;
  const std::string layoutName = layout.empty() ? layout : canonicalLayout(layout);
  if (!layoutName.empty()) per = io::findLayout(layoutName).slots.size();
  if (inputs.empty() || inputs.size() % per != 0)
    throw Error("--input", "layout '" + layout + "' needs " + std::to_string(per) +
                               " file(s) per image, got " + std::to_string(inputs.size()));
  std::vector<SegmentInput> items;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < inputs.size(); i += per) {
    SegmentInput item;
    for (std::size_t j = 0; j < per; ++j) item.files.emplace_back(inputs[i + j]);
    item.id = inputId(item.files.front());
    if (!ids.insert(item.id).second)
      throw Error("--input", "two images named '" + item.id + "' would overwrite each other's output");
    item.layout = layoutName;
    item.bands = bandList;
    items.push_back(std::move(item));
  }
  return items;
}

LoadedImage loadSegmentInput(const SegmentInput& input) {
  LoadedImage out;
  if (input.layout.empty()) {
    out.display = io::readImageFile(input.files.front());
    const int c = out.display.channels();
    if (c < 1 || c > 4)
      throw Error(input.files.front().string(), "expected 1..4 channels, found " + std::to_string(c));
    const int d = out.display.depth();
    if (d == CV_8U || d == CV_16U || d == CV_32F)
      out.planes = out.display;
    else
      out.display.convertTo(out.planes, CV_32F);
    for (int i = 0; i < c; ++i) out.channelNames.push_back("channel " + std::to_string(i));
    return out;
  }
  const MultispectralImage img = io::readImage(input.layout, input.files);
  const std::vector<Band> bands = input.bands.empty() ? img.bands() : input.bands;
  std::vector<cv::Mat> planes;
  for (Band b : bands) {
    if (!img.has(b))
      throw Error("--bands", "layout '" + input.layout + "' has no " + std::string(bandName(b)) + " band");
    planes.push_back(img.band(b));
    out.channelNames.emplace_back(bandName(b));
  }
  cv::merge(planes, out.planes);
  out.valid = img.validMask();
  out.display = io::readImageFile(input.files.front());
  return out;
}

}  // namespace sylva::cli
