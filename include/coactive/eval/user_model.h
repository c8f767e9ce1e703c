#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <sys/types.h>
#include <vector>

#include "coactive/eval/dataset.h"

namespace coactive {

/// The judgement of a user standing in for a person in experiments: a score per trajectory
/// of a scenario, higher is better, on the Likert scale (1 to 5, fractions allowed).
class UserModel {
 public:
  virtual ~UserModel() = default;
  virtual std::string name() const = 0;
  /// True when the user can score any trajectory of the scenario, including ones the robot
  /// planned during the experiment (waypoint corrections); false for the dataset's labels.
  virtual bool scores_new_trajectories() const = 0;
  /// Scores of `trajectories` in `scenario`'s context, one each.
  /// @throws InputError when the user cannot score them (see scores_new_trajectories) or
  ///         answers badly
  virtual std::vector<double> score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) = 0;
  /// False when calls must not overlap (an external program answers one request at a time).
  virtual bool thread_safe() const { return true; }
};

/// The dataset's Likert labels as the user: scores the scenario's own candidates (by id) only.
class LabelUser : public UserModel {
 public:
  std::string name() const override { return "labels"; }
  bool scores_new_trajectories() const override { return false; }
  std::vector<double> score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) override;
};

/// A user whose judgement of a scenario's own candidates is computed once: the first call for
/// the scenario's whole candidate set (in its order) is passed to `inner` and remembered (per
/// scenario object); every other call is passed on. For users whose judgement is a function of
/// the trajectories (the simulated users, the rule and linear users), so that experiments which
/// ask the same user about the same dataset in many runs score it once.
class MemoizedUser : public UserModel {
 public:
  /// @pre inner outlives this user
  explicit MemoizedUser(UserModel& inner) : inner_(inner) {}
  std::string name() const override { return inner_.name(); }
  bool scores_new_trajectories() const override { return inner_.scores_new_trajectories(); }
  bool thread_safe() const override { return inner_.thread_safe(); }
  std::vector<double> score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) override;

 private:
  UserModel& inner_;
  std::mutex mutex_;
  std::map<const Scenario*, std::vector<double>> known_;
};

/// An external program as the user, spoken to by the JSON-lines protocol of docs/protocol.md:
/// one request per line on its standard input, one answer per line on its standard output.
class ExternalUser : public UserModel {
 public:
  /// Starts `command` with /bin/sh -c.
  /// @param timeout_seconds how long to wait for one answer
  /// @throws InputError naming "--user-command" when the program cannot be started
  explicit ExternalUser(std::string command, double timeout_seconds = 300.0);
  ~ExternalUser() override;
  ExternalUser(const ExternalUser&) = delete;
  ExternalUser& operator=(const ExternalUser&) = delete;

  std::string name() const override { return "external"; }
  bool scores_new_trajectories() const override { return true; }
  bool thread_safe() const override { return false; }
  /// @throws InputError naming the program and the request when it ends, times out, or
  ///         answers with anything but one finite score in [1, 5] per trajectory
  std::vector<double> score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) override;
  std::size_t requests() const { return requests_; }

 private:
  std::string read_line();
  /// Appends what the program has written, at most one chunk, to the buffer; the recv result
  /// (0 at its end of output). @throws InputError when the buffered answer passes 64 MiB
  long receive(int flags);
  std::string command_;
  double timeout_seconds_;
  int socket_ = -1;
  pid_t child_ = -1;
  std::size_t requests_ = 0;
  std::string buffer_;
};

inline constexpr int kUserProtocolVersion = 1;

}  // namespace coactive
