// dlib's SVM headers are slow to compile: they are kept to this file.
#include "coactive/learning/svm_rank.h"

#include <set>

#include <dlib/svm.h>

namespace coactive {

OracleSvm::OracleSvm(const std::vector<LabelledSet>& training, double c) : c_(c) {
  using Sample = dlib::matrix<double, 0, 1>;
  std::vector<dlib::ranking_pair<Sample>> queries;
  Eigen::Index dims = 0;
  for (const LabelledSet& set : training) {
    dims = set.phi.cols();
    const std::set<double> levels(set.labels.begin(), set.labels.end());
    for (auto level = std::next(levels.begin()); level != levels.end(); ++level) {
      dlib::ranking_pair<Sample> pair;
      for (Eigen::Index i = 0; i < set.phi.rows(); ++i) {
        Sample x(set.phi.cols());
        for (Eigen::Index j = 0; j < set.phi.cols(); ++j) x(j) = set.phi(i, j);
        (set.labels[static_cast<std::size_t>(i)] >= *level ? pair.relevant : pair.nonrelevant).push_back(x);
      }
      queries.push_back(std::move(pair));
    }
  }
  w_ = Eigen::VectorXd::Zero(dims);
  if (queries.empty()) return;  // no query has two label levels: nothing to learn, all scores 0
  dlib::svm_rank_trainer<dlib::linear_kernel<Sample>> trainer;
  trainer.set_c(c);
  const auto decision = trainer.train(queries);
  const Sample& w = decision.basis_vectors(0);
  for (Eigen::Index j = 0; j < dims; ++j) w_[j] = w(j);
}

nlohmann::json OracleSvm::parameters() const {
  return {{"w", std::vector<double>(w_.data(), w_.data() + w_.size())}, {"c", c_}};
}

}  // namespace coactive
