// readImageFile (band_layout.hpp): the checks a file must pass before OpenCV decodes it.
//
// Decoders allocate the whole frame from the size the header claims, so a small file can demand
// gigabytes (a decompression bomb) or lie about sizes it does not hold. Before decoding:
// - PNG: the chunk structure (every chunk inside the file, valid CRCs, IHDR first, IEND reached
//   after IDAT — libpng through OpenCV only *warns* about a truncated stream), then the claimed
//   size against two bounds: at most kMaxImagePixels pixels, and at most what deflate can expand
//   the file's compressed bytes to (1032:1, its format limit), which a genuine file always meets.
// - JPEG: the frame header (SOFn) is found and its size held to kMaxImagePixels.
// Other formats (TIFF, BMP, PNM, WebP...) are left to OpenCV's own limit of 2^30 pixels.
#include <array>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "sylva/core/error.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::io {
namespace fs = std::filesystem;

namespace {

// CRC-32 (ISO 3309, as PNG uses), slicing-by-8: about 1 GB/s, i.e. ~1.5 ms for a CWFID frame,
// small next to decoding it.
struct Crc32Tables {
  std::uint32_t t[8][256];
  constexpr Crc32Tables() : t{} {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (std::uint32_t i = 0; i < 256; ++i)
      for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xffu];
  }
};
constexpr Crc32Tables kCrc;

