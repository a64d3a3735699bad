// The self-contained HTML page of `sylva report`: one file, inline CSS, pictures as data: URIs,
// no script and no external URL, built from the output folders of detect / classify / eval / map /
// depth runs (their report.json, eval.json and pictures).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sylva::cli {

struct ReportRun {
  std::filesystem::path folder;
  nlohmann::json report;  // the folder's report.json
  nlohmann::json eval;    // its eval.json, or null
};

// Reads FOLDER/report.json (required: Error(folder, ...) when missing or not a sylva report) and
// FOLDER/eval.json when present.
ReportRun readReportRun(const std::filesystem::path& folder);

struct HtmlReportOptions {
  int maxPicturesPerRun = 6;  // item pictures embedded per run folder
  int pictureWidth = 480;     // embedded pictures are scaled down to at most this width
  int maxItemRows = 50;       // rows of the per-item table
};

struct HtmlReport {
  std::string html;
  int pictures = 0;
  int tables = 0;
};

HtmlReport buildHtmlReport(const std::vector<ReportRun>& runs, const HtmlReportOptions& options = {});

// Text made safe inside HTML elements and attribute values.
std::string htmlEscape(const std::string& text);
// RFC 4648 base64 of bytes.
std::string base64(const std::string& bytes);

}  // namespace sylva::cli
