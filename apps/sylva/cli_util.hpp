// Helpers shared by the subcommands: option parsing, per-item error reporting, progress lines.
//
// Error line format (DESIGN.md "Output and errors"): every failure prints exactly one line
//   sylva: error: <file>: <problem>
// on stderr. For a failed batch item the <file> is the file the error is about when the library
// named one, else the item's first input file, so the user always learns which file to look at.
#pragma once

#include <chrono>
#include <cstddef>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "command.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/param_table.hpp"
#include "sylva/io/dataset.hpp"
#include "sylva/spectral/indices.hpp"

namespace sylva::cli {

// "640x480" -> cv::Size(640, 480); throws sylva::Error(option, ...) on anything else.
cv::Size parseSize(const std::string& text, const std::string& option);
// "ndvi" or "ndvi,mndvi" -> kinds (case-insensitive); unknown names throw Error(option, "... (known: ...)").
std::vector<spectral::IndexKind> parseIndexList(const std::string& text, const std::string& option);
// A finite number; throws Error(option, "expected a number, got 'x'").
double parseNumber(const std::string& text, const std::string& option);
// "ndvi, ipvi, ..." for help texts.
std::string knownIndices();
std::string knownLayouts();

// Adds the IndexParams options (--savi-l, --pvi-angle, --mndvi-epsilon, --mndvi-full-scale,
// --texpo) to a command, in an "Index parameters" group.
void addIndexParamOptions(CLI::App& cmd, spectral::IndexParams& params);
// A parameter struct's validate() names a field ("threshold", "indexParams.saviL"); the user typed
// an option. Rethrows `e` with the option as subject when the field maps to one.
[[noreturn]] void rethrowNamingOption(const Error& e);

// `--set KEY=VALUE` — the one parser of parameter overrides, for every method with a parameter
// table (core/param_table.hpp). Each entry is applied in order through `table`; KEY may carry the
// method's prefix ("spreading.spreadScale" = "spreadScale"). An entry without '=' (or with an
// empty key) throws Error("--set", "expected KEY=VALUE, ..."); an unknown key or a value that does
// not parse throws the table's Error("<prefix>.<key>", ...). Does not validate.
std::pair<std::string, std::string> splitSetEntry(const std::string& entry, const std::string& prefix);
template <class P>
void applySetEntries(P& params, const ParamTable<P>& table, const std::string& prefix,
                     const std::vector<std::string>& entries) {
  for (const std::string& entry : entries) {
    const auto [key, value] = splitSetEntry(entry, prefix);
    table.set(params, key, value, prefix);
  }
}

// The id of an item given as files (`--input`): the first file's stem without a trailing role
// suffix `_image`, `_rgb`, `_rgbn`, `_nir` or `_red` — the suffixes the datasets' files carry —
// so `--input .../cwfid/images/002_image.png` has the id `002`, as in the dataset cwfid:DIR, and
// `--input good_001_rgb.png good_001_nir.png` the id `good_001`, as in synthetic:DIR.
std::string inputId(const std::filesystem::path& firstFile);

// Layout names are case-insensitive ("CWFID" = "cwfid"); returns the registered name or throws
// Error(option, "unknown layout ... (known: ...)").
std::string canonicalLayout(const std::string& name, const std::string& option = "--layout");

// `--params NAME`: a file path, or a built-in parameter set NAME (data/params/spreading_NAME.json,
// found in the install's share/sylva/params or the source tree's data/params). Throws
// Error("--params", ...) listing the built-in names when neither exists.
std::filesystem::path resolveParamsFile(const std::string& nameOrPath);
std::string builtinParamsNames();

// `--organise none|ouster` (every command that reads RELLIS/Ouster .bin files with --input), with
// the old `--ouster` flag of the benches as a deprecated alias.
void addOrganiseOption(CLI::App& cmd, std::string& organise, bool& deprecatedOuster);
// True for "ouster" (or the deprecated flag, with a warning); throws Error("--organise", ...).
bool organiseOuster(const std::string& organise, bool deprecatedOuster);

// `--threads N`: the same rule in every command: 0 (the default) = all cores, N > 0 = N threads.
// Returns the effective count; throws Error("--threads", ...) outside 0..256.
int threadCount(int requested);

// `--model DIR` (the folder `sylva train structure --out DIR` writes) -> DIR/model.json; an
// existing file is returned as given; a bare name (no '/', no extension) that is not a path is a
// shipped model, data/models/<name>/model.json in the install or the source tree (Error("--model",
// ...) listing the shipped ones when there is none of that name); anything else as given.
std::filesystem::path modelFile(const std::string& modelOption);
// The shipped model names, comma-separated ("none installed" when there are none).
std::string shippedModelNames();

// Items for `--input FILE... --layout NAME`: files are taken layout.slots.size() at a time, the id
// is inputId(first file). Throws Error("--layout", ...) for an unknown layout (listing the known
// ones) and Error("--input", ...) for a file count that does not fit the layout or duplicate ids.
std::vector<io::DatasetItem> itemsFromInputs(const std::vector<std::string>& inputs,
                                             const std::string& layout);

// A message made fit for one terminal line: control bytes and invalid UTF-8 (a binary file read as
// text) become '?', runs of them collapse, JSON parser codes ("[json.exception.parse_error.101]")
// become "not valid JSON:", and the line is cut at 400 characters.
std::string printableMessage(const std::string& message);

// The one line for a failed item, already prefixed with "sylva: error: ". `files` are the item's
// input paths (first one is the fallback subject).
std::string itemErrorLine(const std::vector<std::filesystem::path>& files, const std::exception& e);
// Prints the line to stderr and marks the run as having skipped items; returns the message after
// "sylva: error: " for the report.
std::string reportItemError(Context& ctx, const std::vector<std::filesystem::path>& files,
                            const std::exception& e);

// Progress on stderr after each item, unless --quiet; prefixed with ctx.progressLabel when a
// command runs several stages ("demo [3/6] detect + eval sun/mndvi: ").
// - Not a terminal (logs, pipes, CI): one plain line per item,
//   "[12/40] 005 ... 23.1 items/s, ETA 1 s" (no ETA on the last item).
// - A terminal (stderr is a TTY and TERM is not "dumb"): one line redrawn in place with a bar,
//   "[#########...........] 12/40  30%  005  23.1 items/s  ETA 0:01", cut to the terminal's
//   width; a newline after the last item. Output from elsewhere (item errors) starts its own line.
// ETA = remaining items / the mean rate so far.
class Progress {
 public:
  Progress(std::size_t total, const Context& ctx, std::string what = "items");
  void step(const std::string& id);
  double elapsedSeconds() const;

 private:
  std::size_t total_;
  std::size_t done_ = 0;
  bool quiet_;
  std::string what_;
  std::string label_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
};

// "12 s", "3:07", "1:02:03": a duration for progress lines (negative or non-finite: "?").
std::string etaText(double seconds);

// Wall time in milliseconds since `start`.
double millisecondsSince(std::chrono::steady_clock::time_point start);

}  // namespace sylva::cli
