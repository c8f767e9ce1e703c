// The user-study routes: GET /api/study, /api/study.csv and /api/study/table.
#include "service_parts.h"

namespace coactive {

using namespace server_detail;

ApiResponse Service::study_route(const std::string& method, const std::vector<std::string>& parts) {
  ApiResponse response;
  const std::size_t n = parts.size();
  auto allow = [&](const char* wanted) {
    if (method != wanted) throw ApiError(405, method + " is not allowed here; use " + wanted);
  };
  if (n > 3 || (n == 3 && (parts[1] != "study" || parts[2] != "table"))) throw ApiError(404, "no such route");
  allow("GET");
  const std::vector<StudyRecord> records = store_.study_records();
  std::map<std::pair<std::string, int>, std::vector<double>> cross;
  for (const CrossScoreRecord& c : store_.cross_scores()) cross[{c.session, c.task}].push_back(c.score);
  auto cross_mean = [&](const StudyRecord& r) {
    const auto it = cross.find({r.session, r.task});
    return it == cross.end() ? std::numeric_limits<double>::quiet_NaN() : mean_of(it->second);
  };
  if (parts[1] == "study.csv") {
    std::ostringstream csv;
    csv << std::setprecision(10)
        << "user,session,task,scene,rerank_feedbacks,waypoint_feedbacks,seconds_to_satisfaction,self_score,cross_score,"
           "cross_ratings\n";
    for (const StudyRecord& r : records) {
      const double c = cross_mean(r);
      const auto it = cross.find({r.session, r.task});
      csv << csv_escape(r.user) << "," << r.session << "," << r.task << "," << csv_escape(r.scene) << "," << r.reranks
          << "," << r.waypoints << "," << r.seconds << "," << r.self_score << ",";
      if (std::isfinite(c)) csv << c;
      csv << "," << (it == cross.end() ? 0 : it->second.size()) << "\n";
    }
    response.content_type = "text/csv";
    response.raw = csv.str();
    response.headers["Content-Disposition"] = "attachment; filename=\"coactive-study.csv\"";
    return response;
  }
  // Per user: mean and standard deviation over their satisfied tasks.
  struct Columns {
    std::vector<double> reranks, waypoints, minutes, self, cross;
  };
  std::map<std::string, Columns> users;
  nlohmann::json rows = nlohmann::json::array();
  for (const StudyRecord& r : records) {
    Columns& c = users[r.user];
    c.reranks.push_back(r.reranks);
    c.waypoints.push_back(r.waypoints);
    c.minutes.push_back(r.seconds / 60.0);
    c.self.push_back(r.self_score);
    const double x = cross_mean(r);
    if (std::isfinite(x)) c.cross.push_back(x);
    rows.push_back({{"user", r.user}, {"session", r.session}, {"task", r.task}, {"scene", r.scene},
                    {"rerank_feedbacks", r.reranks}, {"waypoint_feedbacks", r.waypoints},
                    {"seconds_to_satisfaction", r.seconds}, {"self_score", r.self_score},
                    {"cross_score", number_or_null(x)}, {"top", r.top}});
  }
  nlohmann::json summary = nlohmann::json::array();
  std::ostringstream md;
  md << "| user | tasks | # re-ranking feedbacks | # waypoint feedbacks | time to satisfaction (min) | self score | cross score |\n"
     << "|---|---|---|---|---|---|---|\n";
  auto cell = [](const std::vector<double>& v) {
    if (v.empty()) return std::string("-");
    std::ostringstream text;
    text << std::fixed << std::setprecision(1) << mean_of(v) << " ± " << sd_of(v);
    return text.str();
  };
  auto stat = [](const std::vector<double>& v) {
    return nlohmann::json{{"mean", number_or_null(mean_of(v))}, {"sd", number_or_null(sd_of(v))}, {"n", v.size()}};
  };
  for (const auto& [user, c] : users) {
    summary.push_back({{"user", user}, {"tasks", c.reranks.size()}, {"rerank_feedbacks", stat(c.reranks)},
                       {"waypoint_feedbacks", stat(c.waypoints)}, {"minutes_to_satisfaction", stat(c.minutes)},
                       {"self_score", stat(c.self)}, {"cross_score", stat(c.cross)}});
    md << "| " << user << " | " << c.reranks.size() << " | " << cell(c.reranks) << " | " << cell(c.waypoints) << " | "
       << cell(c.minutes) << " | " << cell(c.self) << " | " << cell(c.cross) << " |\n";
  }
  if (n == 3) {
    response.content_type = "text/markdown; charset=utf-8";
    response.raw = md.str();
    return response;
  }
  response.body = {{"records", rows}, {"users", summary}, {"table", md.str()}};
  return response;
}

}  // namespace coactive
