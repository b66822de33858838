// pose6d: where is the object? The command-line front end of the pose6d library.
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "run_cli.hpp"

int main(int argc, char** argv) {
  // train, estimate --method pointnet, locate --classify: pose6d-learn runs them (learn_program.cpp).
  if (pose6d::cli::needs_learn_program(argc, argv)) {
    try {
      pose6d::cli::run_learn_program(std::vector<std::string>(argv + 1, argv + argc));
    } catch (const pose6d::Error& e) {
      std::cerr << "pose6d: error: " << e.what() << "\n";
      return 1;
    }
  }
  CLI::App app{
      "pose6d: 6-DoF object pose from RGB-D frames, in milliseconds, on a CPU.\n"
      "Units are metres and radians unless an option says otherwise; depth files are 16-bit PNG/TIFF\n"
      "with a depth scale in millimetres per unit (BOP convention). Run 'pose6d <command> --help'\n"
      "for each command's options.",
      "pose6d"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "pose6d " POSE6D_VERSION);  // the project() version (CMakeLists.txt)
  pose6d::cli::add_demo_command(app);
  pose6d::cli::add_info_command(app);
  pose6d::cli::add_cloud_command(app);
  pose6d::cli::add_locate_command(app);
  pose6d::cli::add_estimate_command(app);
  pose6d::cli::add_register_command(app);
  pose6d::cli::add_merge_command(app);
  pose6d::cli::add_track_command(app);
  pose6d::cli::add_eval_command(app);
  pose6d::cli::add_synth_command(app);
  pose6d::cli::add_render_command(app);
  pose6d::cli::add_train_command(app);

  return pose6d::cli::run_cli(app, argc, argv);
}
