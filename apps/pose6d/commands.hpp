#pragma once
// Each subcommand of the pose6d CLI registers itself on the app. The commands parse options, call
// the library and print; they hold no algorithm.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pose6d/estimate/plane_locator.hpp"

namespace pose6d::cli {

void add_info_command(CLI::App& app);
void add_cloud_command(CLI::App& app);
void add_demo_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_locate_command(CLI::App& app);
void add_estimate_command(CLI::App& app);

// "a,b,c" -> numbers; n > 0 requires exactly n of them. Throws InvalidArgument naming the option.
std::vector<double> parse_numbers(const std::string& text, std::size_t n, const char* option);

// The plane locator's options, shared by locate and estimate (cmd_locate.cpp).
struct LocatorOptions {
  std::string preset = "standard";  // fast | standard | accurate (LocateParams's presets)
  std::string size;                 // "L,W" metres
  // Unset: the preset's value.
  std::optional<double> plane_threshold, eps;
  std::optional<int> iterations, min_points, decimation;
  int threads = 1;
  std::uint64_t seed = 0;
};
void add_locator_options(CLI::App* cmd, LocatorOptions& options);
LocateParams locator_params(const LocatorOptions& options);

}  // namespace pose6d::cli
