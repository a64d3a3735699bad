// Every example in every `--help` runs as written: from a working folder whose ../shared/data is
// the shared datasets, after `sylva demo --out demo-out` (the first example of `sylva --help`).
// Examples are read from the help text (lines "  sylva ..." after "Example"; a trailing "\" joins
// the next line), run in the order of the commands below (later examples use earlier outputs,
// e.g. classify uses the model train structure wrote), each distinct command line once.
#include <set>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using HelpExamples = CliTest;

std::vector<std::string> examplesOf(const std::string& help) {
  std::vector<std::string> out;
  std::istringstream in(help);
  bool inExamples = false;
  std::string pending;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Example", 0) == 0) {
      inExamples = true;
      continue;
    }
    if (!inExamples) continue;
    const auto first = line.find_first_not_of(' ');
    if (first == std::string::npos) {
      inExamples = false;
      continue;
    }
    std::string text = line.substr(first);
    const bool continues = !text.empty() && text.back() == '\\';
    if (continues) text.pop_back();
    if (pending.empty() && text.rfind("sylva ", 0) != 0) continue;
    pending += (pending.empty() ? "" : " ") + text;
    if (!continues) {
      // One space between words, as a shell would see them.
      std::istringstream words(pending);
      std::string joined;
      for (std::string w; words >> w;) joined += (joined.empty() ? "" : " ") + w;
      out.push_back(joined);
      pending.clear();
    }
  }
  return out;
}

TEST_F(HelpExamples, EveryHelpExampleRunsAsWritten) {
#ifdef __SANITIZE_ADDRESS__
  // Minutes of real-data runs (Oakland training and classification dominate); the Release pass of
  // CI runs it, the sanitizer pass would only repeat the same command lines several times slower.
  GTEST_SKIP() << "runs in the Release build";
#endif
  SYLVA_REQUIRE_DATA("cwfid");
  SYLVA_REQUIRE_DATA("oakland");
  SYLVA_REQUIRE_DATA("rellis3d-example");
  SYLVA_REQUIRE_DATA("middlebury-cones");
  SYLVA_REQUIRE_DATA("middlebury-stereo");
  // dir()/shared/data -> the datasets; examples run in dir()/work.
  fs::create_directories(dir() / "shared");
  fs::create_directory_symlink(fs::absolute(dataDir()), dir() / "shared" / "data");
  const fs::path work = dir() / "work";
  fs::create_directories(work);

  const std::vector<std::string> commands = {
      "", "synth", "synth scene", "train fusion", "dataset info", "relight", "index", "detect", "detect vegetation", "eval vegetation", "segment", "features",
      "features color", "features texture", "train spreading", "train structure", "train", "classify cloud",
      "classify", "eval cloud", "eval", "bench", "bench segment", "bench texture", "bench features",
      "bench spreading", "bench structure", "project", "map", "depth", "depth correct", "eval depth", "bench depth",
      "bench fusion", "train multicam", "bench multicam", "passable", "bench passable", "report", "train terrain",
      "classify terrain", "eval terrain", "bench terrain"};
  std::set<std::string> done;
  std::size_t ran = 0;
  for (const std::string& command : commands) {
    std::vector<std::string> args;
    std::istringstream words(command);
    for (std::string w; words >> w;) args.push_back(w);
    args.emplace_back("--help");
    const CliResult help = run(args);
    ASSERT_EQ(help.code, 0) << command;
    const std::vector<std::string> examples = examplesOf(help.out);
    EXPECT_FALSE(examples.empty()) << "`sylva " << command << " --help` shows no example";
    for (const std::string& example : examples) {
      if (!done.insert(example).second) continue;
      SCOPED_TRACE(example);
      const std::string shell = "cd " + shellQuote(work.string()) + " && " + shellQuote(cliPath().string()) +
                                example.substr(5) + " -q >/dev/null 2>" + shellQuote((dir() / ".ex_err").string());
      const int status = std::system(shell.c_str());
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
          << "`sylva " << command << " --help` example failed: " << example << "\n"
          << readText(dir() / ".ex_err");
      ++ran;
    }
  }
  EXPECT_GT(ran, 30u);
}

}  // namespace
}  // namespace sylva::test
