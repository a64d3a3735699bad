// `sylva` as a program: version, help of every command, usage errors.
#include "cli_support.hpp"
#include "sylva/version.hpp"

namespace sylva::test {
namespace {

using CliBasic = CliTest;

TEST_F(CliBasic, PrintsVersion) {
  const CliResult r = run({"--version"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(std::string("sylva ") + kVersion), std::string::npos) << r.out;
}

TEST_F(CliBasic, EveryCommandHasHelpWithExamples) {
  const std::vector<std::vector<std::string>> commands = {
      {}, {"index"}, {"detect", "vegetation"}, {"eval", "vegetation"}, {"synth"}, {"demo"}};
  for (std::vector<std::string> args : commands) {
    const std::string name = args.empty() ? "sylva" : args.front();
    args.push_back("--help");
    const CliResult r = run(args);
    EXPECT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_NE(r.out.find("Example"), std::string::npos) << name << ":\n" << r.out;
    EXPECT_NE(r.out.find(args.size() == 1 ? "demo" : "--out"), std::string::npos) << name << ":\n" << r.out;
  }
  // Reading commands list the known layouts and indices in their help.
  const CliResult index = run({"index", "--help"});
  EXPECT_NE(index.out.find("rgb+nir"), std::string::npos) << index.out;
  EXPECT_NE(index.out.find("mndvi"), std::string::npos) << index.out;
}

TEST_F(CliBasic, UsageErrorsAreOneLineAndNonZero) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{}, {"frobnicate"}, {"detect"}, {"detect", "vegetation"},
        {"eval", "vegetation", "--dataset", "cwfid:x"}}) {
    const CliResult r = run(args);
    EXPECT_NE(r.code, 0);
    EXPECT_EQ(r.errorLines().size(), 1u) << r.err;
  }
}

TEST_F(CliBasic, BadOptionValuesNameTheOption) {
  const auto files = writeRgbNir("a");
  struct Case {
    std::vector<std::string> args;
    std::string option;
  };
  const std::vector<Case> cases = {
      {{"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--threshold", "abc",
        "--out", path("o1")},
       "--threshold"},
      {{"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--index", "bogus",
        "--out", path("o2")},
       "--index"},
      {{"detect", "vegetation", "--input", files[0], files[1], "--layout", "rgb+nir", "--method", "magic",
        "--out", path("o3")},
       "--method"},
      {{"detect", "vegetation", "--input", files[0], "--layout", "rgb+nir", "--out", path("o4")}, "--input"},
      {{"synth", "--out", path("s1"), "--size", "0x10"}, "--size"},
      {{"synth", "--out", path("s2"), "--lighting", "moonlight"}, "--lighting"},
      {{"synth", "--out", path("s3"), "--count", "0"}, "--count"},
  };
  for (const Case& c : cases) {
    const CliResult r = run(c.args);
    EXPECT_NE(r.code, 0) << c.option;
    const auto lines = r.errorLines();
    ASSERT_EQ(lines.size(), 1u) << c.option << ": " << r.err;
    EXPECT_NE(lines[0].find(c.option), std::string::npos) << lines[0];
  }
  EXPECT_FALSE(std::filesystem::exists(path("o1")));
  EXPECT_FALSE(std::filesystem::exists(path("s1")));
}

}  // namespace
}  // namespace sylva::test
