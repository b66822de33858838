// pose6d-train: the program behind `pose6d train` (the CLI runs it from its own folder). The learn
// stage links libtorch, whose shared library takes seconds to load (it registers its operators at
// start-up); in a program of its own, every other command starts without it.
#include <CLI/CLI.hpp>

#include "run_cli.hpp"
#include "train_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"", "pose6d train"};
  pose6d::cli::add_train_options(&app);
  return pose6d::cli::run_cli(app, argc, argv);
}
