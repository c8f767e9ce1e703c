// dlib's random forest regression, kept to this file (its headers are slow to compile).
#include "coactive/learning/forest_ranking.h"

#include <numeric>
#include <sstream>

#include <dlib/base64.h>
#include <dlib/random_forest.h>

#include "coactive/core/error.h"

namespace coactive {

struct OracleForest::Forest {
  dlib::random_forest_regression_function<dlib::dense_feature_extractor> function;
};

namespace {
using Sample = dlib::matrix<double, 0, 1>;

Sample sample_of(const Eigen::MatrixXd& phi, Eigen::Index row) {
  Sample x(phi.cols());
  for (Eigen::Index j = 0; j < phi.cols(); ++j) x(j) = phi(row, j);
  return x;
}
}  // namespace

OracleForest::OracleForest(const std::vector<LabelledSet>& training, ForestOptions options)
    : forest_(std::make_unique<Forest>()), options_(std::move(options)) {
  std::vector<Sample> x;
  std::vector<double> y;
  for (const LabelledSet& set : training) {
    dimensions_ = static_cast<std::size_t>(set.phi.cols());
    if (set.labels.empty()) continue;
    const double mean = std::accumulate(set.labels.begin(), set.labels.end(), 0.0) / static_cast<double>(set.labels.size());
    for (Eigen::Index i = 0; i < set.phi.rows(); ++i) {
      x.push_back(sample_of(set.phi, i));
      y.push_back(set.labels[static_cast<std::size_t>(i)] - mean);
    }
  }
  if (x.empty()) return;  // nothing to learn: every score 0
  dlib::random_forest_regression_trainer<dlib::dense_feature_extractor> trainer;
  trainer.set_num_trees(options_.trees);
  trainer.set_min_samples_per_leaf(options_.min_samples_per_leaf);
  trainer.set_feature_subsampling_fraction(options_.feature_fraction);
  trainer.set_seed(options_.seed);
  forest_->function = trainer.train(x, y);
}

OracleForest::~OracleForest() = default;

OracleForest::OracleForest(const OracleForest& other)
    : forest_(std::make_unique<Forest>(*other.forest_)), options_(other.options_), dimensions_(other.dimensions_) {}

Eigen::VectorXd OracleForest::score(const CandidateSet& candidates) const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(candidates.phi.rows());
  if (forest_->function.get_num_trees() == 0) return out;
  if (static_cast<std::size_t>(candidates.phi.cols()) != dimensions_)
    throw InputError("", "features",
                     "the forest was trained on " + std::to_string(dimensions_) + " features, the candidates have " +
                         std::to_string(candidates.phi.cols()));
  for (Eigen::Index i = 0; i < candidates.phi.rows(); ++i) out[i] = forest_->function(sample_of(candidates.phi, i));
  return out;
}

nlohmann::json OracleForest::parameters() const {
  std::ostringstream raw;
  using dlib::serialize;  // the forest's own is a friend, found by argument-dependent lookup
  serialize(forest_->function, raw);
  std::istringstream in(raw.str());
  std::ostringstream encoded;
  dlib::base64().encode(in, encoded);
  std::string text = encoded.str();
  std::erase(text, '\n');
  std::erase(text, '\r');
  return {{"trees", options_.trees},
          {"min_samples_per_leaf", options_.min_samples_per_leaf},
          {"feature_fraction", options_.feature_fraction},
          {"seed", options_.seed},
          {"features", dimensions_},
          {"forest", text}};
}

std::unique_ptr<OracleForest> OracleForest::from_parameters(const JsonField& parameters, std::size_t dimensions) {
  parameters.allow_only({"trees", "min_samples_per_leaf", "feature_fraction", "seed", "features", "forest", "dataset"});
  std::unique_ptr<OracleForest> out(new OracleForest());
  out->forest_ = std::make_unique<Forest>();
  out->options_.trees = static_cast<std::size_t>(parameters.at("trees").as_number());
  out->options_.min_samples_per_leaf = static_cast<std::size_t>(parameters.at("min_samples_per_leaf").as_number());
  out->options_.feature_fraction = parameters.at("feature_fraction").as_number();
  out->options_.seed = parameters.at("seed").as_nonempty_string();
  const double features = parameters.at("features").as_number();
  if (features != static_cast<double>(dimensions))
    parameters.at("features").fail("the forest was trained on " + std::to_string(static_cast<long long>(features)) +
                                   " features, the model's scaling has " + std::to_string(dimensions));
  out->dimensions_ = dimensions;
  const JsonField forest = parameters.at("forest");
  if (!forest.value().is_string()) forest.fail("expected the forest as a base64 string");
  try {
    std::istringstream encoded(forest.value().get<std::string>());
    std::ostringstream raw;
    dlib::base64().decode(encoded, raw);
    std::istringstream in(raw.str());
    using dlib::deserialize;
    deserialize(out->forest_->function, in);
  } catch (const std::exception& e) {
    forest.fail(std::string("not a forest this build can read (") + e.what() + ")");
  }
  if (out->forest_->function.get_num_trees() > 0 && out->forest_->function.get_feature_extractor().max_num_feats() != dimensions)
    forest.fail("the forest reads " + std::to_string(out->forest_->function.get_feature_extractor().max_num_feats()) +
                " features, not " + std::to_string(dimensions));
  return out;
}

}  // namespace coactive
