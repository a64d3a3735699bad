// A write that fails half-way — a full disk or a quota, simulated with a file-size limit
// (RLIMIT_FSIZE via the shell's `ulimit -f`) — is one clean error line for the item, and leaves
// neither a temporary nor a truncated product nor the item's other products behind.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;
using FileSizeLimit = CliTest;

TEST_F(FileSizeLimit, AFailedWriteIsOneErrorLineAndNoPartialFile) {
  // 640 x 480: the float score TIFF is 1.2 MB, far over the 64 KB limit; the mask PNG is not.
  const std::vector<std::string> a = writeRgbNir("a", {640, 480});
  std::string cmd = "bash -c 'ulimit -f 64 && exec \"$0\" \"$@\"' " + shellQuote(cliPath().string());
  for (const std::string& arg : {std::string("detect"), std::string("vegetation"), std::string("--input"), a[0], a[1],
                                 std::string("--layout"), std::string("rgb+nir"), std::string("--out"), path("out")})
    cmd += " " + shellQuote(arg);
  cmd += " >" + shellQuote(path("stdout.txt")) + " 2>" + shellQuote(path("stderr.txt"));
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << "killed by a signal (SIGXFSZ not ignored?)";
  EXPECT_NE(WEXITSTATUS(status), 0);
  const std::string err = readText(path("stderr.txt"));
  std::vector<std::string> errors;
  for (std::size_t p = err.find("sylva: error: "); p != std::string::npos; p = err.find("sylva: error: ", p + 1))
    errors.push_back(err.substr(p, err.find('\n', p) - p));
  ASSERT_EQ(errors.size(), 1u) << err;
  EXPECT_NE(errors[0].find("a_score.tiff"), std::string::npos) << errors[0];
  EXPECT_NE(errors[0].find("File too large"), std::string::npos) << errors[0];
  // Nothing of the item is left: no temporary, no truncated score, no mask without its score.
  EXPECT_TRUE(filesStartingWith(dir() / "out", "a_").empty());
  EXPECT_TRUE(filesStartingWith(dir() / "out", ".").empty());
}

}  // namespace
}  // namespace sylva::test
