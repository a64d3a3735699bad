#include "cli_util.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>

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

std::pair<std::string, std::string> splitSetEntry(const std::string& entry, const std::string& prefix) {
  const std::size_t eq = entry.find('=');
  if (eq == std::string::npos || eq == 0) throw Error("--set", "expected KEY=VALUE, got '" + entry + "'");
  std::string key = entry.substr(0, eq);
  if (key.size() > prefix.size() + 1 && key.compare(0, prefix.size(), prefix) == 0 && key[prefix.size()] == '.')
    key.erase(0, prefix.size() + 1);
  return {key, entry.substr(eq + 1)};
}

std::string inputId(const fs::path& firstFile) {
  std::string id = firstFile.stem().string();
  for (const char* suffix : {"_image", "_rgbn", "_rgb", "_nir", "_red"}) {
    const std::string s(suffix);
    if (id.size() > s.size() && id.compare(id.size() - s.size(), s.size(), s) == 0) return id.substr(0, id.size() - s.size());
  }
  return id;
}

std::string canonicalLayout(const std::string& name, const std::string& option) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const std::string& known : io::layoutNames()) {
    std::string k = known;
    std::transform(k.begin(), k.end(), k.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (k == lower) return known;
  }
  try {
    (void)io::findLayout(name);
  } catch (const Error& e) {
    throw Error(option, e.problem());
  }
  return name;
}

namespace {

// Where shipped data (data/<sub>: parameter files, models) lives: <prefix>/share/sylva/<sub> next
// to the installed binary, then the source tree this binary was built from.
std::vector<fs::path> shippedDataFolders(const std::string& sub) {
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "share" / "sylva" / sub);
#ifdef SYLVA_SOURCE_DATA_DIR
  dirs.emplace_back(fs::path(SYLVA_SOURCE_DATA_DIR) / sub);
#endif
  return dirs;
}

std::vector<fs::path> paramsFolders() { return shippedDataFolders("params"); }

}  // namespace

std::string builtinParamsNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const fs::path& dir : paramsFolders())
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string n = it->path().filename().string();
      if (n.rfind("spreading_", 0) == 0 && it->path().extension() == ".json") {
        const std::string name = it->path().stem().string().substr(10);
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
      }
    }
  std::sort(names.begin(), names.end());
  return names.empty() ? std::string("none installed") : joined(names);
}

fs::path resolveParamsFile(const std::string& nameOrPath) {
  const fs::path given(nameOrPath);
  if (fs::exists(given) || nameOrPath.find('/') != std::string::npos || given.has_extension()) return given;
  for (const fs::path& dir : paramsFolders()) {
    const fs::path p = dir / ("spreading_" + nameOrPath + ".json");
    if (fs::is_regular_file(p)) return p;
  }
  throw Error("--params", "'" + nameOrPath + "' is neither a file nor a built-in parameter set (built-in: " +
                              builtinParamsNames() + ")");
}

void addOrganiseOption(CLI::App& cmd, std::string& organise, bool& deprecatedOuster) {
  cmd.add_option("--organise", organise,
                 "none, or ouster: organise a RELLIS-3D Ouster OS1-64 .bin into its 64 x 2048 range image")
      ->capture_default_str();
  cmd.add_flag("--ouster", deprecatedOuster, "Deprecated spelling of --organise ouster")->group("Deprecated");
}

bool organiseOuster(const std::string& organise, bool deprecatedOuster) {
  if (deprecatedOuster) {
    std::fprintf(stderr, "sylva: warning: --ouster is deprecated: use --organise ouster\n");
    return true;
  }
  if (organise == "ouster") return true;
  if (organise != "none") throw Error("--organise", "expected none or ouster, got '" + organise + "'");
  return false;
}

int threadCount(int requested) {
  if (requested < 0 || requested > 256) throw Error("--threads", "must be 0 (all cores) or 1..256, got " + std::to_string(requested));
  if (requested > 0) return requested;
  return std::max(1, cv::getNumberOfCPUs());
}

std::string shippedModelNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const fs::path& dir : shippedDataFolders("models"))
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
      if (fs::is_regular_file(it->path() / "model.json")) {
        const std::string n = it->path().filename().string();
        if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
      }
  std::sort(names.begin(), names.end());
  return names.empty() ? std::string("none installed") : joined(names);
}

fs::path modelFile(const std::string& modelOption) {
  const fs::path p(modelOption);
  if (fs::exists(p)) return fs::is_directory(p) ? p / "model.json" : p;
  // A bare name (no folder, no extension) is a shipped model: data/models/<name>/model.json.
  if (modelOption.find('/') == std::string::npos && !p.has_extension()) {
    for (const fs::path& dir : shippedDataFolders("models"))
      if (const fs::path m = dir / modelOption / "model.json"; fs::is_regular_file(m)) return m;
    throw Error("--model", "'" + modelOption + "' is neither a file nor a shipped model (shipped: " +
                               shippedModelNames() + ")");
  }
  return p;
}

