// A user program for the tests of the JSON-lines user protocol (docs/protocol.md).
// Modes (argv[1]): "height" scores each trajectory by the held object's highest point (lower
// is better, 5 at or below 0.85 m, 1 at or above 1.25 m, linear between); "wrong-count"
// answers one score too few; "exit" ends without answering; "not-json" answers garbage.
#include <algorithm>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "height";
  std::string line;
  while (std::getline(std::cin, line)) {
    const nlohmann::json request = nlohmann::json::parse(line);
    if (mode == "exit") return 0;
    if (mode == "not-json") {
      std::cout << "five stars\n" << std::flush;
      continue;
    }
    nlohmann::json scores = nlohmann::json::array();
    for (const auto& trajectory : request.at("trajectories").at("trajectories")) {
      double top = -1e9;
      for (const auto& w : trajectory.at("waypoints")) top = std::max(top, w.at("object").at("position")[2].get<double>());
      scores.push_back(std::clamp(5.0 - 4.0 * (top - 0.85) / 0.4, 1.0, 5.0));
    }
    if (mode == "wrong-count") scores.erase(scores.size() - 1);
    std::cout << nlohmann::json{{"id", request.at("id")}, {"scores", scores}}.dump() << "\n" << std::flush;
  }
  return 0;
}
