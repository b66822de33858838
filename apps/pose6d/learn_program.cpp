// The commands that need the learn stage run in pose6d-learn (apps/pose6d_learn), the program that
// links it, from this program's folder with the arguments as they are: `pose6d train ...`, `pose6d
// estimate --method pointnet ...`, `pose6d locate --classify ...`. libtorch takes seconds to load;
// kept out of this program, the other commands start without it.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "commands.hpp"
#include "pose6d/core/error.hpp"

namespace pose6d::cli {

bool needs_learn_program(int argc, char** argv) {
  if (argc < 2) return false;
  const std::string command = argv[1];
  if (command == "train") return true;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (command == "estimate" && (a == "--method=pointnet" || (a == "--method" && i + 1 < argc && std::string(argv[i + 1]) == "pointnet"))) {
      return true;
    }
    if (command == "locate" && (a == "--classify" || a.rfind("--classify=", 0) == 0)) return true;
  }
  return false;
}

namespace {

std::filesystem::path learn_program() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return (ec ? fs::path(".") : self.parent_path()) / "pose6d-learn";
}

// argv for execv: "pose6d-learn", then args (the strings must outlive the call).
std::vector<char*> learn_argv(std::string& name, std::vector<std::string>& args) {
  std::vector<char*> argv{name.data()};
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return argv;
}

}  // namespace

int run_learn_program_and_wait(const std::vector<std::string>& args) {
  const std::filesystem::path program = learn_program();
  if (!std::filesystem::is_regular_file(program)) return -1;
  std::fflush(stdout);  // the child writes to the same stdout
  const pid_t child = ::fork();
  if (child < 0) throw IoError(program.string(), std::string("cannot run it (") + std::strerror(errno) + ")");
  if (child == 0) {
    std::vector<std::string> copies = args;
    std::string name = "pose6d-learn";
    std::vector<char*> argv = learn_argv(name, copies);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(child, &status, 0) < 0) throw IoError(program.string(), std::string("lost it (") + std::strerror(errno) + ")");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

void run_learn_program(const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  const fs::path program = learn_program();
  if (!fs::is_regular_file(program)) {
    throw InvalidArgument((args.empty() ? std::string("this command") : args.front()) +
                          ": this build has no learn stage (" + program.string() +
                          " is missing: configured without libtorch, POSE6D_TORCH=OFF; install libtorch-dev and "
                          "configure again)");
  }
  std::vector<std::string> copies = args;
  std::string name = "pose6d-learn";
  std::vector<char*> argv = learn_argv(name, copies);
  ::execv(program.c_str(), argv.data());
  throw IoError(program.string(), std::string("cannot run it (") + std::strerror(errno) + ")");
}

void add_train_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "train",
      "Trains a network of the learn stage (the PointNet classifier) on [PointNetGrasp]'s primitives and\n"
      "writes a model folder; 'pose6d train --help' lists its options (docs/learn.md)");
  cmd->prefix_command();  // every argument after 'train' goes to pose6d-learn as it is
  cmd->set_help_flag();   // --help too
  cmd->callback([cmd] {
    std::vector<std::string> args{"train"};
    for (const std::string& a : cmd->remaining()) args.push_back(a);
    run_learn_program(args);
  });
}

}  // namespace pose6d::cli