std::uint32_t crc32(const unsigned char* p, size_t n) {
  std::uint32_t c = 0xffffffffu;
  while (n >= 8) {
    const std::uint32_t lo = c ^ (std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 |
                                  std::uint32_t{p[2]} << 16 | std::uint32_t{p[3]} << 24);
    c = kCrc.t[7][lo & 0xffu] ^ kCrc.t[6][(lo >> 8) & 0xffu] ^ kCrc.t[5][(lo >> 16) & 0xffu] ^
        kCrc.t[4][lo >> 24] ^ kCrc.t[3][p[4]] ^ kCrc.t[2][p[5]] ^ kCrc.t[1][p[6]] ^ kCrc.t[0][p[7]];
    p += 8;
    n -= 8;
  }
  while (n--) c = kCrc.t[0][(c ^ *p++) & 0xffu] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

std::uint32_t bigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

// libpng reports a truncated stream only as a warning through OpenCV and may hand back a partly
// decoded (grey-filled) image, and on damaged data it prints its own messages to stderr. So a
// PNG's chunk structure is checked before decoding: every chunk must fit in the file, carry a
// correct CRC, start with IHDR and the stream must reach IEND after some IDAT. O(file size).
// 268 M pixels (16384 x 16384): ~30x a 4K camera frame, and at 16-bit RGBA already 2 GiB decoded.
constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 28;
// Deflate's largest expansion: a 258-byte match costs at least 2 bits, i.e. ~1032:1.
constexpr std::uint64_t kDeflateMaxRatio = 1032;

void checkPixelCount(std::uint64_t width, std::uint64_t height, const std::string& format, const std::string& subject) {
  if (width == 0 || height == 0)
    throw Error(subject, "corrupt " + format + ": header gives a size of " + std::to_string(width) + " x " +
                             std::to_string(height) + " pixels");
  if (width * height > kMaxImagePixels)
    throw Error(subject, format + " header claims " + std::to_string(width) + " x " + std::to_string(height) + " = " +
                             std::to_string(width * height) + " pixels, more than the limit of " +
                             std::to_string(kMaxImagePixels) + " (16384 x 16384); refused before decoding");
}

// What IHDR says about the decoded size (PNG spec §11.2.2).
struct PngHeader {
  std::uint32_t width = 0, height = 0;
  int bitDepth = 0, channels = 0;
};

PngHeader parseIhdr(const unsigned char* data, std::uint32_t length, const std::string& subject) {
  if (length != 13) throw Error(subject, "corrupt PNG: IHDR holds " + std::to_string(length) + " bytes, not 13");
  PngHeader h;
  h.width = bigEndian32(data);
  h.height = bigEndian32(data + 4);
  h.bitDepth = data[8];
  switch (data[9]) {
    case 0: h.channels = 1; break;  // grey
    case 2: h.channels = 3; break;  // RGB
    case 3: h.channels = 1; break;  // palette index
    case 4: h.channels = 2; break;  // grey + alpha
    case 6: h.channels = 4; break;  // RGBA
    default: throw Error(subject, "corrupt PNG: colour type " + std::to_string(data[9]) + " does not exist");
  }
  if (h.bitDepth != 1 && h.bitDepth != 2 && h.bitDepth != 4 && h.bitDepth != 8 && h.bitDepth != 16)
    throw Error(subject, "corrupt PNG: bit depth " + std::to_string(h.bitDepth) + " does not exist");
  return h;
}

// Bytes of the uncompressed (filtered) stream of a non-interlaced image: one filter byte per row
// plus the packed samples. An interlaced image's stream is a little longer (a filter byte and a
// partial byte per row of each of its 7 passes), so for it this is a lower bound — which is what
// the deflate-ratio check needs.
std::uint64_t filteredBytes(const PngHeader& h) {
  const std::uint64_t rowBits = std::uint64_t{h.width} * static_cast<std::uint64_t>(h.channels * h.bitDepth);
  return (1 + (rowBits + 7) / 8) * h.height;
}

void checkPngStructure(const std::vector<unsigned char>& bytes, const std::string& subject) {
  const size_t fileSize = bytes.size();
  size_t pos = 8;  // after the signature
  bool first = true;
  PngHeader ihdr;
  std::uint64_t compressedBytes = 0;
  while (true) {
    if (pos + 12 > fileSize)
      throw Error(subject, "truncated PNG: file ends at byte " + std::to_string(fileSize) +
                               " before the IEND chunk");
    const unsigned char* header = bytes.data() + pos;
    const std::uint32_t length = bigEndian32(header);
    std::string type(reinterpret_cast<const char*>(header + 4), 4);
    for (char& c : type)
      if (!std::isalpha(static_cast<unsigned char>(c))) c = '?';  // keep messages printable
    if (length > 0x7fffffffu)
      throw Error(subject, "corrupt PNG: chunk length out of range at byte " + std::to_string(pos));
    if (first && type != "IHDR") throw Error(subject, "corrupt PNG: first chunk is not IHDR");
    if (length + 12 > fileSize - pos)
      throw Error(subject, "truncated PNG: chunk '" + type + "' at byte " + std::to_string(pos) +
                               " needs " + std::to_string(length + 12) + " bytes, file has " +
                               std::to_string(fileSize - pos) + " left");
    if (crc32(header + 4, length + 4) != bigEndian32(header + 8 + length))
      throw Error(subject, "corrupt PNG: CRC mismatch in chunk '" + type + "' at byte " +
                               std::to_string(pos));
    if (first) {
      ihdr = parseIhdr(header + 8, length, subject);
      checkPixelCount(ihdr.width, ihdr.height, "PNG", subject);
    }
    if (type == "IDAT") compressedBytes += length;
    if (type == "IEND") {
      if (compressedBytes == 0) throw Error(subject, "corrupt PNG: no image data (IDAT) before IEND");
      // 2 bytes of zlib header and 4 of checksum are not deflate data; 64 bytes of slack for the
      // block headers of a stream split into many blocks.
      const std::uint64_t need = filteredBytes(ihdr);
      if (need > kDeflateMaxRatio * compressedBytes + 64)
        throw Error(subject, "corrupt PNG: " + std::to_string(ihdr.width) + " x " + std::to_string(ihdr.height) +
                                 " pixels need " + std::to_string(need) + " bytes, more than deflate can expand the " +
                                 std::to_string(compressedBytes) + " compressed bytes to (" +
                                 std::to_string(kDeflateMaxRatio) + ":1)");
      return;
    }
    first = false;
    pos += 12 + length;
  }
}

// The frame size of a JPEG, from its first SOFn marker segment (ITU T.81 §B.2.2); the markers
// before it are skipped by their lengths. O(header size): the entropy-coded data is never read.
void checkJpegFrame(const fs::path& path, const std::string& subject) {
  std::ifstream in(path, std::ios::binary);
  const auto byte = [&]() -> int {
    const int c = in.get();
    if (c == std::char_traits<char>::eof())
      throw Error(subject, "truncated JPEG: the file ends before the frame header (SOF)");
    return c;
  };
  in.ignore(2);  // SOI
  while (true) {
    int marker = byte();
    if (marker != 0xff) throw Error(subject, "corrupt JPEG: expected a marker before the frame header");
    while ((marker = byte()) == 0xff) {
    }
    if (marker == 0xd8 || (marker >= 0xd0 && marker <= 0xd7) || marker == 0x01) continue;  // no length
    const int length = (byte() << 8) | byte();
    if (length < 2) throw Error(subject, "corrupt JPEG: marker segment of length " + std::to_string(length));
    const bool sof = marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
    if (sof) {
      byte();  // sample precision
      const int height = (byte() << 8) | byte();
      const int width = (byte() << 8) | byte();
      // Height 0 means "given later by a DNL marker"; such files are rare and the decoder bounds
      // them by its own limit, so only a known size is checked here.
      if (height != 0) checkPixelCount(static_cast<std::uint64_t>(width), static_cast<std::uint64_t>(height), "JPEG", subject);
      return;
    }
    if (marker == 0xda || marker == 0xd9)
      throw Error(subject, "corrupt JPEG: no frame header (SOF) before the image data");
    in.ignore(length - 2);
  }
}

// Larger files are refused rather than read whole into memory (a wrong path such as a disk image
// must not exhaust memory); 1 GiB is far above any camera frame.
constexpr std::uintmax_t kMaxPngBytes = std::uintmax_t{1} << 30;

std::vector<unsigned char> readAll(const fs::path& path, std::uintmax_t size,
                                   const std::string& subject) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(subject, std::string("cannot open: ") + std::strerror(errno));
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw Error(subject, "cannot read file (it changed size while being read?)");
  return bytes;
}

}  // namespace

