// The "train" parent command shared by every `sylva train <what>` file: returns the existing
// subcommand or creates it (like benchGroup in bench_command.cpp).
#pragma once

#include <CLI/CLI.hpp>

namespace sylva::cli {

CLI::App* trainGroup(CLI::App& app);

}  // namespace sylva::cli
