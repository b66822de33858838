#pragma once
// Each subcommand of the pose6d CLI registers itself on the app. The commands parse options, call
// the library and print; they hold no algorithm.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/estimate/estimator.hpp"
#include "pose6d/geometry/depth_projection.hpp"

namespace pose6d::cli {

void add_info_command(CLI::App& app);
void add_cloud_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_locate_command(CLI::App& app);
void add_estimate_command(CLI::App& app);
void add_merge_command(CLI::App& app);
void add_register_command(CLI::App& app);
void add_track_command(CLI::App& app);
void add_train_command(CLI::App& app);  // the learn stage; says so when the build has none

// The commands that need the learn stage (train, estimate --method pointnet, locate --classify) run
// in pose6d-learn, which links it (libtorch takes seconds to load, so pose6d does not):
// whether this command line is one of them, and running pose6d-learn from this program's folder
// with the same arguments (learn_program.cpp). Throws InvalidArgument when the build has no learn stage.
bool needs_learn_program(int argc, char** argv);
[[noreturn]] void run_learn_program(const std::vector<std::string>& args);
// Runs pose6d-learn with `args` as a child and waits: its exit code, or -1 when the build has none.
int run_learn_program_and_wait(const std::vector<std::string>& args);

// locate --classify: labels the located objects with the model folder's classifier (an empty folder:
// the shipped model), with the locate parameters' deprojection, threads and seed. pose6d-learn sets it
// (learn::classify_detections); unset in pose6d, which hands such a command line to pose6d-learn.
using ClassifyObjects = std::function<void(const std::string& model_dir, const estimate::Frame& frame,
                                           const geometry::DeprojectParams& depth, int threads, std::uint64_t seed,
                                           estimate::EstimateResult& result)>;
void set_classify_objects(ClassifyObjects f);

// "a,b,c" -> numbers; n > 0 requires exactly n of them. Throws InvalidArgument naming the option.
std::vector<double> parse_numbers(const std::string& text, std::size_t n, const char* option);

// An estimator's parameters as options: --name-with-dashes for each ParamSpec of the methods
// (their union for `estimate --method`), filled into `values` by name (cmd_locate.cpp).
void add_method_options(CLI::App* cmd, const std::vector<estimate::MethodInfo>& methods, estimate::ParamValues& values);
// The values given on the command line (the empty ones dropped).
estimate::ParamValues given_values(const estimate::ParamValues& values);

}  // namespace pose6d::cli
