#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <regex>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "coactive/core/error.h"

namespace coactive::testing {

/// Folder with the vendors' URDFs (baxter/, pr2/), if present.
inline std::optional<std::filesystem::path> vendor_robots_dir() {
  const char* dir = std::getenv("COACTIVE_VENDOR_ROBOTS");
  std::filesystem::path path = dir ? dir : std::filesystem::path(COACTIVE_SOURCE_DIR) / ".." / "shared" / "robots";
  if (std::filesystem::is_regular_file(path / "pr2" / "pr2.urdf") &&
      std::filesystem::is_regular_file(path / "baxter" / "baxter.urdf"))
    return path;
  return std::nullopt;
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A fresh temporary folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::random_device device;
    path_ = std::filesystem::temp_directory_path() / ("coactive-test-" + std::to_string(device()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code error;
    std::filesystem::remove_all(path_, error);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto file = path_ / name;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << text;
    return file;
  }

 private:
  std::filesystem::path path_;
};

/// A pose at (x, y, z) with identity orientation.
inline Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(x, y, z);
  return pose;
}

/// A small valid scene: a PR2 with a table in front of it and a cup to place on it.
inline nlohmann::json minimal_scene() {
  return nlohmann::json::parse(R"({
    "name": "test-scene",
    "robot": {"model": "pr2", "arm": "right"},
    "objects": [
      {"name": "table", "shape": {"type": "box", "size": [0.8, 1.4, 0.75]},
       "pose": {"position": [0.85, 0.0, 0.375], "orientation": [0, 0, 0, 1]}, "attributes": [], "surface": true},
      {"name": "laptop", "shape": {"type": "box", "size": [0.3, 0.22, 0.025]},
       "pose": {"position": [0.72, -0.12, 0.7625], "orientation": [0, 0, 0, 1]}, "attributes": ["electronic"]}
    ],
    "manipulated": {"name": "cup", "shape": {"type": "cylinder", "radius": 0.04, "length": 0.12},
                    "attributes": ["liquid"], "grasp": {"position": [0, 0, -0.03]},
                    "goal": {"position": [0.62, 0.12, 0.811], "orientation": [0, 0, 0, 1]}},
    "table": "table"
  })");
}

/// Expects `statement` to throw an InputError whose message matches `pattern` (ECMAScript regex).
#define COACTIVE_EXPECT_INPUT_ERROR(statement, pattern)                                        \
  do {                                                                                         \
    try {                                                                                      \
      statement;                                                                               \
      ADD_FAILURE() << "expected an InputError matching /" << (pattern) << "/, nothing thrown"; \
    } catch (const ::coactive::InputError& error__) {                                          \
      EXPECT_TRUE(std::regex_search(std::string(error__.what()), std::regex(pattern)))         \
          << "message: " << error__.what() << "\n pattern: " << (pattern);                     \
    }                                                                                          \
  } while (false)

}  // namespace coactive::testing
