// pose6d-train: the program behind `pose6d train` (the CLI runs it from its own folder). The learn
// stage links libtorch, whose shared library takes seconds to load (it registers its operators at
// start-up); in a program of its own, every other command starts without it.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "pose6d/core/error.hpp"
#include "train_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"", "pose6d train"};
  pose6d::cli::add_train_options(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const pose6d::Error& e) {
    std::cerr << "pose6d: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "pose6d: internal error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
