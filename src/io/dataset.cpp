#include "sylva/io/dataset.hpp"
#include "sylva/io/weednet_dataset.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <system_error>

#include <opencv2/core.hpp>

#include "image_detail.hpp"
#include "sylva/core/error.hpp"
#include "sylva/core/text.hpp"
#include "sylva/io/atomic_write.hpp"
#include "sylva/io/band_layout.hpp"

namespace sylva::io {
namespace fs = std::filesystem;

namespace {

// A manifest larger than this is not a manifest; refusing it keeps a wrong path (a video, a disk
// image) from being slurped into memory.
constexpr std::uintmax_t kMaxManifestBytes = 256u << 20;


std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Splits one CSV line (RFC 4180 quoting: "a,b" and "" for a quote; no line breaks inside quotes).
// Unquoted fields are trimmed; quoted fields keep their inner spaces. Returns nullopt with `why`
// set on a malformed line.
std::optional<std::vector<std::string>> splitCsvLine(std::string_view line, std::string& why) {
  std::vector<std::string> fields;
  size_t i = 0;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        field += line[i++];
      }
      if (!closed) {
        why = "unterminated quoted field";
        return std::nullopt;
      }
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i < line.size() && line[i] != ',') {
        why = "unexpected text after a quoted field";
        return std::nullopt;
      }
    } else {
      const size_t end = line.find(',', i);
      const std::string_view raw = line.substr(i, end == std::string_view::npos ? line.npos : end - i);
      if (raw.find('"') != std::string_view::npos) {
        why = "quote inside an unquoted field (quote the whole field)";
        return std::nullopt;
      }
      field = std::string(trim(raw));
      i = end == std::string_view::npos ? line.size() : end;
    }
    fields.push_back(std::move(field));
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return fields;
}

bool isBlankOrComment(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

// Ids become output file names (OUT/<id>_mask.png), so they must be plain names.
std::optional<std::string> idProblem(const std::string& id) {
  if (id.empty()) return "empty id";
  if (id == "." || id == "..") return "id '" + id + "' is not a valid name";
  for (unsigned char c : id)
    if (c == '/' || c == '\\' || c < 0x20 || c == 0x7f)
      return "id '" + id + "' contains a path separator or control character";
  return std::nullopt;
}

fs::path resolveAgainst(const fs::path& base, const std::string& file) {
  const fs::path p(file);
  return (p.is_absolute() ? p : base / p).lexically_normal();
}

std::string readManifestText(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw Error(path.string(), "manifest not found");
  if (!fs::is_regular_file(st)) throw Error(path.string(), "manifest is not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(path.string(), "cannot read file size: " + ec.message());
  if (size > kMaxManifestBytes)
    throw Error(path.string(), "manifest is " + std::to_string(size) +
                                   " bytes, larger than the 256 MiB limit");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), "cannot open manifest");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 BOM
  return text;
}

std::vector<DatasetItem> parseManifest(const fs::path& path) {
  const std::string text = readManifestText(path);
  const fs::path base = path.parent_path();
  const std::string file = path.string();

  std::map<std::string, size_t> column;  // name -> field index
  size_t fieldCount = 0;
  bool haveHeader = false;
  std::map<std::string, size_t> idLine;
  std::vector<DatasetItem> items;

  size_t lineNo = 0;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++lineNo;
    const bool last = end == text.size();
    start = end + 1;
    if (isBlankOrComment(line)) {
      if (last) break;
      continue;
    }
    const std::string where = file + ":" + std::to_string(lineNo);
    if (line.find('\0') != std::string_view::npos) throw Error(where, "NUL byte in manifest");
    std::string why;
    const auto fields = splitCsvLine(line, why);
    if (!fields) throw Error(where, why);

    if (!haveHeader) {
      for (size_t i = 0; i < fields->size(); ++i) {
        const std::string& name = (*fields)[i];
        if (name.empty()) throw Error(where, "empty column name in header");
        if (!column.emplace(name, i).second) throw Error(where, "duplicate column '" + name + "'");
      }
      for (const char* required : {"id", "layout", "files"})
        if (!column.count(required))
          throw Error(where, std::string("header lacks the required column '") + required +
                                 "' (columns: id,layout,files[,truth,truth_encoding,group])");
      fieldCount = fields->size();
      haveHeader = true;
      if (last) break;
      continue;
    }

    if (fields->size() != fieldCount)
      throw Error(where, "expected " + std::to_string(fieldCount) + " fields as in the header, found " +
                             std::to_string(fields->size()));
    auto get = [&](const std::string& name) -> std::string {
      const auto it = column.find(name);
      return it == column.end() ? std::string() : (*fields)[it->second];
    };

    DatasetItem item;
    item.id = get("id");
    if (const auto problem = idProblem(item.id)) throw Error(where, *problem);
    if (const auto [it, fresh] = idLine.emplace(item.id, lineNo); !fresh)
      throw Error(where, "duplicate id '" + item.id + "' (first on line " +
                             std::to_string(it->second) + ")");

    item.layout = get("layout");
    const BandLayout* layout = nullptr;
    try {
      layout = &findLayout(item.layout);
    } catch (const Error& e) {
      throw Error(where, e.problem());
    }

    const std::string files = get("files");
    size_t from = 0;
    while (true) {
      const size_t semi = files.find(';', from);
      const std::string_view one =
          trim(std::string_view(files).substr(from, semi == std::string::npos ? files.npos : semi - from));
      if (one.empty()) throw Error(where, "empty file name in 'files'");
      item.files.push_back(resolveAgainst(base, std::string(one)));
      if (semi == std::string::npos) break;
      from = semi + 1;
    }
    if (item.files.size() != layout->slots.size()) {
      std::string slotList;
      for (const std::string& s : layout->slots) slotList += (slotList.empty() ? "" : ";") + s;
      throw Error(where, "layout '" + layout->name + "' needs " +
                             std::to_string(layout->slots.size()) + " file(s) (" + slotList +
                             "), found " + std::to_string(item.files.size()));
    }

    const std::string truth = get("truth");
    if (!truth.empty()) item.truth = resolveAgainst(base, truth);
    const std::string encoding = get("truth_encoding");
    if (!encoding.empty()) {
      try {
        item.truthEncoding = parseTruthEncoding(encoding);
      } catch (const Error& e) {
        throw Error(where, e.problem());
      }
    }
    item.group = get("group");
    items.push_back(std::move(item));
    if (last) break;
  }
  if (!haveHeader) throw Error(file, "manifest is empty (no header row)");
  if (items.empty()) throw Error(file, "manifest lists no items");
  return items;
}

