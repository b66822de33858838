// pose6d-learn: the program behind the commands that need the learn stage: `pose6d train`,
// `pose6d estimate --method pointnet` and `pose6d locate --classify` (pose6d runs it from its own
// folder with the arguments as they are: learn_program.cpp). The learn stage links libtorch, whose
// shared library takes seconds to load (it registers its operators at start-up); in a program of its
// own, every other command starts without it. The estimate and locate commands are pose6d's own
// (the same sources), with the pointnet method registered and the classifier behind --classify.
#include <CLI/CLI.hpp>
#include <torch/torch.h>

#include "commands.hpp"
#include "pose6d/learn/pointnet_method.hpp"
#include "run_cli.hpp"
#include "train_command.hpp"

int main(int argc, char** argv) {
  pose6d::learn::register_pointnet_method();  // before the commands list the methods
  pose6d::cli::set_classify_objects([](const std::string& model_dir, const pose6d::estimate::Frame& frame,
                                       const pose6d::geometry::DeprojectParams& depth, int threads,
                                       std::uint64_t seed, pose6d::estimate::EstimateResult& result) {
    torch::set_num_threads(threads);
    const pose6d::learn::PointNetModel model =
        pose6d::learn::PointNetModel::load(model_dir.empty() ? pose6d::learn::default_model_dir() : model_dir);
    pose6d::learn::classify_detections(model, frame, depth, false, seed, result);
  });
  CLI::App app{"pose6d-learn: the pose6d commands that run the learn stage (train, estimate --method pointnet, "
               "locate --classify)",
               "pose6d-learn"};
  app.require_subcommand(1);
  pose6d::cli::add_train_options(app.add_subcommand("train"));
  pose6d::cli::add_estimate_command(app);
  pose6d::cli::add_locate_command(app);
  return pose6d::cli::run_cli(app, argc, argv);
}
