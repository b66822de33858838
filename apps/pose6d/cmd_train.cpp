// pose6d train: runs pose6d-train (apps/pose6d_train), the program that links the learn stage, from
// this program's folder with the arguments as they are. libtorch takes seconds to load; kept out of
// this program, the other commands start without it.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include "commands.hpp"
#include "pose6d/core/error.hpp"

namespace pose6d::cli {

namespace {

[[noreturn]] void run_train_program(const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  const fs::path program = (ec ? fs::path(".") : self.parent_path()) / "pose6d-train";
  if (!fs::is_regular_file(program)) {
    throw InvalidArgument("train: this build has no learn stage (" + program.string() +
                          " is missing: configured without libtorch, POSE6D_TORCH=OFF; install libtorch-dev and "
                          "configure again)");
  }
  std::vector<char*> argv;
  std::string name = "pose6d-train";
  argv.push_back(name.data());
  std::vector<std::string> copies = args;
  for (std::string& a : copies) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(program.c_str(), argv.data());
  throw IoError(program.string(), std::string("cannot run it (") + std::strerror(errno) + ")");
}

}  // namespace

void add_train_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Trains a network of the learn stage (the PointNet classifier) on [PointNetGrasp]'s primitives and\n"
      "writes a model folder; 'pose6d train --help' lists its options (docs/learn.md)");
  cmd->prefix_command();  // every argument after 'train' goes to pose6d-train as it is
  cmd->set_help_flag();   // --help too
  cmd->callback([cmd] { run_train_program(cmd->remaining()); });
}

}  // namespace pose6d::cli
