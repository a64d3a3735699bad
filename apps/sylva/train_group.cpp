// The "train" parent command (declared in command.hpp).
#include "command.hpp"

#include <vector>

namespace sylva::cli {

CLI::App* trainGroup(CLI::App& app) {
  const std::vector<CLI::App*> found = app.get_subcommands([](CLI::App* s) { return s->get_name() == "train"; });
  if (!found.empty()) return found.front();
  CLI::App* train = app.add_subcommand("train", "Learn a method's model or parameters from a dataset with truth");
  train->require_subcommand(1);
  train->footer(
      "Examples:\n"
      "  sylva train spreading --dataset synthetic:train --tau-up 0.4,0.5 --tau-low 0.2 --out synthetic-params\n"
      "  sylva train structure --dataset oakland:../shared/data/oakland --grouping structure --tune-decision none \\\n"
      "      --out m3\n"
      "Run 'sylva train <method> --help' for the options of one method.");
  return train;
}

}  // namespace sylva::cli
