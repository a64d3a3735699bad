// `sylva bench features`, run as a user would: JSON keys and values on a small unorganised PLY and
// an organised PCD, and clean error lines + exit code 1 on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace {

using sylva::test::CliTest;

class BenchFeaturesCli : public CliTest {
 protected:
  // A 2 x 2 m noisy plane (1500 points) plus a vertical pole (300 points), ascii PLY.
  std::string writePly() const {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 2.0f);
    std::normal_distribution<float> g(0.0f, 0.005f);
    const std::string p = path("cloud.ply");
    std::ofstream f(p);
    f << "ply\nformat ascii 1.0\nelement vertex 1800\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n";
    for (int i = 0; i < 1500; ++i) f << u(rng) << ' ' << u(rng) << ' ' << g(rng) << '\n';
    for (int i = 0; i < 300; ++i) f << 1.0f + g(rng) << ' ' << 1.0f + g(rng) << ' ' << 0.01f * i << '\n';
    return p;
  }
  // An organised 8 x 32 ascii PCD of a tilted plane with two missing returns (NaN).
  std::string writePcd() const {
    const std::string p = path("scan.pcd");
    std::ofstream f(p);
    f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 32\n"
         "HEIGHT 8\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 256\nDATA ascii\n";
    for (int r = 0; r < 8; ++r)
      for (int c = 0; c < 32; ++c) {
        if ((r == 3 && c == 5) || (r == 6 && c == 20)) {
          f << "nan nan nan\n";
          continue;
        }
        const float x = 0.1f * c, y = 0.1f * r + 0.003f * ((r * 7 + c * 3) % 5);
        f << x << ' ' << y << ' ' << 0.2f * x + 0.1f * y << '\n';
      }
    return p;
  }
};

TEST_F(BenchFeaturesCli, RadiusJsonHasTheKeysAndAgreesWithTheReference) {
  const auto r = run({"bench", "features", "--input", writePly(), "--radii", "0.2,0.35", "--repeat", "1",
                      "--threads", "1", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("stage"), "features");
  EXPECT_EQ(j.at("neighbourhood"), "radius");
  EXPECT_EQ(j.at("points"), 1800);
  EXPECT_EQ(j.at("threads"), 1);
  EXPECT_GT(j.at("median_ms").get<double>(), 0.0);
  EXPECT_GT(j.at("points_per_s").get<double>(), 0.0);
  EXPECT_GT(j.at("points_per_cpu_s").get<double>(), 0.0);
  EXPECT_FALSE(j.at("reference").at("name").get<std::string>().empty());
  EXPECT_GT(j.at("reference").at("median_ms").get<double>(), 0.0);
  ASSERT_EQ(j.at("radii").size(), 2u);
  ASSERT_EQ(j.at("agreement").size(), 2u);
  for (const auto& a : j.at("agreement")) {
    EXPECT_EQ(a.at("count_mismatches"), 0);
    EXPECT_EQ(a.at("nan_mismatches"), 0);
    EXPECT_TRUE(a.at("counters_equal").get<bool>());
    EXPECT_LT(a.at("max_eigen_diff_of_lambda0").get<double>(), 1e-6);
    EXPECT_GT(a.at("compared").get<int>(), 1500);
  }
}

TEST_F(BenchFeaturesCli, OrganisedCloudTimesGridWindows) {
  const auto r = run({"bench", "features", "--input", writePcd(), "--window", "1x2", "--repeat", "2",
                      "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("neighbourhood"), "grid_window");
  EXPECT_EQ(j.at("width"), 32);
  EXPECT_EQ(j.at("height"), 8);
  EXPECT_EQ(j.at("points"), 256);
  EXPECT_EQ(j.at("threads"), 2);  // the default: the 2-thread budget
  const auto& a = j.at("agreement").at(0);
  EXPECT_EQ(a.at("invalid"), 2);
  EXPECT_EQ(a.at("count_mismatches"), 0);
  EXPECT_LT(a.at("max_eigen_diff_of_lambda0").get<double>(), 1e-6);
}

TEST_F(BenchFeaturesCli, MissingInputIsOneErrorLineAndExitCode1) {
  const std::string missing = path("no_such_cloud.ply");
  const auto r = run({"bench", "features", "--input", missing, "--json"});
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  const auto lines = r.errorLines();
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_NE(lines[0].find("no_such_cloud.ply"), std::string::npos) << lines[0];
}

TEST_F(BenchFeaturesCli, BadRadiiAndUnknownExtensionAreRejected) {
  const std::string ply = writePly();
  auto r = run({"bench", "features", "--input", ply, "--radii", "0.3,-1"});
  EXPECT_EQ(r.code, 64);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("--radii"), std::string::npos) << r.err;

  std::ofstream(path("cloud.txt")) << "1 2 3\n";
  r = run({"bench", "features", "--input", path("cloud.txt")});
  EXPECT_EQ(r.code, 1);
  ASSERT_EQ(r.errorLines().size(), 1u) << r.err;
  EXPECT_NE(r.errorLines()[0].find("cloud.txt"), std::string::npos) << r.err;
}

}  // namespace
