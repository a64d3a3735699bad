#include "cli_util.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

}  // namespace

cv::Size parseSize(const std::string& text, const std::string& option) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w <= 0 || h <= 0)
    throw Error(option, "expected WIDTHxHEIGHT with positive integers (e.g. 640x480), got '" + text + "'");
  return {w, h};
}

std::string knownIndices() {
  std::vector<std::string> names;
  for (spectral::IndexKind k : spectral::allIndices()) names.emplace_back(spectral::indexName(k));
  return joined(names);
}

std::string knownLayouts() { return joined(io::layoutNames()); }

std::vector<spectral::IndexKind> parseIndexList(const std::string& text, const std::string& option) {
  std::vector<spectral::IndexKind> kinds;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string name = toLowerAscii(trim(text.substr(pos, comma - pos)));
    const auto kind = spectral::parseIndex(name);
    if (!kind) throw Error(option, "unknown index '" + name + "' (known: " + knownIndices() + ")");
    if (std::find(kinds.begin(), kinds.end(), *kind) == kinds.end()) kinds.push_back(*kind);
    pos = comma + 1;
  }
  return kinds;
}

double parseNumber(const std::string& text, const std::string& option) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw Error(option, "expected a finite number, got '" + text + "'");
  return v;
}

void addIndexParamOptions(CLI::App& cmd, spectral::IndexParams& p) {
  const char* group = "Index parameters";
  cmd.add_option("--savi-l", p.saviL, "SAVI soil factor L (eq. 3.5)")->capture_default_str()->group(group);
  cmd.add_option("--pvi-angle", p.pviSoilAngleDeg, "PVI soil-line angle to the NIR axis, degrees (eq. 3.3)")
      ->capture_default_str()
      ->group(group);
  cmd.add_option("--mndvi-epsilon", p.mndviEpsilon, "MNDVI epsilon inside ln(red + eps) (eq. 3.11)")
      ->capture_default_str()
      ->group(group);
  cmd.add_option("--mndvi-full-scale", p.mndviFullScale,
                 "MNDVI works on digital numbers in [0, this]; 255 = the 8-bit scale the dissertation's "
                 "thresholds assume, whatever the file depth")
      ->capture_default_str()
      ->group(group);
  cmd.add_option("--texpo", p.viNormTexpo, "VI_norm exposure threshold T_expo on normalised red (§7.2.3)")
      ->capture_default_str()
      ->group(group);
}

void rethrowNamingOption(const Error& e) {
  static const std::pair<const char*, const char*> kFields[] = {
      {"threshold", "--threshold"},      {"tau", "--tau"},
      {"eta", "--eta"},                  {"index", "--index"},
      {"saviL", "--savi-l"},             {"pviSoilAngleDeg", "--pvi-angle"},
      {"mndviEpsilon", "--mndvi-epsilon"}, {"mndviFullScale", "--mndvi-full-scale"},
      {"viNormTexpo", "--texpo"},        {"width", "--size"},
      {"height", "--size"},              {"bitDepth", "--bit-depth"},
      {"seed", "--seed"},                {"lighting", "--lighting"}};
  const std::string& subject = e.subject();
  const std::string field = subject.substr(subject.find_last_of('.') == std::string::npos
                                               ? 0
                                               : subject.find_last_of('.') + 1);
  for (const auto& [name, option] : kFields)
    if (field == name) throw Error(option, e.problem());
  throw e;
}

std::vector<io::DatasetItem> itemsFromInputs(const std::vector<std::string>& inputs,
                                             const std::string& layoutName) {
  const io::BandLayout* layout = nullptr;
  try {
    layout = &io::findLayout(layoutName);
  } catch (const Error& e) {
    throw Error("--layout", e.problem());
  }
  const std::size_t perImage = layout->slots.size();
  if (inputs.empty() || inputs.size() % perImage != 0) {
    std::string slots;
    for (const std::string& s : layout->slots) slots += (slots.empty() ? "" : ", ") + s;
    throw Error("--input", "layout '" + layoutName + "' takes " + std::to_string(perImage) +
                               " file(s) per image (" + slots + "), got " + std::to_string(inputs.size()));
  }
  std::vector<io::DatasetItem> items;
  for (std::size_t i = 0; i < inputs.size(); i += perImage) {
    io::DatasetItem item;
    item.layout = layoutName;
    for (std::size_t k = 0; k < perImage; ++k) item.files.emplace_back(inputs[i + k]);
    item.id = item.files.front().stem().string();
    for (const io::DatasetItem& other : items)
      if (other.id == item.id)
        throw Error("--input", "two images have the id '" + item.id + "' (" + other.files.front().string() +
                                   ", " + item.files.front().string() + "); outputs would collide");
    items.push_back(std::move(item));
  }
  return items;
}

std::string itemErrorLine(const std::vector<fs::path>& files, const std::exception& e) {
  std::string message;
  std::string subject;
  if (const auto* err = dynamic_cast<const Error*>(&e)) {
    subject = err->subject();
    message = e.what();
  } else if (const auto* cvErr = dynamic_cast<const cv::Exception*>(&e)) {
    message = "opencv: " + cvErr->err;
  } else {
    message = e.what();
  }
  // The library names a file when the problem is in one (io errors); otherwise (a missing band,
  // a bad parameter for this image) say which item's file it was.
  const bool namesFile =
      !subject.empty() &&
      (subject.find('/') != std::string::npos ||
       std::any_of(files.begin(), files.end(), [&](const fs::path& f) { return f.string() == subject; }));
  if (!namesFile && !files.empty()) message = files.front().string() + ": " + message;
  return "sylva: error: " + message;
}

std::string reportItemError(Context& ctx, const std::vector<fs::path>& files, const std::exception& e) {
  const std::string line = itemErrorLine(files, e);
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  if (ctx.exitCode == 0) ctx.exitCode = kExitItemErrors;
  return line.substr(std::string("sylva: error: ").size());
}

Progress::Progress(std::size_t total, bool quiet, std::string what)
    : total_(total), quiet_(quiet), what_(std::move(what)), start_(std::chrono::steady_clock::now()) {}

double Progress::elapsedSeconds() const { return millisecondsSince(start_) / 1000.0; }

void Progress::step(const std::string& id) {
  ++done_;
  if (quiet_) return;
  const double s = elapsedSeconds();
  const double rate = s > 0 ? static_cast<double>(done_) / s : 0.0;
  std::fprintf(stderr, "[%zu/%zu] %s ... %.1f %s/s\n", done_, total_, id.c_str(), rate, what_.c_str());
  std::fflush(stderr);
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace sylva::cli