cv::Mat readImageFile(const fs::path& path) {
  const std::string subject = path.string();
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw Error(subject, "file not found");
  if (fs::is_directory(st)) throw Error(subject, "is a folder, not an image file");
  if (!fs::is_regular_file(st)) throw Error(subject, "not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(subject, "cannot read file size: " + ec.message());
  if (size == 0) throw Error(subject, "file is empty");

  static constexpr std::array<unsigned char, 8> kPngSignature = {0x89, 'P', 'N', 'G',
                                                                  '\r', '\n', 0x1a, '\n'};
  std::array<unsigned char, 8> signature{};
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(subject, std::string("cannot open: ") + std::strerror(errno));
    if (size >= 8) in.read(reinterpret_cast<char*>(signature.data()), 8);
  }

  cv::Mat image;
  try {
    if (signature == kPngSignature) {
      if (size > kMaxPngBytes)
        throw Error(subject, "PNG file of " + std::to_string(size) + " bytes exceeds the 1 GiB limit");
      const std::vector<unsigned char> bytes = readAll(path, size, subject);
      checkPngStructure(bytes, subject);
      image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    } else {
      if (signature[0] == 0xff && signature[1] == 0xd8 && signature[2] == 0xff) checkJpegFrame(path, subject);
      image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    }
  } catch (const cv::Exception& e) {
    throw Error(subject, "cannot decode image: " + e.err);
  }
  if (image.empty())
    throw Error(subject, "cannot decode image (corrupt, truncated or not an image format OpenCV reads)");
  return image;
}

}  // namespace sylva::io
