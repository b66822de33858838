#pragma once
// The options and the action of `pose6d train` (cmd_train.cpp), set on the program's app.
#include <CLI/CLI.hpp>

namespace pose6d::cli {

void add_train_options(CLI::App* cmd);

}  // namespace pose6d::cli
