// Hostile inputs (issue 21 part 2): files whose headers lie about their size, decompression bombs,
// negative or overflowing sizes, label files that do not match their cloud, NaN / Inf floods and
// an oversized manifest. Each must be refused with one error line naming the file — and the
// process's peak memory must stay within a fixed margin of what the same command needs for a tiny
// valid input, however large the claim. The margin (kExtraRssBound) is the documented bound
// (docs/robustness.md): readers size their buffers from the bytes a file really holds, never
// from the count it claims.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace sylva::test {
namespace {

namespace fs = std::filesystem;

// Peak-RSS margin over the same command on a tiny valid input. 64 MiB is far below what any of the
// claims would take if believed (the smallest claim here is 300 MB of pixels).
constexpr long kExtraRssBoundKiB = 64 * 1024;

struct MeasuredRun {
  CliResult result;
  long peakRssKiB = 0;  // ru_maxrss of the sylva process alone
};

class HostileInput : public CliTest {
 protected:
  // Runs sylva as a direct child (no shell in between, so wait4's usage is sylva's own).
  MeasuredRun measure(const std::vector<std::string>& args) const {
    const pid_t pid = spawn(args);
    int status = 0;
    rusage usage{};
    ::wait4(pid, &status, 0, &usage);
    MeasuredRun m;
    m.result.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    m.result.err = readText(dir() / ".bg_stderr");
    m.peakRssKiB = usage.ru_maxrss;
    return m;
  }

  // The command on `hostile` fails with one error line naming `named` (default: the file), and
  // peaks within kExtraRssBoundKiB of the same command on `valid`.
  void expectRefusedWithinBound(const std::vector<std::string>& validArgs, const std::vector<std::string>& hostileArgs,
                                const std::string& named, const std::string& problem) const {
    const MeasuredRun base = measure(validArgs);
    ASSERT_EQ(base.result.code, 0) << base.result.err;
    const MeasuredRun bad = measure(hostileArgs);
    EXPECT_EQ(bad.result.code, 1) << bad.result.err;
    const std::vector<std::string> lines = bad.result.errorLines();
    ASSERT_EQ(lines.size(), 1u) << bad.result.err;
    EXPECT_NE(lines[0].find(named), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find(problem), std::string::npos) << lines[0];
    EXPECT_LE(bad.peakRssKiB, base.peakRssKiB + kExtraRssBoundKiB)
        << "valid input peaked at " << base.peakRssKiB << " KiB, hostile at " << bad.peakRssKiB << " KiB";
  }

  // A binary little-endian PLY with float x y z whose header says `claimed` vertices and whose
  // body holds `held` of them.
  std::string writePly(const std::string& name, const std::string& claimed, int held, float value = 0.5f) const {
    std::ofstream o(path(name), std::ios::binary);
    o << "ply\nformat binary_little_endian 1.0\nelement vertex " << claimed
      << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (int i = 0; i < held; ++i) {
      const std::array<float, 3> p = {value + 0.01f * static_cast<float>(i % 100), value + 0.01f * static_cast<float>(i / 100),
                                      0.0f};
      o.write(reinterpret_cast<const char*>(p.data()), sizeof p);
    }
    return path(name);
  }

  std::string writePcd(const std::string& name, const std::string& width, const std::string& height,
                       const std::string& points, const std::string& data, int held) const {
    std::ofstream o(path(name), std::ios::binary);
    o << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << width << "\nHEIGHT "
      << height << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << points << "\nDATA " << data << "\n";
    for (int i = 0; i < held; ++i) {
      const std::array<float, 3> p = {1.0f, 2.0f, 0.1f * static_cast<float>(i)};
      if (data == "ascii")
        o << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
      else
        o.write(reinterpret_cast<const char*>(p.data()), sizeof p);
    }
    return path(name);
  }

