#pragma once
// How both programs of the command line (pose6d and pose6d-learn) parse, run and exit: exit 0 on
// success, CLI11's own code for a bad command line, 1 for an error the library names (bad input),
// 2 for anything else (a bug), each with one line on stderr.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "pose6d/core/error.hpp"

namespace pose6d::cli {

inline int run_cli(CLI::App& app, int argc, char** argv) {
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

}  // namespace pose6d::cli
