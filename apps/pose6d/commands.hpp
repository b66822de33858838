#pragma once
// Each subcommand of the pose6d CLI registers itself on the app. The commands parse options, call
// the library and print; they hold no algorithm.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/estimate/estimator.hpp"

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
void add_train_command(CLI::App& app);  // the learn stage; says so when the build has none

// "a,b,c" -> numbers; n > 0 requires exactly n of them. Throws InvalidArgument naming the option.
std::vector<double> parse_numbers(const std::string& text, std::size_t n, const char* option);

// An estimator's parameters as options: --name-with-dashes for each ParamSpec of the methods
// (their union for `estimate --method`), filled into `values` by name (cmd_locate.cpp).
void add_method_options(CLI::App* cmd, const std::vector<estimate::MethodInfo>& methods, estimate::ParamValues& values);
// The values given on the command line (the empty ones dropped).
estimate::ParamValues given_values(const estimate::ParamValues& values);

}  // namespace pose6d::cli