  std::vector<std::string> mapArgs(const std::string& cloud, const std::string& out,
                                   const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> a = {"-q", "map", "--cloud", cloud, "--resolution", "0.5", "--length", "10", "--out", path(out)};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  }
};

TEST_F(HostileInput, PlyClaimingATrillionPoints) {
  const std::string valid = writePly("valid.ply", "400", 400);
  const std::string bomb = writePly("bomb.ply", "1000000000000", 400);
  expectRefusedWithinBound(mapArgs(valid, "a"), mapArgs(bomb, "b"), "bomb.ply", "truncated");
}

TEST_F(HostileInput, PlyWithNegativeOrOverflowingCounts) {
  const std::string valid = writePly("valid.ply", "400", 400);
  const std::string negative = writePly("negative.ply", "-5", 400);
  expectRefusedWithinBound(mapArgs(valid, "a"), mapArgs(negative, "b"), "negative.ply", "element");
  const std::string overflow = writePly("overflow.ply", "99999999999999999999999", 400);
  expectRefusedWithinBound(mapArgs(valid, "c"), mapArgs(overflow, "d"), "overflow.ply", "element");
}

TEST_F(HostileInput, PcdClaimingATrillionPoints) {
  const std::string valid = writePcd("valid.pcd", "50", "1", "50", "binary", 50);
  const std::string binary = writePcd("binary.pcd", "1000000000000", "1", "1000000000000", "binary", 50);
  expectRefusedWithinBound(mapArgs(valid, "a"), mapArgs(binary, "b"), "binary.pcd", "truncated");
  // ASCII data: the count cannot be checked against the size up front, so the reader must not
  // reserve what the header claims.
  const std::string ascii = writePcd("ascii.pcd", "1000000000000", "1", "1000000000000", "ascii", 50);
  expectRefusedWithinBound(mapArgs(valid, "c"), mapArgs(ascii, "d"), "ascii.pcd", "");
  const std::string product = writePcd("product.pcd", "4294967296", "4294967296", "1", "binary", 50);
  expectRefusedWithinBound(mapArgs(valid, "e"), mapArgs(product, "f"), "product.pcd", "WIDTH");
}

TEST_F(HostileInput, LabelFileLongerOrShorterThanItsCloud) {
  const std::string cloud = writePly("cloud.ply", "400", 400);
  const auto writeLabels = [&](const std::string& name, std::size_t count) {
    std::vector<std::uint32_t> labels(count, 0);
    std::ofstream(path(name), std::ios::binary)
        .write(reinterpret_cast<const char*>(labels.data()), static_cast<std::streamsize>(count * 4));
    return path(name);
  };
  const std::vector<std::string> classes = {"--classes", "ground"};
  std::vector<std::string> validExtra = {"--labels", writeLabels("ok.label", 400)};
  validExtra.insert(validExtra.end(), classes.begin(), classes.end());
  for (const auto& [name, count] : {std::pair<std::string, std::size_t>{"short.label", 399}, {"long.label", 4000000}}) {
    std::vector<std::string> extra = {"--labels", writeLabels(name, count)};
    extra.insert(extra.end(), classes.begin(), classes.end());
    expectRefusedWithinBound(mapArgs(cloud, "ok_" + name, validExtra), mapArgs(cloud, "bad_" + name, extra), name, "");
  }
}

TEST_F(HostileInput, NanAndInfFloodsAreRefusedOrSkipped) {
  // 200 000 points, every coordinate NaN or ±Inf: no position exists, so there is nothing to map.
  const std::string valid = writePly("valid.ply", "400", 400);
  {
    std::ofstream o(path("flood.ply"), std::ios::binary);
    o << "ply\nformat binary_little_endian 1.0\nelement vertex 200000\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n";
    const float bad[3] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()};
    for (int i = 0; i < 200000; ++i) {
      const std::array<float, 3> p = {bad[i % 3], bad[(i + 1) % 3], bad[(i + 2) % 3]};
      o.write(reinterpret_cast<const char*>(p.data()), sizeof p);
    }
  }
  expectRefusedWithinBound(mapArgs(valid, "a"), mapArgs(path("flood.ply"), "b"), "flood.ply", "finite x, y, z");
}

// A PNG file with a valid signature, IHDR and CRCs whose pixels come from `idat` (a zlib stream).
std::string pngBytes(std::uint32_t width, std::uint32_t height, const std::string& idat, char colourType = 2) {
  const auto be32 = [](std::uint32_t v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                       static_cast<char>(v)};
  };
  const auto chunk = [&](const std::string& type, const std::string& data) {
    const std::string body = type + data;
    const auto crc = static_cast<std::uint32_t>(
        ::crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size())));
    return be32(static_cast<std::uint32_t>(data.size())) + body + be32(crc);
  };
  // 8-bit, colour type 2 (RGB) or 0 (grey), no interlace.
  const std::string ihdr = be32(width) + be32(height) + std::string{8, colourType, 0, 0, 0};
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", idat) + chunk("IEND", "");
}

