#include "usage.hpp"

#include <algorithm>
#include <cctype>

namespace sylva::cli {
namespace {

// A negative number ("-0.05,0,0.05", "-1") is a value, not an option.
bool looksLikeNegativeNumber(const std::string& s) {
  return s.size() > 1 && s[0] == '-' && (std::isdigit(static_cast<unsigned char>(s[1])) || s[1] == '.');
}

bool isOptionWord(const std::string& s) { return s.size() > 1 && s[0] == '-' && !looksLikeNegativeNumber(s); }

// Optimal string alignment distance: Levenshtein plus adjacent transpositions ("detcet").
std::size_t editDistance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::vector<CLI::App*> subcommandsOf(CLI::App& app) {
  return app.get_subcommands([](CLI::App*) { return true; });
}

std::vector<std::string> optionNamesOf(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* opt : app.get_options()) {
    for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
    for (const std::string& s : opt->get_snames()) names.push_back("-" + s);
  }
  return names;
}

// The option `name` of `app` or, while options fall through, of its parents.
CLI::Option* findOption(CLI::App* app, const std::string& name) {
  for (CLI::App* a = app; a; a = a->get_fallthrough() ? a->get_parent() : nullptr)
    if (CLI::Option* opt = a->get_option_no_throw(name)) return opt;
  return nullptr;
}

// A subcommand somewhere below `app` that has the option (for "`sylva synth scene` has it").
CLI::App* descendantWithOption(CLI::App& app, const std::string& name) {
  for (CLI::App* sub : subcommandsOf(app)) {
    if (sub->get_option_no_throw(name)) return sub;
    if (CLI::App* deeper = descendantWithOption(*sub, name)) return deeper;
  }
  return nullptr;
}

std::string didYouMean(const std::vector<std::string>& matches) {
  if (matches.empty()) return "";
  std::string s = " (did you mean `" + matches.front() + "`";
  for (std::size_t i = 1; i < std::min<std::size_t>(matches.size(), 3); ++i) s += " or `" + matches[i] + "`";
  return s + "?)";
}

std::string quotedCommand(const CLI::App& app) {
  const std::string path = commandPath(app);
  return "`sylva" + (path.empty() ? std::string() : " " + path) + "`";
}

std::string subcommandList(CLI::App& app) {
  std::string list;
  for (CLI::App* sub : subcommandsOf(app)) list += (list.empty() ? "" : ", ") + sub->get_name();
  return list;
}

}  // namespace

std::string usageLine(const UsageError& e) {
  return "sylva: error: " + e.what + "; see sylva " + (e.command.empty() ? "" : e.command + " ") + "--help";
}

std::string commandPath(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* a = &app; a && a->get_parent(); a = a->get_parent()) names.push_back(a->get_name());
  std::string path;
  for (auto it = names.rbegin(); it != names.rend(); ++it) path += (path.empty() ? "" : " ") + *it;
  return path;
}

std::vector<std::string> closeMatches(const std::string& word, const std::vector<std::string>& candidates) {
  std::vector<std::pair<std::size_t, std::string>> scored;
  const std::size_t limit = std::min<std::size_t>(2, std::max<std::size_t>(1, word.size() / 3));
  for (const std::string& c : candidates) {
    const std::size_t d = editDistance(word, c);
    const bool prefix = word.size() >= 3 && c.rfind(word, 0) == 0;
    if (d <= limit || prefix) scored.emplace_back(prefix ? 0 : d, c);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (const auto& [d, c] : scored)
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  return out;
}

void rewriteHelpWord(std::vector<std::string>& args) {
  if (args.empty() || args.front() != "help") return;
  args.erase(args.begin());
  args.emplace_back("--help");
}

std::string checkArguments(CLI::App& root, const std::vector<std::string>& args) {
  CLI::App* cur = &root;
  bool help = false;
  for (std::size_t i = 0; i < args.size() && !help; ++i) {
    const std::string& a = args[i];
    if (a == "--") break;
    if (isOptionWord(a)) {
      const std::size_t eq = a.find('=');
      const std::string name = a.substr(0, eq);
      CLI::Option* opt = findOption(cur, name);
      if (!opt) {
        if (CLI::App* owner = descendantWithOption(*cur, name))
          throw UsageError{"`" + name + "`: not an option of " + quotedCommand(*cur) + "; " + quotedCommand(*owner) +
                               " has it (did you mean `sylva " + commandPath(*owner) + " " + name + "`?)",
                           commandPath(*cur)};
        std::vector<std::string> known;
        for (CLI::App* x = cur; x; x = x->get_fallthrough() ? x->get_parent() : nullptr) {
          const std::vector<std::string> names = optionNamesOf(*x);
          known.insert(known.end(), names.begin(), names.end());
        }
        throw UsageError{"`" + name + "`: unknown option of " + quotedCommand(*cur) + didYouMean(closeMatches(name, known)),
                         commandPath(*cur)};
      }
      if (name == "--help" || name == "-h" || name == "--version") help = true;
      if (eq != std::string::npos || opt->get_items_expected_max() == 0) continue;
      // The first value is taken whatever it looks like (as CLI11 does); a list option takes
      // further words up to the next option.
      const int most = opt->get_items_expected_max();
      const int least = std::max(1, opt->get_items_expected_min());
      for (int taken = 0; i + 1 < args.size() && taken < most; ++taken) {
        if (taken >= least && isOptionWord(args[i + 1])) break;
        ++i;
      }
      continue;
    }
    std::vector<CLI::App*> subs = subcommandsOf(*cur);
    const auto it = std::find_if(subs.begin(), subs.end(), [&](CLI::App* s) { return s->get_name() == a; });
    if (it != subs.end()) {
      cur = *it;
      continue;
    }
    if (!subs.empty()) {
      std::vector<std::string> names;
      for (CLI::App* s : subs) names.push_back(s->get_name());
      const std::string of = cur == &root ? "" : " of " + quotedCommand(*cur);
      throw UsageError{"`" + a + "`: unknown command" + of + didYouMean(closeMatches(a, names)) +
                           " (commands: " + subcommandList(*cur) + ")",
                       commandPath(*cur)};
    }
    throw UsageError{"`" + a + "`: unexpected argument; " + quotedCommand(*cur) +
                         " takes no positional arguments (options start with --)",
                     commandPath(*cur)};
  }
  if (!help && cur->get_require_subcommand_min() > 0)
    throw UsageError{quotedCommand(*cur) + " needs a command: " + subcommandList(*cur), commandPath(*cur)};
  return commandPath(*cur);
}

}  // namespace sylva::cli