void sortById(std::vector<DatasetItem>& items) {
  std::sort(items.begin(), items.end(),
            [](const DatasetItem& a, const DatasetItem& b) { return a.id < b.id; });
}

void requireFolder(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (!fs::exists(st)) throw Error(dir.string(), "folder not found");
  if (!fs::is_directory(st)) throw Error(dir.string(), "not a folder");
}

Dataset openCwfid(const fs::path& dir) {
  requireFolder(dir);
  const fs::path images = dir / "images";
  requireFolder(images);
  const fs::path masks = dir / "masks";
  std::error_code ec;
  const bool haveMasks = fs::is_directory(masks, ec);

  Dataset ds;
  ds.kind = "cwfid";
  ds.root = dir;
  static const std::regex kImageName(R"(([0-9]+)_image\.png)");
  for (const fs::directory_entry& entry : fs::directory_iterator(images, ec)) {
    std::smatch match;
    const std::string name = entry.path().filename().string();
    if (!std::regex_match(name, match, kImageName)) continue;
    DatasetItem item;
    item.id = match[1].str();
    item.layout = "cwfid";
    item.files = {entry.path()};
    // Without a masks folder the dataset is still usable for detection; with one, a missing
    // single mask is reported when that item's truth is loaded.
    if (haveMasks) item.truth = masks / (item.id + "_mask.png");
    item.truthEncoding = TruthEncoding::VegIs0;
    ds.items.push_back(std::move(item));
  }
  if (ec) throw Error(images.string(), "cannot list folder: " + ec.message());
  if (ds.items.empty())
    throw Error(images.string(), "no images found in " + images.string() + " (expected NNN_image.png)");
  sortById(ds.items);
  return ds;
}

Dataset openManifest(const fs::path& manifest, std::string kind) {
  Dataset ds;
  ds.kind = std::move(kind);
  ds.root = manifest.parent_path();
  ds.items = parseManifest(manifest);
  sortById(ds.items);
  return ds;
}

bool endsWith(std::string_view s, std::string_view suffix) { return endsWithIgnoreCase(s, suffix); }

// CSV field text: quoted when it would otherwise be misread (commas, quotes, edge spaces, a
// leading '#', which would make the line a comment).
std::string csvField(const std::string& value, const std::string& subject) {
  if (value.find_first_of("\r\n") != std::string::npos)
    throw Error(subject, "manifest fields cannot contain line breaks");
  const bool quote = value.find_first_of(",\"") != std::string::npos ||
                     (!value.empty() && (std::isspace(static_cast<unsigned char>(value.front())) ||
                                         std::isspace(static_cast<unsigned char>(value.back())) ||
                                         value.front() == '#'));
  if (!quote) return value;
  std::string out = "\"";
  for (char c : value) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string relativeTo(const fs::path& base, const fs::path& file) {
  const fs::path absFile = fs::absolute(file).lexically_normal();
  const fs::path rel = absFile.lexically_relative(base);
  return (rel.empty() ? absFile : rel).generic_string();
}

}  // namespace

std::string_view truthEncodingName(TruthEncoding encoding) noexcept {
  switch (encoding) {
    case TruthEncoding::VegIs255: return "veg=255";
    case TruthEncoding::VegIs0: return "veg=0";
    case TruthEncoding::VegIsNonzero: return "veg=nonzero";
  }
  return "veg=255";
}

