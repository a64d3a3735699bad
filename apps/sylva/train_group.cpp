#include "train_group.hpp"

#include <vector>

namespace sylva::cli {

CLI::App* trainGroup(CLI::App& app) {
  const std::vector<CLI::App*> found = app.get_subcommands([](CLI::App* s) { return s->get_name() == "train"; });
  if (!found.empty()) return found.front();
  CLI::App* train = app.add_subcommand("train", "Train a model on a labelled dataset");
  train->require_subcommand(1);
  return train;
}

}  // namespace sylva::cli
