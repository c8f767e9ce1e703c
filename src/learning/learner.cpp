#include "coactive/learning/learner.h"

#include "coactive/core/error.h"

namespace coactive {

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

Eigen::VectorXd GeometricRanker::score(const CandidateSet& candidates) const {
  const auto& trajectories = *candidates.trajectories;
  Eigen::VectorXd s(static_cast<Eigen::Index>(trajectories.size()));
  for (std::size_t i = 0; i < trajectories.size(); ++i) s[static_cast<Eigen::Index>(i)] = -trajectories[i].joint_length;
  return s;
}

nlohmann::json save_model(const Learner& learner, const FeatureScaling& scaling) {
  return {{"format", "coactive-model"},
          {"version", kModelFormatVersion},
          {"learner", learner.name()},
          {"parameters", learner.parameters()},
          {"scaling", scaling.to_json()}};
}

std::unique_ptr<TrajectoryPreferencePerceptron> load_tpp_model(const JsonField& model,
                                                              const std::vector<std::string>& feature_names,
                                                              FeatureScaling& scaling) {
  model.allow_only({"format", "version", "learner", "parameters", "scaling"});
  if (model.at("format").as_string() != "coactive-model") model.at("format").fail("not a coactive model");
  if (model.at("version").as_number() != kModelFormatVersion)
    model.at("version").fail("this build reads model version " + std::to_string(kModelFormatVersion));
  if (model.at("learner").as_string() != "tpp") model.at("learner").fail("expected a \"tpp\" model");
  scaling = FeatureScaling::from_json(model.at("scaling"), feature_names);
  const JsonField parameters = model.at("parameters");
  parameters.allow_only({"w", "updates"});
  const std::vector<double> w = parameters.at("w").as_number_array();
  if (w.size() != feature_names.size()) parameters.at("w").fail("expected one weight per feature");
  auto learner = std::make_unique<TrajectoryPreferencePerceptron>(w.size());
  learner->set_weights(Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size())));
  return learner;
}

}  // namespace coactive
