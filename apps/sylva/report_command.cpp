// sylva report — one self-contained HTML page from the output folders of sylva runs.
//
//   sylva report --runs RUN_DIR... [--pictures 6] --out OUT
//
// Writes OUT/report.html (inline CSS, pictures as data: URIs, no script, no external URL: it opens
// offline and can be mailed as one file) and OUT/report.json. Per run folder: the evaluation
// (eval.json: pooled / mean / per-group vegetation metrics, methods side by side, the multi-class
// confusion matrix and per-class table, scalar metrics), up to six pictures of its items
// (overlays, class strips, map layers, depth before/after), the stage timings with bars, the items'
// numbers and the parameters. A folder without report.json is one error line naming it; nothing
// is written.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "command.hpp"
#include "html_report.hpp"
#include "output_folder.hpp"
#include "product_writer.hpp"
#include "run_report.hpp"
#include "sylva/core/error.hpp"
#include "sylva/io/atomic_write.hpp"

namespace sylva::cli {

namespace {

namespace fs = std::filesystem;

struct HtmlReportCommandOptions {
  std::vector<std::string> runs;
  std::string out;
  int pictures = 6;
  RerunOptions rerun;
};

void runHtmlReport(const HtmlReportCommandOptions& o, Context& ctx) {
  if (o.pictures < 0) throw Error("--pictures", "must be >= 0");
  std::vector<ReportRun> runs;
  for (const std::string& folder : o.runs) runs.push_back(readReportRun(folder));
  const fs::path out(o.out);
  prepareOutputFolder(out, o.rerun, "report");
  HtmlReportOptions options;
  options.maxPicturesPerRun = o.pictures;
  const HtmlReport page = buildHtmlReport(runs, options);
  const fs::path html = out / "report.html";
  const std::string text = page.html;
  writeAllOrNothing({Product{html, [text](const fs::path& p) { io::writeFileAtomic(p, text); }}});
  RunReport report("report", out);
  report.parameters() = {{"runs", o.runs}, {"pictures", o.pictures}};
  report.setPlanned(1);
  report.addItem("report", {{"runs", runs.size()}, {"pictures", page.pictures}, {"tables", page.tables},
                            {"bytes", text.size()}},
                 {{"html", html}});
  report.write();
  if (!ctx.quiet)
    std::fprintf(stderr, "sylva report: %zu run(s), %d tables, %d pictures: open %s\n", runs.size(), page.tables,
                 page.pictures, fs::absolute(html).string().c_str());
}

}  // namespace

void registerReportCommand(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<HtmlReportCommandOptions>();
  CLI::App* cmd = app.add_subcommand("report", "One self-contained HTML page (tables, pictures, speed) from sylva run folders");
  cmd->add_option("--runs", o->runs, "Output folders of sylva runs (detect, classify, eval, map, depth, ...)")->required();
  cmd->add_option("--pictures", o->pictures, "Item pictures embedded per run folder")->capture_default_str();
  cmd->add_option("-o,--out", o->out, "Output folder (new or empty; see --overwrite)")->required();
  addRerunOptions(*cmd, o->rerun, false);
  cmd->footer(
      "Writes OUT/report.html (inline CSS and pictures, no external URL) and OUT/report.json.\n\n"
      "Examples:\n"
      "  sylva report --runs demo-out/sun/ndvi demo-out/sun/mndvi --out report-demo");
  cmd->callback([o, &ctx]() { runHtmlReport(*o, ctx); });
}

}  // namespace sylva::cli
