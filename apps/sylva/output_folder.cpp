#include "output_folder.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <vector>

#include "sylva/core/error.hpp"

namespace sylva::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json readReport(const fs::path& path) {
  std::ifstream in(path);
  json j = json::parse(in, nullptr, false);
  return j.is_object() ? j : json(nullptr);
}

bool isTemporary(const fs::path& p) {
  const std::string n = p.filename().string();
  return !n.empty() && n[0] == '.' && n.find(".tmp-") != std::string::npos;
}

void removeTemporaries(const fs::path& out) {
  std::error_code ec;
  std::vector<fs::path> temps;
  for (fs::recursive_directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file() && isTemporary(it->path())) temps.push_back(it->path());
  for (const fs::path& t : temps) fs::remove(t, ec);
}

// Removes the files the report lists (relative to `out`, never outside it) and then the folders
// that became empty.
void removeListedOutputs(const fs::path& out, const json& report, const fs::path& reportPath) {
  std::error_code ec;
  std::vector<fs::path> dirs;
  if (report.contains("outputs") && report["outputs"].is_array())
    for (const json& o : report["outputs"]) {
      if (!o.is_string()) continue;
      const fs::path rel = fs::path(o.get<std::string>()).lexically_normal();
      if (rel.is_absolute() || rel.empty() || rel.native().rfind("..", 0) == 0) continue;
      fs::remove(out / rel, ec);
      for (fs::path d = rel.parent_path(); !d.empty(); d = d.parent_path()) dirs.push_back(out / d);
    }
  fs::remove(reportPath, ec);
  std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) { return a.native().size() > b.native().size(); });
  for (const fs::path& d : dirs)
    if (fs::is_directory(d, ec) && fs::is_empty(d, ec)) fs::remove(d, ec);
}

std::string describe(const json& report) {
  std::string s = "the report of";
  s += report.contains("command") && report["command"].is_string() ? " `sylva " + report["command"].get<std::string>() + "`"
                                                                   : " an earlier run";
  if (report.contains("created_utc") && report["created_utc"].is_string())
    s += " from " + report["created_utc"].get<std::string>();
  if (report.value("interrupted", false)) s += ", interrupted";
  return s;
}

}  // namespace

void addRerunOptions(CLI::App& cmd, RerunOptions& o, bool canResume) {
  const char* group = "Reruns";
  CLI::Option* ow = cmd.add_flag("--overwrite", o.overwrite,
                                 "OUT holds an earlier run: remove exactly the files its report lists, then run")
                        ->group(group);
  if (canResume)
    cmd.add_flag("--resume", o.resume,
                 "OUT holds an earlier (e.g. interrupted) run: keep its finished items, do the rest")
        ->group(group)
        ->excludes(ow);
}

std::map<std::string, json> PreviousRun::finishedItems(const fs::path& out) const {
  std::map<std::string, json> done;
  if (!report.is_object() || !report.contains("items") || !report["items"].is_array()) return done;
  for (const json& item : report["items"]) {
    if (!item.is_object() || !item.contains("id") || !item["id"].is_string()) continue;
    if (item.contains("error") && !item["error"].is_null()) continue;
    bool complete = item.contains("outputs") && item["outputs"].is_object() && !item["outputs"].empty();
    if (complete)
      for (const auto& [name, path] : item["outputs"].items())
        if (!path.is_string() || !fs::is_regular_file(out / path.get<std::string>())) complete = false;
    if (complete) done[item["id"].get<std::string>()] = item;
  }
  return done;
}

PreviousRun prepareOutputFolder(const fs::path& out, const RerunOptions& o, const std::string& command,
                                const std::string& reportName, bool exclusive) {
  const std::string subject = out.string();
  if (out.empty()) throw Error("--out", "is empty; give the output folder");
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw Error(subject, "exists and is not a folder (--out takes a folder)");
  PreviousRun previous;
  const fs::path reportPath = out / reportName;
  if (fs::is_directory(out, ec)) {
    const bool hasReport = fs::is_regular_file(reportPath, ec);
    const bool busy = hasReport || (exclusive && !fs::is_empty(out, ec));
    if (busy) {
      const json report = hasReport ? readReport(reportPath) : json(nullptr);
      if (!report.is_object())
        throw Error(subject, hasReport ? reportName + " is not a sylva report; sylva does not delete files it did not "
                                                      "write: choose another folder"
                                       : "is not empty and holds no sylva report; sylva does not delete files it did "
                                         "not write: choose a new or empty folder");
      if (o.resume) {
        if (report.value("command", "") != command)
          throw Error(subject, "--resume: " + describe(report) + " is not one of `sylva " + command + "`");
        previous.report = report;
        removeTemporaries(out);
      } else if (o.overwrite) {
        // A folder of its own is cleared now; a report added to another run's folder (eval) is
        // only replaced, atomically, when the new run has something to report.
        if (exclusive) removeListedOutputs(out, report, reportPath);
        removeTemporaries(out);
      } else {
        throw Error(subject, "holds " + describe(report) +
                                 "; give --overwrite to replace that run's files" +
                                 (exclusive ? ", --resume to finish it (batch commands)" : "") +
                                 ", or choose another folder");
      }
    }
  } else if (o.resume) {
    throw Error(subject, "--resume: no earlier run to resume (folder not found)");
  }
  fs::create_directories(out, ec);
  if (ec) throw Error(subject, "cannot create the output folder: " + ec.message());
  if (::access(out.c_str(), W_OK) != 0) throw Error(subject, "output folder is not writable (permission denied)");
  return previous;
}

bool deprecatedFileOut(const std::string& out, const std::string& command, const std::string& newName) {
  if (fs::path(out).extension() != ".json") return false;
  std::fprintf(stderr,
               "sylva: warning: --out %s: a file for --out is deprecated; --out takes a folder and `sylva %s` "
               "writes OUT/%s and OUT/report.json there\n",
               out.c_str(), command.c_str(), newName.c_str());
  return true;
}

}  // namespace sylva::cli
