// The dataset's features as NumPy arrays beside it: written once, read back by eval when they
// still match what the code computes.
#include "coactive/eval/feature_arrays.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "coactive/core/error.h"
#include "coactive/core/files.h"
#include "coactive/features/feature_sets.h"
#include "coactive/features/features.h"

namespace coactive {

namespace {
constexpr char kMagic[] = "\x93NUMPY";
}  // namespace

void write_npy(const std::filesystem::path& path, const Eigen::MatrixXd& matrix) {
  std::ostringstream header;
  header << "{'descr': '<f8', 'fortran_order': False, 'shape': (" << matrix.rows() << ", " << matrix.cols() << "), }";
  std::string text = header.str();
  // Magic (6) + version (2) + length (2) + header, padded with spaces to a multiple of 64 and
  // ended by a newline.
  const std::size_t total = 10 + text.size() + 1;
  text.append((64 - total % 64) % 64, ' ');
  text.push_back('\n');
  std::string out(kMagic, 6);
  out.push_back('\x01');
  out.push_back('\x00');
  out.push_back(static_cast<char>(text.size() & 0xff));
  out.push_back(static_cast<char>((text.size() >> 8) & 0xff));
  out += text;
  // Row-major little-endian doubles (every supported platform is little-endian).
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = matrix;
  out.append(reinterpret_cast<const char*>(rows.data()), static_cast<std::size_t>(rows.size()) * sizeof(double));
  write_file_atomically(path, out, path.string());
}

Eigen::MatrixXd read_npy(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot read the file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 10 || bytes.compare(0, 6, std::string(kMagic, 6)) != 0)
    throw InputError(path.string(), "", "not a NumPy .npy file");
  const int major = static_cast<unsigned char>(bytes[6]);
  std::size_t length = 0, begin = 0;
  if (major == 1) {
    length = static_cast<unsigned char>(bytes[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    begin = 10;
  } else if (major == 2 && bytes.size() >= 12) {
    for (int b = 0; b < 4; ++b) length |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + b])) << (8 * b);
    begin = 12;
  } else {
    throw InputError(path.string(), "", "unsupported .npy format version " + std::to_string(major));
  }
  if (bytes.size() < begin + length) throw InputError(path.string(), "", "the .npy header is cut short");
  const std::string header = bytes.substr(begin, length);
  if (header.find("'descr': '<f8'") == std::string::npos || header.find("'fortran_order': False") == std::string::npos)
    throw InputError(path.string(), "", "expected a C-ordered array of little-endian doubles ('<f8')");
  const std::size_t shape = header.find("'shape': (");
  if (shape == std::string::npos) throw InputError(path.string(), "", "the .npy header has no shape");
  long long rows = 0, cols = 0;
  char comma = 0;
  std::istringstream dims(header.substr(shape + 10));
  if (!(dims >> rows >> comma) || comma != ',' || !(dims >> cols) || rows < 0 || cols < 0)
    throw InputError(path.string(), "", "expected a two-dimensional array");
  const std::size_t data = begin + length;
  const auto count = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  if (bytes.size() != data + count * sizeof(double))
    throw InputError(path.string(), "", "the file holds " + std::to_string(bytes.size() - data) + " bytes of data, the shape needs " +
                                            std::to_string(count * sizeof(double)));
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(rows, cols);
  std::memcpy(out.data(), bytes.data() + data, count * sizeof(double));
  return out;
}

namespace {

nlohmann::json arrays_index(const Dataset& dataset) {
  const std::vector<std::string> names = feature_names(dataset.vocabulary);
  nlohmann::json scenarios = nlohmann::json::array();
  Eigen::Index row = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) {
      std::vector<std::string> ids;
      for (const Trajectory& t : s.trajectories) ids.push_back(t.id);
      scenarios.push_back({{"task", task.id}, {"category", task.category}, {"scenario", s.id}, {"role", s.role},
                           {"split", s.split}, {"first_row", row}, {"rows", s.trajectories.size()}, {"trajectory_ids", ids}});
      row += static_cast<Eigen::Index>(s.trajectories.size());
    }
  return {{"format", "coactive-features"}, {"version", 1}, {"dataset", dataset.name}, {"feature_set", "paper"},
          {"rows", row}, {"names", names}, {"scenarios", scenarios}};
}

}  // namespace

void write_feature_arrays(const Dataset& dataset) {
  const nlohmann::json index = arrays_index(dataset);
  const auto rows = index["rows"].get<Eigen::Index>();
  const auto cols = static_cast<Eigen::Index>(index["names"].size());
  Eigen::MatrixXd features(rows, cols), labels(rows, 1);
  Eigen::Index row = 0;
  for (const Task& task : dataset.tasks)
    for (const Scenario& s : task.scenarios) {
      features.middleRows(row, s.raw_features.rows()) = s.raw_features;
      for (std::size_t i = 0; i < s.labels.size(); ++i) labels(row + static_cast<Eigen::Index>(i), 0) = s.labels[i];
      row += s.raw_features.rows();
    }
  write_npy(dataset.directory / "features.npy", features);
  write_npy(dataset.directory / "labels.npy", labels);
  write_file_atomically(dataset.directory / "features.json", index.dump(1) + "\n", "features.json");
}

FeaturizeReport featurize_dataset_cached(Dataset& dataset) {
  FeaturizeReport report;
  const std::filesystem::path npy = dataset.directory / "features.npy", json = dataset.directory / "features.json";
  if (std::filesystem::exists(npy) && std::filesystem::exists(json)) {
    try {
      const nlohmann::json saved = read_json_file(json);
      const nlohmann::json expected = arrays_index(dataset);
      for (const char* key : {"format", "version", "rows", "names", "scenarios"})
        if (!saved.contains(key) || saved[key] != expected[key])
          throw InputError(json.string(), key, "differs from the dataset and the code's feature table");
      const Eigen::MatrixXd features = read_npy(npy);
      if (features.rows() != expected["rows"].get<Eigen::Index>() ||
          features.cols() != static_cast<Eigen::Index>(expected["names"].size()))
        throw InputError(npy.string(), "", "its shape differs from features.json");
      Eigen::Index row = 0;
      for (Task& task : dataset.tasks)
        for (Scenario& s : task.scenarios) {
          const auto n = static_cast<Eigen::Index>(s.trajectories.size());
          // The code may have changed since the arrays were written: its features of the
          // scenario's first candidate must be the stored row.
          CollisionWorkspace workspace = s.world->make_workspace();
          const Eigen::VectorXd check = trajectory_features(*s.world, s.trajectories.front(), FeatureOptions{}, workspace);
          const Eigen::VectorXd stored = features.row(row).transpose();
          if (!((check - stored).cwiseAbs().array() <= 1e-9 * (1.0 + check.cwiseAbs().array())).all())
            throw InputError(npy.string(), task.id + "/" + s.id,
                             "the stored features of trajectory '" + s.trajectories.front().id +
                                 "' are not what this build computes");
          s.raw_features = features.middleRows(row, n);
          row += n;
        }
      report.from_arrays = true;
      return report;
    } catch (const InputError& stale) {
      report.stale = stale.what();
    }
  }
  featurize_dataset(dataset);
  return report;
}

}  // namespace coactive