std::vector<io::DatasetItem> itemsFromInputs(const std::vector<std::string>& inputs,
                                             const std::string& givenLayout) {
  const std::string layoutName = canonicalLayout(givenLayout);
  const io::BandLayout* layout = &io::findLayout(layoutName);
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
    item.id = inputId(item.files.front());
    for (const io::DatasetItem& other : items)
      if (other.id == item.id)
        throw Error("--input", "two images have the id '" + item.id + "' (" + other.files.front().string() +
                                   ", " + item.files.front().string() + "); outputs would collide");
    items.push_back(std::move(item));
  }
  return items;
}

std::string printableMessage(const std::string& in) {
  std::string s = in;
  for (std::size_t at = s.find("[json.exception."); at != std::string::npos; at = s.find("[json.exception.", at)) {
    const std::size_t end = s.find(']', at);
    if (end == std::string::npos) break;
    std::size_t after = end + 1;
    while (after < s.size() && s[after] == ' ') ++after;
    s.replace(at, after - at, "not valid JSON: ");
  }
  std::string out;
  bool lastBad = false;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= s.size() && (len > 1 || (c >= 0x20 && c != 0x7f));
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) & 0xC0) == 0x80;
    if (ok) {
      out.append(s, i, len);
      lastBad = false;
      i += len;
    } else {
      if (!lastBad) out += '?';
      lastBad = true;
      ++i;
    }
  }
  if (out.size() > 400) out = out.substr(0, 397) + "...";
  return out;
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
  return "sylva: error: " + printableMessage(message);
}

namespace {
// True while a terminal progress line is drawn without its newline (Progress::step).
bool gProgressLineOpen = false;
}  // namespace

std::string reportItemError(Context& ctx, const std::vector<fs::path>& files, const std::exception& e) {
  const std::string line = itemErrorLine(files, e);
  std::fprintf(stderr, "%s%s\n", gProgressLineOpen ? "\n" : "", line.c_str());
  gProgressLineOpen = false;
  std::fflush(stderr);
  if (ctx.exitCode == 0) ctx.exitCode = kExitItemErrors;
  return line.substr(std::string("sylva: error: ").size());
}

namespace {

bool stderrIsTerminal() {
  if (!::isatty(STDERR_FILENO)) return false;
  const char* term = std::getenv("TERM");
  return term == nullptr || std::string(term) != "dumb";
}

int stderrColumns() {
  winsize w{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col >= 20) return w.ws_col;
  return 100;
}

}  // namespace

std::string etaText(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long long t = std::llround(seconds);
  char buf[48];
  if (t < 60)
    std::snprintf(buf, sizeof buf, "%lld s", t);
  else if (t < 3600)
    std::snprintf(buf, sizeof buf, "%lld:%02lld", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

Progress::Progress(std::size_t total, const Context& ctx, std::string what)
    : total_(total),
      quiet_(ctx.quiet),
      what_(std::move(what)),
      label_(ctx.progressLabel.empty() ? std::string() : ctx.progressLabel + ": "),
      terminal_(!ctx.quiet && stderrIsTerminal()),
      start_(std::chrono::steady_clock::now()) {}

double Progress::elapsedSeconds() const { return millisecondsSince(start_) / 1000.0; }

void Progress::step(const std::string& id) {
  ++done_;
  if (quiet_) return;
  const double s = elapsedSeconds();
  const double rate = s > 0 ? static_cast<double>(done_) / s : 0.0;
  const bool last = done_ >= total_;
  const double eta = rate > 0 ? static_cast<double>(total_ - std::min(done_, total_)) / rate : -1.0;
  char rateText[64];
  std::snprintf(rateText, sizeof rateText, "%.1f %s/s", rate, what_.c_str());
  if (!terminal_) {
    std::fprintf(stderr, "%s[%zu/%zu] %s ... %s%s\n", label_.c_str(), done_, total_, id.c_str(), rateText,
                 last ? "" : (", ETA " + etaText(eta)).c_str());
    std::fflush(stderr);
    return;
  }
  constexpr int kBar = 20;
  const int filled = total_ > 0 ? static_cast<int>(kBar * std::min(done_, total_) / total_) : kBar;
  std::string line = label_ + "[" + std::string(static_cast<std::size_t>(filled), '#') +
                     std::string(static_cast<std::size_t>(kBar - filled), '.') + "] " + std::to_string(done_) + "/" +
                     std::to_string(total_);
  char pct[16];
  std::snprintf(pct, sizeof pct, "  %3.0f%%  ", total_ > 0 ? 100.0 * done_ / total_ : 100.0);
  line += pct + id + "  " + rateText + (last ? "" : "  ETA " + etaText(eta));
  const std::size_t width = static_cast<std::size_t>(stderrColumns() - 1);
  if (line.size() > width) line.resize(width);
  // \r + erase to the end of the line: the previous, possibly longer, state disappears.
  std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), last ? "\n" : "");
  std::fflush(stderr);
  gProgressLineOpen = !last;
}

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace sylva::cli
