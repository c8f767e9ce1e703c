#pragma once

#include <string>
#include <vector>

#include "coactive/eval/user_model.h"
#include "coactive/suites/expert.h"

namespace coactive {

/// A simulated expert (docs/expert.md) as the user of an experiment: its noiseless utility is
/// the user's score, for the scenario's candidates and for any trajectory planned during the
/// experiment. The detour of a new trajectory is measured against the scenario's shortest
/// candidate (or itself when shorter), as for the candidates themselves.
class ExpertUser : public UserModel {
 public:
  explicit ExpertUser(std::string name, ExpertProfile profile) : name_(std::move(name)), expert_(std::move(profile)) {}
  std::string name() const override { return name_; }
  bool scores_new_trajectories() const override { return true; }
  std::vector<double> score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) override;

 private:
  std::string name_;
  SimulatedExpert expert_;
};

}  // namespace coactive
