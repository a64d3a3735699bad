// Running the built `sylva` binary from tests, as a user would: capture exit code, stdout and
// stderr, and make small multispectral inputs in a per-test temporary folder.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <thread>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_data.hpp"

namespace sylva::test {

struct CliResult {
  int code = -1;
  std::string out;
  std::string err;
  // stderr lines starting with "sylva: error: ".
  std::vector<std::string> errorLines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("sylva: error: ", 0) == 0) lines.push_back(line);
    return lines;
  }
};

inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline nlohmann::json readJson(const std::filesystem::path& p) { return nlohmann::json::parse(readText(p)); }

inline std::string shellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A fresh folder under the system temp dir, removed when the fixture ends.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("sylva_cli_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
            std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }
  const std::filesystem::path& dir() const { return dir_; }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Runs `sylva <args...>` (each argument quoted) with `cwd` as working directory.
  CliResult run(const std::vector<std::string>& args, const std::filesystem::path& cwd = {}) const {
    std::string cmd;
    if (!cwd.empty()) cmd += "cd " + shellQuote(cwd.string()) + " && ";
    cmd += shellQuote(cliPath().string());
    for (const std::string& a : args) cmd += " " + shellQuote(a);
    const std::filesystem::path out = dir_ / ".stdout", err = dir_ / ".stderr";
    cmd += " >" + shellQuote(out.string()) + " 2>" + shellQuote(err.string());
    CliResult r;
    const int status = std::system(cmd.c_str());
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = readText(out);
    r.err = readText(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
  }

  // Files in `folder` whose names start with `prefix` (temporaries included: ".x.tmp-...").
  static std::vector<std::string> filesStartingWith(const std::filesystem::path& folder, const std::string& prefix) {
    std::vector<std::string> names;
    if (!std::filesystem::exists(folder)) return names;
    for (const auto& e : std::filesystem::directory_iterator(folder)) {
      const std::string n = e.path().filename().string();
      if (n.rfind(prefix, 0) == 0 || n.find(".tmp-") != std::string::npos) names.push_back(n);
    }
    return names;
  }

  // An RGB file plus an NIR file (8-bit): the left half is vegetation (red 40, green 120, nir 200:
  // NDVI 2/3), the right half soil (red 100, green 90, nir 110: NDVI 1/21). Returns {rgb, nir}.
  std::vector<std::string> writeRgbNir(const std::string& stem, cv::Size size = {16, 12}) const {
    cv::Mat rgb(size, CV_8UC3, cv::Scalar(0, 0, 0)), nir(size, CV_8UC1, cv::Scalar(0));
    const int half = size.width / 2;
    rgb.colRange(0, half).setTo(cv::Scalar(30, 120, 40));  // BGR
    nir.colRange(0, half).setTo(200);
    rgb.colRange(half, size.width).setTo(cv::Scalar(80, 90, 100));
    nir.colRange(half, size.width).setTo(110);
    const std::string rgbPath = path(stem + "_rgb.png"), nirPath = path(stem + "_nir.png");
    EXPECT_TRUE(cv::imwrite(rgbPath, rgb));
    EXPECT_TRUE(cv::imwrite(nirPath, nir));
    return {rgbPath, nirPath};
  }

  // Truth for writeRgbNir: 255 on the left half.
  std::string writeTruth(const std::string& stem, cv::Size size = {16, 12}) const {
    cv::Mat t(size, CV_8UC1, cv::Scalar(0));
    t.colRange(0, size.width / 2).setTo(255);
    const std::string p = path(stem + "_truth.png");
    EXPECT_TRUE(cv::imwrite(p, t));
    return p;
  }

  // Items "a" (group good) and "b" (group shadow), both writeRgbNir + writeTruth, in set.csv.
  // Returns the dataset spec "csv:<dir>/set.csv".
  std::string writeTwoItemDataset() const {
    for (const std::string id : {"a", "b"}) {
      writeRgbNir(id);
      writeTruth(id);
    }
    std::ofstream(path("set.csv")) << "id,layout,files,truth,truth_encoding,group\n"
                                   << "a,rgb+nir,a_rgb.png;a_nir.png,a_truth.png,veg=255,good\n"
                                   << "b,rgb+nir,b_rgb.png;b_nir.png,b_truth.png,veg=255,shadow\n";
    return "csv:" + path("set.csv");
  }

  // A tiny Oakland-format cloud in dir()/oak/<name>: ground grid (1202 surface), two poles (1103
  // linear), a foliage blob (1300 scatter); 9190 points.
  void writeOakland(const std::string& name, unsigned seed) const {
    std::filesystem::create_directories(dir_ / "oak");
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.004f);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::ofstream o(dir_ / "oak" / name);
    o << "#File format: x y z label_id confidence\n#  1202 -- ground\n#  1103 -- utility_pole\n#  1300 -- foliage\n";
    for (int i = 0; i < 80; ++i)
      for (int j = 0; j < 80; ++j) o << -2 + 0.05 * i + noise(rng) << ' ' << -2 + 0.05 * j << ' ' << noise(rng) << " 1202 2\n";
    for (float px : {1.0f, -1.0f})
      for (int k = 5; k < 150; ++k) o << px + noise(rng) << ' ' << 1.0 + noise(rng) << ' ' << 0.02 * k << " 1103 2\n";
    for (int k = 0; k < 2500; ++k) o << -1.5 + u(rng) << ' ' << -1.5 + u(rng) << ' ' << 1.5 + u(rng) << " 1300 2\n";
  }

  // Starts `sylva <args...>` in the background (stdout discarded, stderr to dir()/.bg_stderr);
  // returns its pid.
  pid_t spawn(const std::vector<std::string>& args) const {
    const std::string errPath = (dir_ / ".bg_stderr").string();
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int nul = ::open("/dev/null", O_WRONLY);
      ::dup2(nul, 1);
      ::dup2(err, 2);
      std::vector<std::string> all = {cliPath().string()};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (std::string& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    return pid;
  }
  // Waits for the process; its exit code and stderr.
  CliResult wait(pid_t pid) const {
    int status = 0;
    ::waitpid(pid, &status, 0);
    CliResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.err = readText(dir_ / ".bg_stderr");
    return r;
  }
  // Waits (up to a generous deadline; not a timing assertion) until `file` exists.
  static bool waitForFile(const std::filesystem::path& file) {
    for (int i = 0; i < 6000; ++i) {
      if (std::filesystem::exists(file)) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

 private:
  std::filesystem::path dir_;
};

}  // namespace sylva::test
