// The module layers of docs/architecture.md, checked on the real tree: every #include under
// include/ and src/ (and every include of the apps, tests, benches, tools and fuzz targets) is
// read as text and judged by four rules.
//   1. A module includes only itself and modules below it, in the order of the table
//      "## Modules, lowest first" of docs/architecture.md (read from the document itself, so the
//      table and the code cannot drift apart).
//   2. Nothing outside src/<m>/ includes src/<m>/'s files (a module's internals are its own).
//   3. Methods take data, never files: the method modules listed in kFileFreeModules include no io.
//   4. Public headers do not expose a `struct Impl` (opaque state lives in detail types).
// The checker also runs on small fixture trees with a deliberate wrong include of each kind, to
// show that it can fail.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>


namespace {

namespace fs = std::filesystem;

// Method modules (they compute on data handed to them; documents are read and written by io or
// the CLI). synth and sim still write their own files (generated scenes) and ml reads model files,
// so they are not in this list; see docs/architecture.md "Layers".
const std::set<std::string> kFileFreeModules = {"spectral", "segmentation", "features", "calibration",
                                                "vegetation", "terrain",    "depth",    "mapping",  "passability", "eval"};

// Known exceptions, each exactly one (file, include) pair, each with its reason. Keep this empty.
struct Allowed {
  const char* file;
  const char* include;
  const char* why;
};
const std::vector<Allowed> kAllowed = {};

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Module names in order from the architecture table: the first column of the rows after
// "## Modules, lowest first" up to the next heading.
std::vector<std::string> moduleOrder(const fs::path& architectureMd) {
  std::istringstream in(readText(architectureMd));
  std::string line;
  bool inSection = false;
  std::vector<std::string> order;
  const std::regex row(R"(^\|\s*([a-z_]+)\s*\|)");
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) {
      if (inSection) break;
      inSection = line.find("Modules, lowest first") != std::string::npos;
      continue;
    }
    std::smatch m;
    if (inSection && std::regex_search(line, m, row) && m[1] != "module") order.push_back(m[1]);
  }
  return order;
}

struct Include {
  std::string target;  // as written
  bool quoted;
};

std::vector<Include> includesOf(const fs::path& file) {
  std::vector<Include> out;
  std::istringstream in(readText(file));
  std::string line;
  const std::regex inc(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, inc)) out.push_back({m[2], m[1] == "\""});
  }
  return out;
}

bool isSource(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".hpp" || e == ".cpp" || e == ".h" || e == ".inc" || e == ".in";
}

// The module a file belongs to: include/sylva/<m>/... or src/<m>/...; "" for anything else.
std::string moduleOfFile(const fs::path& rel) {
  auto it = rel.begin();
  if (it == rel.end()) return {};
  const std::string top = (it++)->string();
  if (top == "src" && it != rel.end() && std::next(it) != rel.end()) return it->string();
  if (top == "include" && it != rel.end() && it->string() == "sylva") {
    ++it;
    if (it != rel.end() && std::next(it) != rel.end()) return it->string();
  }
  return {};
}