TruthEncoding parseTruthEncoding(std::string_view text) {
  const std::string_view t = trim(text);
  if (t == "veg=255") return TruthEncoding::VegIs255;
  if (t == "veg=0") return TruthEncoding::VegIs0;
  if (t == "veg=nonzero") return TruthEncoding::VegIsNonzero;
  throw Error("truth_encoding", "unknown truth encoding '" + std::string(text) +
                                    "' (known: veg=255, veg=0, veg=nonzero)");
}

Dataset openDataset(std::string_view spec) {
  const std::string s(spec);
  const size_t colon = s.find(':');
  const std::string kind = colon == std::string::npos ? std::string() : s.substr(0, colon);
  const std::string rest = colon == std::string::npos ? s : s.substr(colon + 1);
  Dataset ds;
  if (kind == "cwfid") {
    if (rest.empty()) throw Error(s, "missing folder after 'cwfid:'");
    ds = openCwfid(rest);
  } else if (kind == "csv") {
    if (rest.empty()) throw Error(s, "missing file after 'csv:'");
    ds = openManifest(rest, "csv");
  } else if (kind == "synthetic") {
    if (rest.empty()) throw Error(s, "missing folder after 'synthetic:'");
    requireFolder(rest);
    ds = openManifest(fs::path(rest) / "manifest.csv", "synthetic");
    ds.root = rest;
  } else if (kind == "weednet") {
    if (rest.empty()) throw Error(s, "missing folder after 'weednet:'");
    ds = openWeednet(rest);
  } else if (endsWith(s, ".csv")) {
    ds = openManifest(s, "csv");
  } else {
    throw Error(s, "unknown dataset spec (use cwfid:<dir>, weednet:<dir>, csv:<file>, synthetic:<dir> or a .csv path)");
  }
  ds.spec = s;
  return ds;
}

MultispectralImage loadItemImage(const DatasetItem& item) {
  return readImage(item.layout, item.files);
}

cv::Mat loadItemTruth(const DatasetItem& item, cv::Size expected) {
  if (item.truth.empty()) throw Error(item.id, "item has no ground-truth mask");
  const std::string subject = item.truth.string();
  const cv::Mat decoded = readImageFile(item.truth);
  const cv::Mat grey = detail::toSingleChannel(decoded, subject);
  if (grey.depth() != CV_8U && grey.depth() != CV_16U)
    throw Error(subject, "truth mask must be 8- or 16-bit, found " + detail::depthName(grey.depth()));
  if (expected != cv::Size() && grey.size() != expected)
    throw Error(subject, "mask size " + detail::sizeText(grey.size()) + " differs from image size " +
                             detail::sizeText(expected));
  // veg=255 means "the full-scale value", so a 0/65535 16-bit mask reads like a 0/255 one.
  const double full = grey.depth() == CV_8U ? 255.0 : 65535.0;
  cv::Mat truth;
  switch (item.truthEncoding) {
    case TruthEncoding::VegIs255: cv::compare(grey, full, truth, cv::CMP_EQ); break;
    case TruthEncoding::VegIs0: cv::compare(grey, 0, truth, cv::CMP_EQ); break;
    case TruthEncoding::VegIsNonzero: cv::compare(grey, 0, truth, cv::CMP_NE); break;
  }
  return truth;
}

void writeManifest(const fs::path& path, const std::vector<DatasetItem>& items) {
  const fs::path base = fs::absolute(path).parent_path().lexically_normal();
  const std::string subject = path.string();
  std::string out = "id,layout,files,truth,truth_encoding,group\n";
  std::map<std::string, int> seen;
  for (const DatasetItem& item : items) {
    if (const auto problem = idProblem(item.id)) throw Error(subject, *problem);
    if (!seen.emplace(item.id, 0).second) throw Error(subject, "duplicate id '" + item.id + "'");
    const BandLayout& layout = findLayout(item.layout);
    if (item.files.size() != layout.slots.size())
      throw Error(subject, "item '" + item.id + "': layout '" + layout.name + "' needs " +
                               std::to_string(layout.slots.size()) + " file(s), item has " +
                               std::to_string(item.files.size()));
    std::string files;
    for (const fs::path& f : item.files) {
      const std::string rel = relativeTo(base, f);
      if (rel.find(';') != std::string::npos)
        throw Error(subject, "file name '" + rel + "' contains ';', which separates band files");
      files += (files.empty() ? "" : ";") + rel;
    }
    const std::string truth = item.truth.empty() ? std::string() : relativeTo(base, item.truth);
    out += csvField(item.id, subject) + "," + csvField(item.layout, subject) + "," +
           csvField(files, subject) + "," + csvField(truth, subject) + "," +
           std::string(truthEncodingName(item.truthEncoding)) + "," + csvField(item.group, subject) +
           "\n";
  }
  writeFileAtomic(path, out);
}

}  // namespace sylva::io