// The zlib stream of `rows` all-zero scanlines of `rowBytes` (filter byte included), compressed
// as hard as deflate can: a real decompression bomb, streamed so the test never holds it decoded.
std::string zeroRowsDeflated(std::size_t rowBytes, std::size_t rows) {
  z_stream z{};
  EXPECT_EQ(::deflateInit(&z, 9), Z_OK);
  const std::vector<unsigned char> row(rowBytes, 0);
  std::string out;
  std::vector<unsigned char> buffer(1 << 16);
  for (std::size_t r = 0; r <= rows; ++r) {
    const bool last = r == rows;
    z.next_in = const_cast<Bytef*>(row.data());
    z.avail_in = last ? 0 : static_cast<uInt>(row.size());
    do {
      z.next_out = buffer.data();
      z.avail_out = static_cast<uInt>(buffer.size());
      ::deflate(&z, last ? Z_FINISH : Z_NO_FLUSH);
      out.append(reinterpret_cast<const char*>(buffer.data()), buffer.size() - z.avail_out);
    } while (z.avail_out == 0);
  }
  ::deflateEnd(&z);
  return out;
}

TEST_F(HostileInput, PngDecompressionBombs) {
  const std::vector<std::string> valid = writeRgbNir("valid");
  const auto indexArgs = [&](const std::string& image, const std::string& out) {
    return std::vector<std::string>{"-q", "index", "--input", image, "--layout", "rgb", "--index", "exg", "--out", path(out)};
  };
  // 100 000 x 100 000 pixels claimed, a few bytes of data: refused from the header alone.
  std::ofstream(path("huge.png"), std::ios::binary) << pngBytes(100000, 100000, zeroRowsDeflated(16, 2));
  expectRefusedWithinBound(indexArgs(valid[0], "a"), indexArgs(path("huge.png"), "b"), "huge.png", "pixels");
  // 17 000 x 17 000 grey (289 MB of pixels) from 280 KB of a genuine maximal-ratio deflate stream.
  std::ofstream(path("bomb.png"), std::ios::binary)
      << pngBytes(17000, 17000, zeroRowsDeflated(1 + 17000, 17000), 0);
  expectRefusedWithinBound(indexArgs(valid[0], "c"), indexArgs(path("bomb.png"), "d"), "bomb.png", "pixels");
  // 10 000 x 10 000 RGB (300 MB, under the pixel limit) from a 20-byte stream: more than deflate
  // can give, so the file is corrupt.
  std::ofstream(path("liar.png"), std::ios::binary) << pngBytes(10000, 10000, zeroRowsDeflated(16, 1));
  expectRefusedWithinBound(indexArgs(valid[0], "e"), indexArgs(path("liar.png"), "f"), "liar.png", "deflate");
}

TEST_F(HostileInput, JpegClaimingAHugeFrame) {
  const std::vector<std::string> valid = writeRgbNir("valid");
  // SOI, a baseline frame header (SOF0) of 60 000 x 60 000 with 3 components, EOI: no data at all.
  const std::string sof = std::string("\xff\xc0\x00\x11\x08\xea\x60\xea\x60\x03", 10) +
                          std::string("\x01\x11\x00\x02\x11\x00\x03\x11\x00", 9);
  std::ofstream(path("huge.jpg"), std::ios::binary) << std::string("\xff\xd8", 2) << sof << std::string("\xff\xd9", 2);
  const auto indexArgs = [&](const std::string& image, const std::string& out) {
    return std::vector<std::string>{"-q", "index", "--input", image, "--layout", "rgb", "--index", "exg", "--out", path(out)};
  };
  expectRefusedWithinBound(indexArgs(valid[0], "a"), indexArgs(path("huge.jpg"), "b"), "huge.jpg", "pixels");
}

TEST_F(HostileInput, ManifestOfTwoGigabytes) {
  const std::vector<std::string> valid = writeRgbNir("a");
  std::ofstream(path("ok.csv")) << "id,layout,files\na,rgb+nir,a_rgb.png;a_nir.png\n";
  // One 2 GiB line: a sparse file, so the test costs no disk.
  {
    std::ofstream o(path("huge.csv"), std::ios::binary);
    o << "id,layout,files\na,rgb+nir,";
  }
  fs::resize_file(path("huge.csv"), std::uintmax_t{2} << 30);
  const auto detectArgs = [&](const std::string& manifest, const std::string& out) {
    return std::vector<std::string>{"-q", "detect", "vegetation", "--dataset", "csv:" + manifest, "--method", "index",
                                    "--index", "ndvi", "--threshold", "0.3", "--out", path(out)};
  };
  expectRefusedWithinBound(detectArgs(path("ok.csv"), "a"), detectArgs(path("huge.csv"), "b"), "huge.csv", "limit");
}

}  // namespace
}  // namespace sylva::test
