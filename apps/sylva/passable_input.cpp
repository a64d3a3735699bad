#include "passable_input.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <sstream>

#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;

namespace {

bool isFrameImage(const fs::path& p) {
  for (const char* ext : {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"})
    if (endsWithIgnoreCase(p.filename().string(), ext)) return true;
  return false;
}

std::string withoutDigits(const std::string& name) {
  std::string out;
  for (char c : name)
    if (!std::isdigit(static_cast<unsigned char>(c))) out += c;
  return toLowerAscii(out);
}

std::vector<double> numbersOf(const std::string& line) {
  std::vector<double> v;
  std::istringstream in(line);
  double x = 0;
  while (in >> x) v.push_back(x);
  return v;
}

// "key: value" of a motion.yaml line (leading spaces ignored), or "".
std::string motionYamlValue(const std::string& line, const std::string& key) {
  const auto start = line.find_first_not_of(' ');
  if (start == std::string::npos || line.compare(start, key.size() + 1, key + ":") != 0) return {};
  return line.substr(start + key.size() + 1);
}

}  // namespace

cv::Matx34d parseMatrix34(const std::string& text, const fs::path& file) {
  std::string cleaned = text;
  std::replace_if(cleaned.begin(), cleaned.end(), [](char c) { return c == '[' || c == ']' || c == ','; }, ' ');
  const std::vector<double> v = numbersOf(cleaned);
  if (v.size() != 12) throw Error(file.string(), "expected 12 numbers of a 3x4 matrix, got " + std::to_string(v.size()));
  cv::Matx34d m;
  for (int i = 0; i < 12; ++i) m.val[i] = v[static_cast<std::size_t>(i)];
  return m;
}

BlowFolder scanBlowFolder(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw Error(dir.string(), "not a folder of frames");
  BlowFolder f;
  f.dir = dir;
  f.simulator = fs::exists(dir / "motion.yaml");
  if (f.simulator) {
    for (int k = 0;; ++k) {
      char stem[32];
      std::snprintf(stem, sizeof stem, "camera_%04d", k);
      const fs::path rgb = dir / (std::string(stem) + "_rgb.png");
      if (!fs::exists(rgb)) break;
      f.frames.push_back(rgb);
      f.nir.push_back(dir / (std::string(stem) + "_nir.png"));
      f.depth.push_back(dir / (std::string(stem) + "_depth.tiff"));
    }
    std::ifstream yaml(dir / "motion.yaml");
    for (std::string line; std::getline(yaml, line);) {
      if (const std::string v = motionYamlValue(line, "start_frame"); !v.empty()) f.blowStart = std::stoi(v);
      if (const std::string v = motionYamlValue(line, "blower_to_world"); !v.empty())
        f.blowerToWorld = parseMatrix34(v, dir / "motion.yaml");
    }
    std::ifstream calib(dir / "calib.txt");
    for (std::string line; std::getline(calib, line);)
      if (line.rfind("P2:", 0) == 0) {
        const cv::Matx34d p = parseMatrix34(line.substr(3), dir / "calib.txt");
        f.intrinsics = cv::Matx33d(p(0, 0), p(0, 1), p(0, 2), p(1, 0), p(1, 1), p(1, 2), p(2, 0), p(2, 1), p(2, 2));
      }
    std::ifstream poses(dir / "poses.txt");
    for (std::string line; std::getline(poses, line);)
      if (!numbersOf(line).empty()) f.poses.push_back(parseMatrix34(line, dir / "poses.txt"));
    if (f.frames.empty()) throw Error((dir / "motion.yaml").string(), "simulator run without camera_NNNN_rgb.png frames");
    return f;
  }
  std::map<std::string, std::vector<fs::path>> byStem;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && isFrameImage(e.path())) byStem[withoutDigits(e.path().filename().string())].push_back(e.path());
  std::size_t best = 0;
  for (auto& [stem, files] : byStem)
    if (files.size() > best) {
      best = files.size();
      f.frames = files;
    }
  if (f.frames.empty()) throw Error(dir.string(), "no image files (png, jpg, bmp, tif)");
  std::sort(f.frames.begin(), f.frames.end());
  return f;
}

BlowWindow chooseWindow(const BlowFolder& folder, std::optional<int> before, std::optional<int> after,
                        std::optional<int> blowStart) {
  const int count = static_cast<int>(folder.frames.size());
  if (!blowStart) blowStart = folder.blowStart;
  if (!before && folder.blowStart) before = *folder.blowStart;
  if (!after && folder.blowStart) after = count - *folder.blowStart;
  if (!before) throw Error("--before", "required for a plain folder of frames (no motion.yaml in " + folder.dir.string() + ")");
  if (!after) throw Error("--after", "required for a plain folder of frames (no motion.yaml in " + folder.dir.string() + ")");
  if (!blowStart) throw Error("--blow-start", "required for a plain folder of frames (no motion.yaml in " + folder.dir.string() + ")");
  if (*before < 2) throw Error("--before", "must be at least 2 (the background model needs frames before the blow)");
  if (*after < 1) throw Error("--after", "must be at least 1");
  BlowWindow w{*blowStart - *before, *before, *after};
  if (count < w.before + w.after)
    throw Error(folder.dir.string(), "holds " + std::to_string(count) + " frames, fewer than M + N = " +
                                         std::to_string(w.before) + " + " + std::to_string(w.after));
  if (w.first < 0 || w.blowStart() + w.after > count)
    throw Error(folder.dir.string(), "the window of " + std::to_string(w.before) + " frames before and " +
                                         std::to_string(w.after) + " after the blow start " + std::to_string(*blowStart) +
                                         " does not fit its " + std::to_string(count) + " frames (0.." +
                                         std::to_string(count - 1) + ")");
  return w;
}

std::vector<passability::RigidImageMotion> readImuFile(const fs::path& file, const BlowFolder& folder, int first,
                                                       cv::Size size) {
  std::ifstream in(file);
  if (!in) throw Error(file.string(), "cannot read the IMU file");
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  const std::size_t frames = folder.frames.size();
  std::vector<passability::RigidImageMotion> out;
  if (!lines.empty() && numbersOf(lines.front()).size() == 12) {
    if (!folder.intrinsics)
      throw Error(file.string(), "a pose file needs the camera intrinsics (calib.txt P2) in " + folder.dir.string());
    std::vector<cv::Matx34d> poses;
    for (const std::string& l : lines) poses.push_back(parseMatrix34(l, file));
    if (poses.size() != frames)
      throw Error(file.string(), std::to_string(poses.size()) + " entries for " + std::to_string(frames) + " frames");
    const auto rotation = [](const cv::Matx34d& p) { return p.get_minor<3, 3>(0, 0); };
    for (const cv::Matx34d& p : poses)
      out.push_back(passability::motionFromCameraRotation(rotation(poses[static_cast<std::size_t>(first)]), rotation(p),
                                                         *folder.intrinsics, size));
    return out;
  }
  // CSV with a header naming dx, dy, theta.
  if (lines.empty()) throw Error(file.string(), "empty IMU file");
  std::vector<std::string> header;
  {
    std::stringstream h(lines.front());
    for (std::string cell; std::getline(h, cell, ',');) header.push_back(toLowerAscii(cell));
  }
  const auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw Error(file.string(), std::string("no '") + name + "' column (need dx, dy, theta or 12-number pose lines)");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t cx = column("dx"), cy = column("dy"), ct = column("theta");
  if (lines.size() - 1 != frames)
    throw Error(file.string(), std::to_string(lines.size() - 1) + " entries for " + std::to_string(frames) + " frames");
  std::vector<passability::RigidImageMotion> absolute;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> cells;
    std::stringstream row(lines[i]);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    const std::size_t need = std::max({cx, cy, ct});
    if (cells.size() <= need) throw Error(file.string(), "line " + std::to_string(i + 1) + ": too few columns");
    try {
      absolute.push_back({std::stod(cells[cx]), std::stod(cells[cy]), std::stod(cells[ct])});
    } catch (const std::exception&) {
      throw Error(file.string(), "line " + std::to_string(i + 1) + ": not a number");
    }
  }
  // Relative to frame `first`: for the small motions of vibration, differences of the parameters.
  const passability::RigidImageMotion base = absolute[static_cast<std::size_t>(first)];
  for (const auto& m : absolute) out.push_back({m.dx - base.dx, m.dy - base.dy, m.theta - base.theta});
  return out;
}

}  // namespace sylva::cli
