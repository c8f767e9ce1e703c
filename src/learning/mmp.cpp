// dlib's structural SVM headers are slow to compile: they are kept to this file.
#include "coactive/learning/mmp.h"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include <dlib/svm.h>

namespace coactive {
namespace {

using DlibVector = dlib::matrix<double, 0, 1>;

/// The structural SVM of maximum margin planning over finite output sets.
template <typename Sample>
class MarginProblem : public dlib::structural_svm_problem<DlibVector> {
 public:
  MarginProblem(const std::vector<Sample>& samples, long dimensions) : samples_(samples), dimensions_(dimensions) {}
  long get_num_dimensions() const override { return dimensions_; }
  long get_num_samples() const override { return static_cast<long>(samples_.size()); }
  void get_truth_joint_feature_vector(long idx, feature_vector_type& psi) const override {
    psi = to_dlib(samples_[static_cast<std::size_t>(idx)].truth);
  }
  void separation_oracle(const long idx, const matrix_type& current, scalar_type& loss,
                         feature_vector_type& psi) const override {
    const Sample& s = samples_[static_cast<std::size_t>(idx)];
    const Eigen::Map<const Eigen::VectorXd> w(current.begin(), current.size());
    const Eigen::Index presented = s.candidates ? s.candidates->rows() : 0;
    Eigen::VectorXd value(presented + 2);
    if (presented > 0) value.head(presented) = candidate_scores(*s.candidates, w);
    value[presented] = s.top.dot(w);
    value[presented + 1] = s.truth.dot(w);
    value += s.loss;
    Eigen::Index best = 0;
    for (Eigen::Index r = 1; r < value.size(); ++r)
      if (value[r] > value[best]) best = r;  // first maximum: deterministic
    loss = s.loss[best];
    psi = to_dlib(best < presented ? Eigen::VectorXd(s.candidates->row(best).transpose())
                  : best == presented ? s.top
                                      : s.truth);
  }

 private:
  /// candidates * w, computed once per candidate matrix and w: the events of one scenario
  /// share their candidate matrix, and dlib asks for every sample under the same w in turn.
  const Eigen::VectorXd& candidate_scores(const Eigen::MatrixXd& candidates, const Eigen::Map<const Eigen::VectorXd>& w) const {
    if (cached_w_.size() != w.size() || cached_w_ != w) {
      cached_w_ = w;
      scores_.clear();
    }
    auto [at, inserted] = scores_.try_emplace(&candidates);
    if (inserted) at->second = candidates * w;
    return at->second;
  }
  static DlibVector to_dlib(const Eigen::VectorXd& v) {
    DlibVector out(v.size());
    for (Eigen::Index j = 0; j < v.size(); ++j) out(j) = v[j];
    return out;
  }
  const std::vector<Sample>& samples_;
  long dimensions_;
  mutable Eigen::VectorXd cached_w_;
  mutable std::unordered_map<const Eigen::MatrixXd*, Eigen::VectorXd> scores_;
};

}  // namespace

MaxMarginPlanning::MaxMarginPlanning(std::size_t dimensions, double c, double epsilon)
    : w_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dimensions))), c_(c), epsilon_(epsilon) {
  if (!(c > 0.0)) throw std::invalid_argument("MaxMarginPlanning: C must be positive");
  if (!(epsilon > 0.0)) throw std::invalid_argument("MaxMarginPlanning: epsilon must be positive");
}

void MaxMarginPlanning::add(const FeedbackEvent& event) {
  const Eigen::Index dims = w_.size();
  if (event.phi_feedback.size() != dims || event.phi_top.size() != dims ||
      (event.candidates && event.candidates->cols() != dims))
    throw std::invalid_argument("MaxMarginPlanning: feature dimensions differ from the model's");
  Sample s;
  s.candidates = event.candidates;
  s.top = event.phi_top;
  s.truth = event.phi_feedback;
  const Eigen::Index presented = s.candidates ? s.candidates->rows() : 0;
  s.loss.resize(presented + 2);
  if (presented > 0) s.loss.head(presented) = (s.candidates->rowwise() - s.truth.transpose()).rowwise().norm();
  s.loss[presented] = (s.top - s.truth).norm();
  s.loss[presented + 1] = 0.0;
  samples_.push_back(std::move(s));
}

void MaxMarginPlanning::retrain() {
  if (samples_.empty()) return;
  MarginProblem<Sample> problem(samples_, w_.size());
  problem.set_c(c_);
  // The tolerance is relative to the losses' scale (which grows with the feature count): the
  // solver stops when the risk is within epsilon times the mean largest loss of its optimum.
  double scale = 0.0;
  for (const Sample& sample : samples_) scale += sample.loss.maxCoeff();
  scale /= static_cast<double>(samples_.size());
  problem.set_epsilon(epsilon_ * std::max(scale, 1e-12));
  problem.set_max_cache_size(0);  // every oracle call is cheap: no cache, and no cache-order effects
  DlibVector w;
  dlib::oca solver;
  solver(problem, w);
  for (Eigen::Index j = 0; j < w_.size(); ++j) w_[j] = w(j);
}

void MaxMarginPlanning::update(const FeedbackEvent& event) {
  add(event);
  if (deferred_)
    stale_ = true;
  else
    retrain();
}

void MaxMarginPlanning::set_deferred(bool deferred) {
  deferred_ = deferred;
  if (!deferred_ && stale_) {
    retrain();
    stale_ = false;
  }
}

void MaxMarginPlanning::pretrain(const std::vector<FeedbackEvent>& events) {
  if (events.empty()) return;
  for (const FeedbackEvent& event : events) add(event);
  retrain();
}

nlohmann::json MaxMarginPlanning::parameters() const {
  return {{"w", std::vector<double>(w_.data(), w_.data() + w_.size())},
          {"c", c_},
          {"epsilon", epsilon_},
          {"samples", samples_.size()}};
}

}  // namespace coactive