std::vector<std::string> checkTree(const fs::path& root) {
  std::vector<std::string> problems;
  const std::vector<std::string> order = moduleOrder(root / "docs" / "architecture.md");
  if (order.empty()) return {"docs/architecture.md: no module table under \"## Modules, lowest first\""};
  std::map<std::string, int> rank;
  for (std::size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int>(i);

  for (const char* top : {"include", "src", "apps", "tests", "bench", "tools", "fuzz", "examples"}) {
    if (!fs::exists(root / top)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / top)) {
      if (!entry.is_regular_file() || !isSource(entry.path())) continue;
      const fs::path rel = fs::relative(entry.path(), root);
      if (rel.string().find("/fixtures/") != std::string::npos) continue;  // this test's own fixtures
      const std::string mod = moduleOfFile(rel);
      const bool inLibrary = !mod.empty();
      if (inLibrary && !rank.count(mod)) {
        problems.push_back(rel.string() + ": module '" + mod + "' is not in the table of docs/architecture.md");
        continue;
      }
      const bool publicHeader = rel.begin()->string() == "include";
      if (publicHeader && std::regex_search(readText(entry.path()), std::regex(R"(\bstruct\s+Impl\b)")))
        problems.push_back(rel.string() + ": a public header exposes struct Impl");
      for (const Include& inc : includesOf(entry.path())) {
        const auto allowed = std::any_of(kAllowed.begin(), kAllowed.end(), [&](const Allowed& a) {
          return rel.generic_string() == a.file && inc.target == a.include;
        });
        if (allowed) continue;
        // Rule 2: a quoted include that resolves into src/<m>/ from outside it.
        if (inc.quoted && inc.target.rfind("sylva/", 0) != 0) {
          const fs::path resolved = (entry.path().parent_path() / inc.target).lexically_normal();
          const fs::path resolvedRel = resolved.lexically_relative(root);
          const std::string owner = moduleOfFile(resolvedRel);
          if (resolvedRel.begin() != resolvedRel.end() && resolvedRel.begin()->string() == "src" && owner != mod)
            problems.push_back(rel.string() + ": includes \"" + inc.target + "\", internal to src/" + owner);
          continue;
        }
        if (!inLibrary) continue;
        // Rule 1 and 3: sylva/<m>/... includes.
        std::smatch m;
        const std::string& t = inc.target;
        if (!std::regex_search(t, m, std::regex(R"(^sylva/([a-z_]+)/)"))) continue;
        const std::string dep = m[1];
        if (!rank.count(dep)) {
          problems.push_back(rel.string() + ": includes " + t + " of unknown module '" + dep + "'");
        } else if (rank[dep] > rank[mod]) {
          problems.push_back(rel.string() + ": " + mod + " includes " + t + " (" + dep + " is above " + mod + ")");
        } else if (dep == "io" && kFileFreeModules.count(mod)) {
          problems.push_back(rel.string() + ": " + mod + " includes " + t + " (methods take data, never files)");
        }
      }
    }
  }
  return problems;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

// A fixture tree: docs/architecture.md with a small table plus the given files.
class Fixture {
 public:
  explicit Fixture(const std::string& name) : root_(fs::temp_directory_path() / ("sylva_layering_" + name)) {
    fs::remove_all(root_);
    write("docs/architecture.md",
          "# x\n\n## Modules, lowest first\n\n| module | holds |\n|---|---|\n| core | a |\n| io | b |\n"
          "| features | c |\n| terrain | d |\n\n## Next\n| other | row |\n");
    write("include/sylva/core/a.hpp", "#pragma once\n#include <vector>\n");
    write("include/sylva/features/c.hpp", "#pragma once\n#include \"sylva/core/a.hpp\"\n");
    write("src/features/c_detail.hpp", "#pragma once\n");
    write("src/features/c.cpp", "#include \"sylva/features/c.hpp\"\n#include \"c_detail.hpp\"\n");
  }
  ~Fixture() { fs::remove_all(root_); }
  void write(const std::string& rel, const std::string& text) {
    fs::create_directories((root_ / rel).parent_path());
    std::ofstream(root_ / rel) << text;
  }
  const fs::path& root() const { return root_; }

 private:
  fs::path root_;
};

TEST(Layering, TheRealTreeKeepsItsLayers) {
  const fs::path root = SYLVA_SOURCE_DIR;
  const std::vector<std::string> order = moduleOrder(root / "docs" / "architecture.md");
  ASSERT_GE(order.size(), 10u) << "module table not found in docs/architecture.md";
  EXPECT_EQ(order.front(), "core");
  const std::vector<std::string> problems = checkTree(root);
  EXPECT_TRUE(problems.empty()) << joined(problems);
}

TEST(Layering, CleanFixturePasses) {
  Fixture f("clean");
  EXPECT_TRUE(checkTree(f.root()).empty()) << joined(checkTree(f.root()));
}

TEST(Layering, FailsWhenAModuleIncludesOneAboveIt) {
  Fixture f("upward");
  f.write("include/sylva/features/bad.hpp", "#pragma once\n#include \"sylva/terrain/d.hpp\"\n");
  const auto problems = checkTree(f.root());
  ASSERT_EQ(problems.size(), 1u) << joined(problems);
  EXPECT_NE(problems[0].find("terrain is above features"), std::string::npos) << problems[0];
}

TEST(Layering, FailsOnAnotherModulesInternals) {
  Fixture f("internals");
  f.write("src/terrain/d.cpp", "#include \"../features/c_detail.hpp\"\n");
  f.write("apps/tool/main.cpp", "#include \"../../src/features/c_detail.hpp\"\n");
  const auto problems = checkTree(f.root());
  ASSERT_EQ(problems.size(), 2u) << joined(problems);
  for (const auto& p : problems) EXPECT_NE(p.find("internal to src/features"), std::string::npos) << p;
}

TEST(Layering, FailsWhenAMethodIncludesIo) {
  Fixture f("methodio");
  f.write("src/terrain/d.cpp", "#include \"sylva/io/b.hpp\"\n");
  const auto problems = checkTree(f.root());
  ASSERT_EQ(problems.size(), 1u) << joined(problems);
  EXPECT_NE(problems[0].find("never files"), std::string::npos) << problems[0];
}

TEST(Layering, FailsOnAnExposedImplOrAnUnknownModule) {
  Fixture f("impl");
  f.write("include/sylva/core/p.hpp", "#pragma once\nclass P {\n public:\n  struct Impl;\n};\n");
  f.write("src/depth/x.cpp", "#include \"sylva/core/a.hpp\"\n");
  const auto problems = checkTree(f.root());
  ASSERT_EQ(problems.size(), 2u) << joined(problems);
  EXPECT_NE(joined(problems).find("struct Impl"), std::string::npos);
  EXPECT_NE(joined(problems).find("'depth' is not in the table"), std::string::npos);
}

}  // namespace
