#pragma once

// The command line of the coactive tool (not installed): every command's options with its
// CLI11 subcommand, registered by add_commands (command_line.cpp, which with main.cpp is all
// that includes CLI11); main.cpp parses the arguments and runs the command chosen.

#include <string>
#include <vector>

#include "commands.h"

namespace CLI {
class App;
}

namespace coactive::cli {

/// Every command's options, filled in by the parse, with its subcommand (chosen when it
/// converts to true).
struct CommandLine {
  CommonOptions common;
  std::vector<std::string> package_paths;  // --package-path as given
  SceneCommandOptions run_options;
  CLI::App* run = nullptr;
  SampleCommandOptions sample_options;
  CLI::App* sample = nullptr;
  BenchSampleOptions bench_sample_options;
  CLI::App* bench_sample = nullptr;
  BenchRestartOptions bench_restart_options;
  CLI::App* bench_restart = nullptr;
  BenchServeOptions bench_serve_options;
  CLI::App* bench_serve = nullptr;
  BenchLoadOptions bench_load_options;
  CLI::App* bench_load = nullptr;
  ServeCommandOptions serve_options;
  CLI::App* serve = nullptr;
  FeaturesCommandOptions features_options;
  CLI::App* features = nullptr;
  bool table_markdown = false;
  CLI::App* feature_table = nullptr;
  EvalCommandOptions eval_options;
  CLI::App* eval = nullptr;
  EvalCommandOptions train_options;
  std::string train_out;
  double train_mmp_c = 1.0;
  CLI::App* train = nullptr;
  RankCommandOptions rank_options;
  CLI::App* rank = nullptr;
  ExplainCommandOptions explain_options;
  CLI::App* explain = nullptr;
  ExperimentCommandOptions experiment_options;
  CLI::App* experiment = nullptr;
  ExperimentCommandOptions report_options;
  CLI::App* report = nullptr;
  DatasetBuildCommandOptions dataset_options;
  CLI::App* dataset_build = nullptr;
  std::string featurize_directory;
  CLI::App* dataset_featurize = nullptr;
  SceneCommandOptions check_options;
  CLI::App* check = nullptr;
  SuiteCommandOptions suite_list_options;
  CLI::App* suite_list = nullptr;
  SuiteCommandOptions suite_scenes_options;
  CLI::App* suite_scenes = nullptr;
  RobotSelection info_selection;
  CLI::App* info = nullptr;
  RobotSelection fk_selection;
  std::string joint_values;
  CLI::App* fk = nullptr;
};

/// Registers the common options and every command on `app`, their values bound to `line`.
void add_commands(CLI::App& app, CommandLine& line);

}  // namespace coactive::cli
