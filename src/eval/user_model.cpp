#include "coactive/eval/user_model.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <map>
#include <sstream>
#include <thread>

#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "coactive/core/error.h"
#include "coactive/core/json_input.h"
#include "coactive/core/scene.h"

namespace coactive {

std::vector<double> LabelUser::score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) {
  std::map<std::string, double> labels;
  for (std::size_t i = 0; i < scenario.trajectories.size(); ++i) labels[scenario.trajectories[i].id] = scenario.labels[i];
  std::vector<double> out;
  for (const Trajectory& t : trajectories) {
    const auto found = labels.find(t.id);
    if (found == labels.end())
      throw InputError("", "user", "the dataset's labels cannot score trajectory '" + t.id + "' of scenario '" +
                                       scenario.id + "' (use a scoring user)");
    out.push_back(found->second);
  }
  return out;
}

std::vector<double> MemoizedUser::score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) {
  const bool own_set = trajectories.size() == scenario.trajectories.size() &&
                       std::equal(trajectories.begin(), trajectories.end(), scenario.trajectories.begin(),
                                  [](const Trajectory& a, const Trajectory& b) { return a.id == b.id; });
  if (!own_set) return inner_.score(scenario, trajectories);
  {
    std::lock_guard lock(mutex_);
    if (const auto found = known_.find(&scenario); found != known_.end()) return found->second;
  }
  std::vector<double> scores = inner_.score(scenario, trajectories);
  std::lock_guard lock(mutex_);
  known_[&scenario] = scores;
  return scores;
}

ExternalUser::ExternalUser(std::string command, double timeout_seconds)
    : command_(std::move(command)), timeout_seconds_(timeout_seconds) {
  if (command_.empty()) throw InputError("", "--user-command", "the command is empty");
  int sockets[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sockets) != 0)
    throw InputError("", "--user-command", std::string("cannot create a socket pair: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) {
    close(sockets[0]);
    close(sockets[1]);
    throw InputError("", "--user-command", std::string("cannot start the program: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Child: the socket's other end is its standard input and output; stderr is inherited. Its
    // own process group, so that whatever the shell starts is stopped with it.
    setpgid(0, 0);
    dup2(sockets[1], STDIN_FILENO);
    dup2(sockets[1], STDOUT_FILENO);
    execl("/bin/sh", "sh", "-c", command_.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  setpgid(pid, pid);  // also here: whichever of the two runs first
  close(sockets[1]);
  socket_ = sockets[0];
  child_ = pid;
}

ExternalUser::~ExternalUser() {
  if (socket_ >= 0) close(socket_);  // the program reads end of input and should exit
  if (child_ > 0) {
    int status = 0;
    for (int i = 0; i < 100; ++i) {
      if (waitpid(child_, &status, WNOHANG) == child_) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill(-child_, SIGKILL);  // the program's whole process group
    waitpid(child_, &status, 0);
  }
}

namespace {
std::string seconds_text(double seconds) {
  std::ostringstream s;
  s << seconds;
  return s.str();
}
}  // namespace

std::string ExternalUser::read_line() {
  const auto timeout_text = [this] { return seconds_text(timeout_seconds_); };
  const std::string source = "user program '" + command_ + "'";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds_);
  for (;;) {
    const auto newline = buffer_.find('\n');
    if (newline != std::string::npos) {
      std::string line = buffer_.substr(0, newline);
      buffer_.erase(0, newline + 1);
      return line;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0)
      throw InputError(source, "request " + std::to_string(requests_),
                       "no answer within " + timeout_text() + " s");
    pollfd p{socket_, POLLIN, 0};
    const int ready = poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno != EINTR)
      throw InputError(source, "request " + std::to_string(requests_), std::string("poll: ") + std::strerror(errno));
    if (ready <= 0) continue;
    const long n = receive(0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw InputError(source, "request " + std::to_string(requests_), "the program ended without answering");
  }
}

long ExternalUser::receive(int flags) {
  char chunk[65536];
  const ssize_t n = recv(socket_, chunk, sizeof chunk, flags);
  if (n > 0) buffer_.append(chunk, static_cast<std::size_t>(n));
  if (buffer_.size() > (std::size_t{64} << 20))
    throw InputError("user program '" + command_ + "'", "request " + std::to_string(requests_),
                     "an answer line longer than 64 MiB");
  return static_cast<long>(n);
}

std::vector<double> ExternalUser::score(const Scenario& scenario, const std::vector<Trajectory>& trajectories) {
  const std::string source = "user program '" + command_ + "'";
  const std::size_t id = ++requests_;
  const std::string field = "request " + std::to_string(id);
  const nlohmann::json request = {
      {"protocol", "coactive-user"},
      {"version", kUserProtocolVersion},
      {"request", "score"},
      {"id", id},
      {"scenario", scenario.id},
      {"environment", scenario.environment},
      {"object", scenario.object},
      {"scene", scene_to_json(scenario.scene)},
      {"trajectories", trajectory_set_to_json(scenario.scene.name, *scenario.robot, trajectories, nlohmann::json::object())}};
  const std::string line = request.dump() + "\n";
  // The request is sent while whatever the program writes meanwhile is read into the buffer: a
  // program that answers (or echoes) before it has read everything would otherwise block on a
  // full socket while this side blocks on sending to it. One that reads nothing meets the
  // timeout.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds_);
  for (std::size_t sent = 0; sent < line.size();) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0)
      throw InputError(source, field, "the program did not read its request within " + seconds_text(timeout_seconds_) + " s");
    pollfd p{socket_, POLLOUT | POLLIN, 0};
    const int ready = poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno != EINTR) throw InputError(source, field, std::string("poll: ") + std::strerror(errno));
    if (ready <= 0) continue;
    if (p.revents & POLLIN) receive(MSG_DONTWAIT);
    if (!(p.revents & (POLLOUT | POLLERR | POLLHUP))) continue;
    const ssize_t n = send(socket_, line.data() + sent, line.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
    if (n <= 0) throw InputError(source, field, "the program stopped reading its input");
    sent += static_cast<std::size_t>(n);
  }
  const std::string answer_line = read_line();
  nlohmann::json answer;
  try {
    answer = parse_json_text(answer_line, source);
  } catch (const InputError& e) {
    throw InputError(source, field, "the answer is not valid JSON (" + e.message() + ")");
  }
  const JsonField root(answer, source, field);
  root.allow_only({"id", "scores"});
  if (root.at("id").as_number() != static_cast<double>(id)) root.at("id").fail("expected the request's id " + std::to_string(id));
  const JsonField scores = root.at("scores");
  std::vector<double> out = scores.as_number_array();
  if (out.size() != trajectories.size())
    scores.fail("expected " + std::to_string(trajectories.size()) + " scores, got " + std::to_string(out.size()));
  for (std::size_t i = 0; i < out.size(); ++i)
    if (!(out[i] >= 1.0 && out[i] <= 5.0)) scores.at(i).fail("a score must be a number from 1 to 5");
  return out;
}

}  // namespace coactive
