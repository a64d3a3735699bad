// Usage errors that help: the command line is checked against the registered commands before
// CLI11 parses it, so that the first thing a mistake reports is the word the user got wrong.
//
//   sylva detcet ...            -> `detcet`: unknown command (did you mean `detect`?); see sylva --help
//   sylva detect vegetaton      -> `vegetaton`: unknown command of `sylva detect` (did you mean
//                                  `vegetation`?); see sylva detect --help
//   ... --layuot cwfid          -> `--layuot`: unknown option of `sylva index` (did you mean `--layout`?)
//   sylva synth --preset x      -> `--preset`: not an option of `sylva synth`; `sylva synth scene` has it
//
// Every usage error exits with kExitUsage (64, EX_USAGE) and names the help of the command the
// user was typing (`sylva <command> --help`), never only the top-level one.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sylva::cli {

// A usage error: `what` is the message after "sylva: error: ", `command` the command path
// ("detect vegetation", "" for the root) whose help the message points at.
struct UsageError {
  std::string what;
  std::string command;
};

// "sylva: error: <what>; see sylva <command> --help".
std::string usageLine(const UsageError& e);

// The command path of an app ("detect vegetation"; "" for the root).
std::string commandPath(const CLI::App& app);

// Close matches of `word` among `candidates` (optimal-string-alignment distance <= 2 and at most
// a third of the word, or `word` a prefix of the candidate), best first.
std::vector<std::string> closeMatches(const std::string& word, const std::vector<std::string>& candidates);

// `sylva help [command...]` is `sylva [command...] --help`.
void rewriteHelpWord(std::vector<std::string>& args);

// Walks `args` (argv without the program name) through the registered commands: every word that
// is not an option or an option's value must name a subcommand, and every option must belong to
// the command it follows (or, with fallthrough, to one of its parents). Returns the command path
// the arguments select; throws UsageError naming the first wrong word. Missing subcommands and
// required options are left to CLI11 (reported through usageLine as well).
std::string checkArguments(CLI::App& root, const std::vector<std::string>& args);

}  // namespace sylva::cli
