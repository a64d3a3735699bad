// The HTML page of `sylva report` (html_report.hpp).
#include "html_report.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"
#include "sylva/io/file_set.hpp"
#include "sylva/version.hpp"

namespace sylva::cli {

namespace fs = std::filesystem;

namespace {

const char* kHtmlReportStyle = R"(body{font-family:sans-serif;margin:24px;color:#222;max-width:1400px}
h1{font-size:22px}h2{font-size:18px;border-bottom:2px solid #4a7;padding-bottom:4px;margin-top:36px}
h3{font-size:15px;margin:18px 0 6px}table{border-collapse:collapse;margin:6px 0 12px;font-size:13px}
td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#eef4ee}td.l,th.l{text-align:left}
.bar{background:#4a7;height:10px;display:inline-block}figure{display:inline-block;margin:6px;vertical-align:top}
figcaption{font-size:12px;color:#555}pre{background:#f6f6f6;padding:8px;font-size:12px;overflow:auto;max-height:300px}
.meta{color:#555;font-size:13px}.err{color:#b00})";

std::string htmlNumber(double v, int digits = 4) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string htmlCell(const nlohmann::json& v) {
  if (v.is_number_integer() || v.is_number_unsigned()) return htmlNumber(v.get<double>(), 15);
  if (v.is_number()) return htmlNumber(v.get<double>());
  if (v.is_null()) return "&ndash;";
  if (v.is_string()) return htmlEscape(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  return htmlEscape(v.dump());
}

// A PNG / JPEG / TIFF picture scaled to at most `width` pixels, as an <img> data URI.
std::string pictureTag(const fs::path& file, int width, const std::string& caption) {
  cv::Mat img = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (img.empty()) return {};
  if (img.cols > width)
    cv::resize(img, img, cv::Size(width, std::max(1, img.rows * width / img.cols)), 0, 0, cv::INTER_AREA);
  std::vector<unsigned char> png;
  cv::imencode(".png", img, png);
  return "<figure><img alt=\"" + htmlEscape(caption) + "\" src=\"data:image/png;base64," +
         base64(std::string(png.begin(), png.end())) + "\"><figcaption>" + htmlEscape(caption) + "</figcaption></figure>";
}

struct HtmlPage {
  std::string html;
  int pictures = 0;
  int tables = 0;
  void table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
    if (rows.empty()) return;
    html += "<table><tr>";
    for (std::size_t c = 0; c < header.size(); ++c) html += std::string("<th") + (c == 0 ? " class=l" : "") + ">" + header[c] + "</th>";
    html += "</tr>";
    for (const auto& r : rows) {
      html += "<tr>";
      for (std::size_t c = 0; c < r.size(); ++c) html += std::string("<td") + (c == 0 ? " class=l" : "") + ">" + r[c] + "</td>";
      html += "</tr>";
    }
    html += "</table>\n";
    ++tables;
  }
};

void timingsSection(HtmlPage& p, const nlohmann::json& timings) {
  if (!timings.is_object() || !timings.contains("stages") || timings["stages"].empty()) return;
  double top = 0;
  for (const auto& s : timings["stages"])
    if (s["ms"].is_number()) top = std::max(top, s["ms"].get<double>());
  std::vector<std::vector<std::string>> rows;
  for (const auto& s : timings["stages"]) {
    const bool ran = s["ms"].is_number();
    const double ms = ran ? s["ms"].get<double>() : 0.0;
    const int w = top > 0 ? static_cast<int>(200 * ms / top) : 0;
    rows.push_back({htmlEscape(s.value("name", "")), ran ? htmlNumber(ms) : "not run",
                    "<span class=bar style=\"width:" + std::to_string(w) + "px\"></span>"});
  }
  p.html += "<h3>Speed (ms)</h3>";
  p.table({"stage", "ms", ""}, rows);
}

// Scalar fields of the items (numbers, strings, booleans) as a table.
void itemsSection(HtmlPage& p, const nlohmann::json& items, int maxRows) {
  if (!items.is_array() || items.empty()) return;
  std::vector<std::string> keys;
  for (const auto& it : items)
    for (const auto& [k, v] : it.items())
      if ((v.is_number() || v.is_boolean() || (v.is_string() && k != "id")) && keys.size() < 8 &&
          std::find(keys.begin(), keys.end(), k) == keys.end())
        keys.push_back(k);
  std::vector<std::string> header{"item"};
  for (const auto& k : keys) header.push_back(htmlEscape(k));
  header.push_back("error");
  std::vector<std::vector<std::string>> rows;
  for (const auto& it : items) {
    if (static_cast<int>(rows.size()) >= maxRows) break;
    std::vector<std::string> r{htmlEscape(it.value("id", ""))};
    for (const auto& k : keys) r.push_back(it.contains(k) ? htmlCell(it[k]) : "");
    r.push_back(it.contains("error") && it["error"].is_string() ? "<span class=err>" + htmlEscape(it["error"].get<std::string>()) + "</span>" : "");
    rows.push_back(std::move(r));
  }
  p.html += "<h3>Items (" + std::to_string(items.size()) + ")</h3>";
  p.table(header, rows);
}

void picturesSection(HtmlPage& p, const ReportRun& run, const HtmlReportOptions& o) {
  static const std::set<std::string> preferred = {"overlay", "classes", "structure_picture", "occupancy_picture",
                                                  "vegetation_picture", "before_after", "regions", "depth_colour",
                                                  "truth_vs_pred", "mask"};
  // A mask is shown only for items without an overlay (the overlay shows the mask on the image).
  std::string figures;
  int count = 0;
  for (const auto& it : run.report.value("items", nlohmann::json::array())) {
    if (!it.contains("outputs") || !it["outputs"].is_object()) continue;
    for (const auto& [name, rel] : it["outputs"].items()) {
      if (count >= o.maxPicturesPerRun) break;
      if (!rel.is_string() || !preferred.count(name)) continue;
      if (name == "mask" && it["outputs"].contains("overlay")) continue;
      const fs::path f = run.folder / rel.get<std::string>();
      const std::string ext = f.extension().string();
      if (ext != ".png" && ext != ".jpg") continue;
      const std::string tag = pictureTag(f, o.pictureWidth, it.value("id", "") + " " + name);
      if (tag.empty()) continue;
      figures += tag;
      ++count;
    }
  }
  // Items that are not images but whose pictures sit beside them (eval cloud's truth_vs_pred).
  if (count == 0) {
    std::error_code ec;
    std::vector<fs::path> pngs;
    for (fs::directory_iterator it(run.folder, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().extension() == ".png") pngs.push_back(it->path());
    std::sort(pngs.begin(), pngs.end());
    for (const fs::path& f : pngs) {
      if (count >= o.maxPicturesPerRun) break;
      const std::string tag = pictureTag(f, o.pictureWidth, f.filename().string());
      if (!tag.empty()) {
        figures += tag;
        ++count;
      }
    }
  }
  if (count == 0) return;
  p.html += "<h3>Pictures</h3><div>" + figures + "</div>\n";
  p.pictures += count;
}

void binaryMetricsRow(std::vector<std::vector<std::string>>& rows, const std::string& name, const nlohmann::json& m) {
  if (!m.is_object()) return;
  std::vector<std::string> r{htmlEscape(name)};
  for (const char* k : {"iou", "precision", "recall", "f1", "accuracy", "balanced_accuracy"})
    r.push_back(m.contains(k) ? htmlCell(m[k]) : "");
  rows.push_back(std::move(r));
}

void confusionSection(HtmlPage& p, const nlohmann::json& metrics) {
  const auto& conf = metrics["confusion"];
  std::vector<std::string> classes;
  if (metrics.contains("classes"))
    for (const auto& c : metrics["classes"]) classes.push_back(c.is_string() ? c.get<std::string>() : c.dump());
  double top = 0;
  for (const auto& row : conf)
    for (const auto& v : row) top = std::max(top, v.get<double>());
  p.html += "<h3>Confusion (rows = truth, columns = prediction)</h3><table><tr><th class=l>truth \\ pred</th>";
  for (std::size_t c = 0; c < conf.size(); ++c) p.html += "<th>" + htmlEscape(c < classes.size() ? classes[c] : std::to_string(c)) + "</th>";
  p.html += "</tr>";
  for (std::size_t r = 0; r < conf.size(); ++r) {
    p.html += "<tr><th class=l>" + htmlEscape(r < classes.size() ? classes[r] : std::to_string(r)) + "</th>";
    for (const auto& v : conf[r]) {
      const double x = v.get<double>();
      const int shade = top > 0 ? static_cast<int>(255 - 150 * x / top) : 255;
      char style[64];
      std::snprintf(style, sizeof style, " style=\"background:rgb(%d,255,%d)\"", shade, shade);
      p.html += std::string("<td") + style + ">" + htmlNumber(x, 9) + "</td>";
    }
    p.html += "</tr>";
  }
  p.html += "</table>\n";
  ++p.tables;
}

void evalSection(HtmlPage& p, const nlohmann::json& eval) {
  if (!eval.is_object()) return;
  p.html += "<h3>Evaluation</h3>";
  const nlohmann::json metrics = eval.value("metrics", nlohmann::json::object());
  // Side-by-side methods (eval vegetation --methods).
  if (eval.contains("methods") && eval["methods"].is_array()) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& m : eval["methods"]) {
      const auto& mm = m.value("metrics", nlohmann::json::object());
      binaryMetricsRow(rows, m.value("name", "?") + " (pooled)", mm.value("pooled", nlohmann::json()));
      binaryMetricsRow(rows, m.value("name", "?") + " (mean)", mm.value("mean", nlohmann::json()));
    }
    p.table({"method", "IoU", "precision", "recall", "F1", "accuracy", "balanced acc."}, rows);
  }
  if (metrics.contains("pooled") || metrics.contains("mean")) {  // eval vegetation --pred
    std::vector<std::vector<std::string>> rows;
    binaryMetricsRow(rows, "pooled", metrics.value("pooled", nlohmann::json()));
    binaryMetricsRow(rows, "mean", metrics.value("mean", nlohmann::json()));
    if (metrics.contains("per_group") && metrics["per_group"].is_object())
      for (const auto& [g, m] : metrics["per_group"].items()) binaryMetricsRow(rows, g + " (mean)", m.value("mean", nlohmann::json()));
    p.table({"", "IoU", "precision", "recall", "F1", "accuracy", "balanced acc."}, rows);
  }
  if (metrics.contains("confusion") && metrics["confusion"].is_array() && !metrics["confusion"].empty() &&
      metrics["confusion"][0].is_array()) {  // eval cloud, multi-class
    confusionSection(p, metrics);
    std::vector<std::vector<std::string>> rows;
    for (const auto& c : metrics.value("per_class", nlohmann::json::array()))
      rows.push_back({htmlEscape(c.value("name", "")), htmlCell(c.value("precision", nlohmann::json())),
                      htmlCell(c.value("recall", nlohmann::json())), htmlCell(c.value("iou", nlohmann::json())),
                      htmlCell(c.value("support", nlohmann::json()))});
    p.table({"class", "precision", "recall", "IoU", "support"}, rows);
  }
  // Scalar metrics (balanced / overall accuracy, the depth metrics bad1, mae, ...).
  std::vector<std::vector<std::string>> rows;
  for (const auto& [k, v] : metrics.items())
    if (v.is_number()) rows.push_back({htmlEscape(k), htmlNumber(v.get<double>())});
  p.table({"metric", "value"}, rows);
}

}  // namespace

std::string htmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0u);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += two ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

ReportRun readReportRun(const fs::path& folder) {
  ReportRun run;
  run.folder = folder;
  if (!fs::is_directory(folder)) throw Error(folder.string(), "not a folder (give the --out folder of a sylva run)");
  const fs::path report = folder / "report.json";
  if (!fs::is_regular_file(report)) throw Error(folder.string(), "has no report.json: not the output folder of a sylva run");
  run.report = io::readJsonFile(report);
  if (!run.report.is_object() || !run.report.contains("command"))
    throw Error(report.string(), "not a sylva run report (no \"command\")");
  if (fs::is_regular_file(folder / "eval.json")) run.eval = io::readJsonFile(folder / "eval.json");
  return run;
}

HtmlReport buildHtmlReport(const std::vector<ReportRun>& runs, const HtmlReportOptions& o) {
  HtmlPage p;
  p.html = std::string("<!DOCTYPE html>\n<html lang=en><head><meta charset=utf-8><title>sylva report</title><style>") +
           kHtmlReportStyle + "</style></head><body>\n<h1>sylva report</h1><p class=meta>sylva " + kVersion + ", " +
           std::to_string(runs.size()) + " run(s)</p>\n";
  for (const ReportRun& run : runs) {
    const nlohmann::json& r = run.report;
    p.html += "<h2>" + htmlEscape(r.value("command", "?")) + " &mdash; " + htmlEscape(run.folder.string()) + "</h2>";
    p.html += "<p class=meta>created " + htmlEscape(r.value("created_utc", "?"));
    if (r.contains("summary") && r["summary"].is_object())
      for (const auto& [k, v] : r["summary"].items()) p.html += ", " + htmlEscape(k) + " " + htmlCell(v);
    if (r.value("interrupted", false)) p.html += ", <span class=err>interrupted</span>";
    p.html += "</p>\n";
    evalSection(p, run.eval);
    picturesSection(p, run, o);
    timingsSection(p, r.value("timings", nlohmann::json()));
    itemsSection(p, r.value("items", nlohmann::json::array()), o.maxItemRows);
    p.html += "<details><summary>Parameters</summary><pre>" + htmlEscape(r.value("parameters", nlohmann::json::object()).dump(2)) +
              "</pre></details>\n";
  }
  p.html += "</body></html>\n";
  return {p.html, p.pictures, p.tables};
}

}  // namespace sylva::cli
