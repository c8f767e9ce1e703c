#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace coactive::cli {

/// Options every command shares.
struct CommonOptions {
  bool json = false;
  std::vector<std::filesystem::path> package_paths;  ///< --package-path and COACTIVE_PACKAGE_PATH
};

struct RobotSelection {
  std::string robot = "pr2";
  std::string arm = "right";
  std::string chain;  ///< "BASE:TIP" or empty
};

struct SceneCommandOptions {
  std::string scene_file;  ///< empty: the built-in default scene
  std::uint64_t seed = 1;
};

/// Each returns the process exit code; bad input throws InputError (exit 2, handled in main).
int run_main_job(const SceneCommandOptions& options, const CommonOptions& common);
int run_scene_check(const SceneCommandOptions& options, const CommonOptions& common);
int run_robot_info(const RobotSelection& selection, const CommonOptions& common);
int run_fk(const RobotSelection& selection, const std::string& joint_values, const CommonOptions& common);

}  // namespace coactive::cli
