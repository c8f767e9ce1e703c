#pragma once

#include <filesystem>
#include <string>

#include <Eigen/Core>

#include "coactive/eval/dataset.h"

namespace coactive {

/// A matrix of doubles as a NumPy .npy file (format 1.0, '<f8', C order): what numpy.load reads.
/// @throws InputError naming `path` when it cannot be written
void write_npy(const std::filesystem::path& path, const Eigen::MatrixXd& matrix);

/// Reads write_npy's files (2-D '<f8' arrays in C order, format 1.0 or 2.0).
/// @throws InputError naming `path` for another format or a short file
Eigen::MatrixXd read_npy(const std::filesystem::path& path);

/// The paper's features of every candidate of a featurised dataset, kept beside it:
/// DIR/features.npy (one row per candidate, tasks and scenarios in suite order), DIR/labels.npy
/// (one column, the Likert labels) and DIR/features.json (format "coactive-features", version,
/// the feature names, and per scenario its task, id, role, split, category, first row, row
/// count and trajectory ids), so that Python can open them and eval need not featurise again.
/// @pre featurize_dataset(dataset) was called
void write_feature_arrays(const Dataset& dataset);

/// How featurize_dataset came by the features.
struct FeaturizeReport {
  bool from_arrays = false;  ///< read from DIR/features.npy
  /// Why the arrays beside the dataset were not used (empty: used, or there were none).
  std::string stale;
};

/// Fills every scenario's raw_features: from the arrays beside the dataset when they are
/// there and still hold (same feature names and scenario layout, and the first candidate of
/// every scenario recomputed equal to its row), else by computing them (all cores).
FeaturizeReport featurize_dataset_cached(Dataset& dataset);

}  // namespace coactive
