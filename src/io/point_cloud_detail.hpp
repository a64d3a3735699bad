// Internal helpers shared by the point-cloud readers and writers (not installed, not public API):
// whole-file reads, scalar types as PLY and PCD name them, byte-order aware loads, ASCII number
// parsing, and the value checks that keep a hostile file from reaching undefined behaviour
// (float-to-integer casts of NaN or huge values).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "sylva/core/point_cloud.hpp"

namespace sylva::io::detail {

// The whole file as bytes; sylva::Error(path, "cannot open ...") when it cannot be read.
std::string readFileBytes(const std::filesystem::path& path);

// "truncated: expected <bytes> bytes for <points> points, found <found>".
std::string truncatedProblem(std::uint64_t expectedBytes, std::uint64_t points,
                             std::uint64_t found);

enum class Scalar { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };

std::size_t scalarSize(Scalar s) noexcept;
bool scalarIsInteger(Scalar s) noexcept;

// Loads one scalar at p (scalarSize(s) readable bytes) as double.
double loadScalar(const char* p, Scalar s, bool bigEndian) noexcept;

// double -> float without undefined behaviour: values beyond float's range become +-inf.
float toFloat(double v) noexcept;

// A label value must be an integer in [0, 2^32); false otherwise (NaN, negative, fractional).
bool toLabel(double v, std::uint32_t& out) noexcept;

// Parses a whole token as a number (from_chars; "nan"/"inf" accepted for floats).
bool parseDouble(std::string_view token, double& out) noexcept;
bool parseUint64(std::string_view token, std::uint64_t& out) noexcept;

// Splits off the next whitespace-separated token of `rest` (advancing it); empty when none left.
std::string_view nextToken(std::string_view& rest) noexcept;

// Next line of `text` starting at `pos` (without '\n' or '\r'), advancing pos past the newline.
std::string_view nextLine(std::string_view text, std::size_t& pos) noexcept;


// What a PLY property / PCD field holds. Names (lower-cased): x, y, z; intensity, reflectance,
// scalar_intensity; label, class, scalar_label.
enum Role { kNone, kX, kY, kZ, kIntensity, kLabel };
Role roleFromName(const std::string& lowerName) noexcept;

// Fills a PointCloud of n points value by value; labels are checked (toLabel) and a bad one throws
// sylva::Error(subject, "point <i>: label is not a non-negative integer").
class CloudBuilder {
 public:
  CloudBuilder(std::string subject, std::size_t n, bool intensity, bool labels);
  void put(std::size_t i, Role r, double v);
  PointCloud& cloud() noexcept { return cloud_; }

 private:
  std::string subject_;
  PointCloud cloud_;
};

void storeLe32(char* out, std::uint32_t v) noexcept;
void storeLeFloat(char* out, float v) noexcept;

}  // namespace sylva::io::detail
