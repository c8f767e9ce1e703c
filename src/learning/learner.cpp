#include "coactive/learning/learner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "coactive/core/error.h"
#include "coactive/learning/kernel_learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/learning/preference_learners.h"

namespace coactive {

std::vector<std::size_t> Learner::presentation(const CandidateSet& candidates, std::uint64_t tie_seed) const {
  return rank_by_score(score(candidates), tie_seed);
}

TrajectoryPreferencePerceptron::TrajectoryPreferencePerceptron(std::size_t dimensions)
    : w_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dimensions))) {}

Eigen::VectorXd TrajectoryPreferencePerceptron::score(const CandidateSet& candidates) const {
  return candidates.phi * w_;
}

void TrajectoryPreferencePerceptron::update(const FeedbackEvent& event) {
  w_ += event.phi_feedback - event.phi_top;
  ++updates_;
}

nlohmann::json TrajectoryPreferencePerceptron::parameters() const {
  return {{"w", std::vector<double>(w_.data(), w_.data() + w_.size())}, {"updates", updates_}};
}

nlohmann::json feedback_event_to_json(const FeedbackEvent& event) {
  auto vector = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  nlohmann::json out = {{"context", event.context},
                        {"kind", event.kind},
                        {"phi_top", vector(event.phi_top)},
                        {"phi_feedback", vector(event.phi_feedback)}};
  if (event.candidates) {
    nlohmann::json rows = nlohmann::json::array();
    for (Eigen::Index r = 0; r < event.candidates->rows(); ++r) rows.push_back(vector(event.candidates->row(r).transpose()));
    out["candidates"] = rows;
  }
  return out;
}

FeedbackEvent feedback_event_from_json(const JsonField& field, std::size_t dimensions) {
  field.allow_only({"context", "kind", "phi_top", "phi_feedback", "candidates"});
  auto vector = [dimensions](const JsonField& f) {
    const std::vector<double> values = f.as_number_array();
    if (values.size() != dimensions) f.fail("expected " + std::to_string(dimensions) + " feature values");
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
  };
  FeedbackEvent event;
  event.context = field.at("context").as_string();
  event.kind = field.at("kind").as_nonempty_string();
  event.phi_top = vector(field.at("phi_top"));
  event.phi_feedback = vector(field.at("phi_feedback"));
  if (const auto rows = field.find("candidates")) {
    auto matrix = std::make_shared<Eigen::MatrixXd>(static_cast<Eigen::Index>(rows->array_size()),
                                                    static_cast<Eigen::Index>(dimensions));
    for (std::size_t r = 0; r < rows->array_size(); ++r) matrix->row(static_cast<Eigen::Index>(r)) = vector(rows->at(r)).transpose();
    event.candidates = std::move(matrix);
  }
  return event;
}

nlohmann::json save_model(const Learner& learner, const FeatureScaling& scaling) {
  return {{"format", "coactive-model"},
          {"version", kModelFormatVersion},
          {"learner", learner.name()},
          {"parameters", learner.parameters()},
          {"scaling", scaling.to_json()}};
}

SavedLinearRanking::SavedLinearRanking(std::string learner, Eigen::VectorXd w, nlohmann::json parameters)
    : learner_(std::move(learner)), w_(std::move(w)), parameters_(std::move(parameters)) {}

std::string read_model_header(const JsonField& model, const std::vector<std::string>& feature_names, FeatureScaling& scaling,
                              const std::vector<std::string>& learners) {
  model.allow_only({"format", "version", "learner", "parameters", "scaling"});
  if (model.at("format").as_string() != "coactive-model") model.at("format").fail("not a coactive model");
  if (model.at("version").as_number() != kModelFormatVersion)
    model.at("version").fail("this build reads model version " + std::to_string(kModelFormatVersion));
  const std::string learner = model.at("learner").as_string();
  if (std::find(learners.begin(), learners.end(), learner) == learners.end()) {
    std::string expected;
    for (const std::string& name : learners) expected += (expected.empty() ? "\"" : ", \"") + name + "\"";
    model.at("learner").fail("expected a model of " + expected + ", got \"" + learner + "\"");
  }
  scaling = FeatureScaling::from_json(model.at("scaling"), feature_names);
  return learner;
}

namespace {

/// read_model_header, then one weight per feature in the parameters' `w`; the learner's name
/// and weights.
std::pair<std::string, Eigen::VectorXd> read_saved_weights(const JsonField& model, const std::vector<std::string>& feature_names,
                                                           FeatureScaling& scaling, const std::vector<std::string>& learners,
                                                           std::initializer_list<std::string_view> parameter_keys) {
  const std::string learner = read_model_header(model, feature_names, scaling, learners);
  const JsonField parameters = model.at("parameters");
  parameters.allow_only(parameter_keys);
  const std::vector<double> w = parameters.at("w").as_number_array();
  if (w.size() != feature_names.size()) parameters.at("w").fail("expected one weight per feature");
  return {learner, Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()))};
}

}  // namespace

std::unique_ptr<TrajectoryPreferencePerceptron> load_tpp_model(const JsonField& model,
                                                              const std::vector<std::string>& feature_names,
                                                              FeatureScaling& scaling) {
  const auto [learner, w] = read_saved_weights(model, feature_names, scaling, {"tpp"}, {"w", "updates", "dataset"});
  auto tpp = std::make_unique<TrajectoryPreferencePerceptron>(static_cast<std::size_t>(w.size()));
  tpp->set_weights(w);
  return tpp;
}

namespace {

Eigen::VectorXd vector_of(const JsonField& field, std::size_t size, const char* what) {
  const std::vector<double> values = field.as_number_array();
  if (values.size() != size) field.fail(std::string("expected ") + what);
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

std::size_t count_of(const JsonField& field) {
  const double value = field.as_number();
  if (!(value >= 0.0) || value != std::floor(value) || value > 1e15) field.fail("expected a whole number >= 0");
  return static_cast<std::size_t>(value);
}

std::unique_ptr<Learner> load_averaged_perceptron(const JsonField& model, const std::vector<std::string>& feature_names,
                                                  FeatureScaling& scaling) {
  const auto [learner, w] =
      read_saved_weights(model, feature_names, scaling, {"tpp-averaged"}, {"w", "last", "sum", "updates", "dataset"});
  const JsonField parameters = model.at("parameters");
  const std::size_t n = feature_names.size();
  auto out = std::make_unique<AveragedPerceptron>(n);
  const std::size_t updates = count_of(parameters.at("updates"));
  const Eigen::VectorXd sum = vector_of(parameters.at("sum"), n, "one value per feature");
  if (updates > 0 && ((sum / static_cast<double>(updates)) - w).lpNorm<Eigen::Infinity>() > 1e-9 * (1.0 + w.lpNorm<Eigen::Infinity>()))
    parameters.at("w").fail("is not sum / updates (the file was edited)");
  out->set_state(vector_of(parameters.at("last"), n, "one value per feature"), sum, updates);
  return out;
}

/// A BayesianPreferenceLearner restored from the parameters() it saved, over n weights: the
/// prior and noise read from them into `options` (whose name and activity are kept), then the
/// mean, covariance and update count.
std::unique_ptr<BayesianPreferenceLearner> read_belief(const JsonField& parameters, std::size_t n, BayesianPreferenceOptions options) {
  parameters.allow_only({"w", "covariance", "prior_variance", "noise", "updates", "dataset"});
  const Eigen::VectorXd w = vector_of(parameters.at("w"), n, "one weight per feature");
  options.prior_variance = vector_of(parameters.at("prior_variance"), n, "one value per feature");
  if (!(options.prior_variance.array() > 0.0).all()) parameters.at("prior_variance").fail("every variance must be positive");
  options.noise = parameters.at("noise").as_number();
  if (!(options.noise > 0.0)) parameters.at("noise").fail("must be a positive number");
  const Eigen::VectorXd lower = vector_of(parameters.at("covariance"), n * (n + 1) / 2,
                                          "the lower triangle of the covariance, n (n + 1) / 2 values row by row");
  Eigen::MatrixXd covariance(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  Eigen::Index k = 0;
  for (Eigen::Index r = 0; r < covariance.rows(); ++r)
    for (Eigen::Index c = 0; c <= r; ++c) covariance(r, c) = covariance(c, r) = lower[k++];
  if (!(covariance.diagonal().array() >= 0.0).all()) parameters.at("covariance").fail("a variance is negative");
  auto out = std::make_unique<BayesianPreferenceLearner>(options);
  out->set_belief(w, covariance, count_of(parameters.at("updates")));
  return out;
}

std::unique_ptr<Learner> load_bayesian(const JsonField& model, const std::vector<std::string>& feature_names,
                                       FeatureScaling& scaling) {
  BayesianPreferenceOptions options;
  options.name = read_model_header(model, feature_names, scaling, {"bayes", "bayes-blocks", "bayes-active"});
  options.active = options.name == "bayes-active";
  return read_belief(model.at("parameters"), feature_names.size(), options);
}

std::unique_ptr<Learner> load_kernel(const JsonField& model, const std::vector<std::string>& feature_names,
                                     FeatureScaling& scaling) {
  read_model_header(model, feature_names, scaling, {"bayes-kernel"});
  const JsonField parameters = model.at("parameters");
  parameters.allow_only({"features", "belief", "dataset"});
  const JsonField features = parameters.at("features");
  features.allow_only({"count", "length_scale", "variance", "seed"});
  RandomFourierFeatures random;
  random.count = count_of(features.at("count"));
  if (random.count == 0 || random.count > 100000) features.at("count").fail("expected 1 to 100000 random features");
  random.length_scale = features.at("length_scale").as_number();
  if (!(random.length_scale > 0.0)) features.at("length_scale").fail("must be a positive number");
  random.variance = features.at("variance").as_number();
  if (!(random.variance > 0.0)) features.at("variance").fail("must be a positive number");
  if (!features.at("seed").value().is_number_unsigned()) features.at("seed").fail("expected a whole number >= 0");
  random.seed = features.at("seed").value().get<std::uint64_t>();
  auto out = std::make_unique<KernelPreferenceLearner>(std::vector<std::string>(feature_names.size(), "phi"), random);
  BayesianPreferenceOptions options = out->belief().options();
  const auto belief = read_belief(parameters.at("belief"), feature_names.size() + random.count, options);
  out->belief() = *belief;
  return out;
}

}  // namespace

std::unique_ptr<Learner> load_model(const JsonField& model, const std::vector<std::string>& feature_names,
                                    FeatureScaling& scaling) {
  if (model.has("learner") && model.at("learner").value() == "tpp") return load_tpp_model(model, feature_names, scaling);
  if (model.has("learner") && model.at("learner").value() == "tpp-averaged")
    return load_averaged_perceptron(model, feature_names, scaling);
  if (model.has("learner") && (model.at("learner").value() == "bayes" || model.at("learner").value() == "bayes-blocks" ||
                                 model.at("learner").value() == "bayes-active"))
    return load_bayesian(model, feature_names, scaling);
  if (model.has("learner") && model.at("learner").value() == "bayes-kernel") return load_kernel(model, feature_names, scaling);
  auto [learner, w] = read_saved_weights(model, feature_names, scaling,
                                         {"tpp", "tpp-averaged", "bayes", "bayes-blocks", "bayes-active", "mmp-online", "oracle-svm"},
                                         {"w", "c", "epsilon", "samples", "dataset"});
  return std::make_unique<SavedLinearRanking>(learner, std::move(w), model.at("parameters").value());
}

}  // namespace coactive
