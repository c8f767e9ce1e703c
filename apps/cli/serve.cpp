// `coactive serve` and `coactive bench serve`.
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "coactive/collision/collision_world.h"
#include "coactive/collision/task_check.h"
#include "coactive/core/error.h"
#include "coactive/core/json_input.h"
#include "coactive/core/pose.h"
#include "coactive/core/random.h"
#include "coactive/core/scene.h"
#include "coactive/features/features.h"
#include "coactive/learning/learner.h"
#include "coactive/learning/metrics.h"
#include "coactive/planning/sampler.h"
#include "coactive/robot/ik.h"
#include "coactive/robot/robot_model.h"
#include "coactive/server/http_server.h"
#include "coactive/server/service.h"
#include "coactive/store/postgres_store.h"
#include "coactive/store/store.h"
#include "commands.h"

namespace coactive::cli {
namespace {

std::filesystem::path default_web_dir() {
  const std::filesystem::path dist = std::filesystem::path(COACTIVE_SOURCE_DIR) / "web" / "dist";
  std::error_code error;
  return std::filesystem::is_directory(dist, error) ? dist : std::filesystem::path();
}

/// The store --db names: a SQLite file, or a PostgreSQL connection URI shared with other servers.
std::unique_ptr<Store> open_db(const std::string& location, const std::string& synchronous) {
  try {
    StoreOptions options;
    options.synchronous = synchronous;
    return open_store(location, options);
  } catch (const StoreInUse& e) {
    throw InputError("", "--db", e.what());
  } catch (const std::runtime_error& e) {
    throw InputError(is_postgres_uri(location) ? uri_without_password(location) : location, "--db", e.what());
  }
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<std::size_t>(q * static_cast<double>(values.size())))];
}

std::string machine_text() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line, cpu = "unknown CPU";
  while (std::getline(cpuinfo, line))
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

/// serve's options that no option check of CLI11 covers: the port, the access token, and an
/// address reachable from other machines only with a token or --insecure.
void check_serve_options(const ServeCommandOptions& options) {
  if (options.port < 0 || options.port > 65535)
    throw InputError("", "--port", "expected a port in 0..65535, got " + std::to_string(options.port));
  if (options.token_given && options.token.empty())
    throw InputError("", "--token",
                     "an empty access token would leave the server open; give a token, or leave --token and "
                     "COACTIVE_TOKEN out");
  if (!options.token.empty())
    if (const std::string problem = access_token_problem(options.token); !problem.empty())
      throw InputError("", "--token", problem);
  for (const std::string& proxy : options.trusted_proxies)
    if (const std::string problem = trusted_proxy_problem(proxy); !problem.empty())
      throw InputError("", "--trusted-proxy", problem);
  // Behind a proxy the server is reachable from other machines; and the forwarded headers it
  // then believes from the proxy's address, a page on that machine (DNS rebinding) could send.
  if (!options.trusted_proxies.empty() && options.token.empty() && !options.insecure)
    throw InputError("", "--trusted-proxy",
                     "behind a proxy the server is reachable from other machines: give an access token (--token or "
                     "COACTIVE_TOKEN), or --insecure to serve it open");
  if (!is_loopback_host(options.host) && options.token.empty() && !options.insecure)
    throw InputError("", "--host",
                     "'" + options.host + "' is reachable from other machines: give an access token (--token or "
                     "COACTIVE_TOKEN), or --insecure to serve it open");
}

ServiceOptions service_options_of(const ServeCommandOptions& options, const CommonOptions& common) {
  ServiceOptions service_options;
  service_options.candidates = options.candidates;
  service_options.threads = options.threads;
  service_options.package_paths = common.package_paths;
  service_options.max_sessions = options.max_sessions;
  service_options.rebuild_sessions_at_start = options.rebuild_at_start;
  service_options.max_loaded_sessions = options.max_loaded_sessions;
  for (const std::string& directory : options.scene_directories) {
    std::error_code error;
    if (!std::filesystem::is_directory(directory, error))
      throw InputError(directory, "--scene-dir", "is not a directory");
    service_options.scene_directories.emplace_back(directory);
  }
  return service_options;
}

/// The session created on --scene when the database has none; false (with a message) when the
/// scene is valid but its task cannot be sampled.
bool create_default_session(Service& service, const ServeCommandOptions& options) {
  // A built-in scene by name, else a scene file, read here (its relative paths resolve
  // against its own directory) and given to the session inline.
  nlohmann::json scene = options.scene;
  const auto builtin = builtin_scene_names();
  if (std::find(builtin.begin(), builtin.end(), options.scene) == builtin.end())
    scene = scene_to_json(read_scene(options.scene));
  nlohmann::json created;
  try {
    created = service.create_session({{"user", "guest"}, {"scene", scene}, {"candidates", options.candidates}},
                                     SceneFiles::kAny);  // the operator's own scene file
  } catch (const ApiError& e) {
    if (e.status() == 422) {  // valid, but the scene's task cannot be sampled
      std::cerr << "coactive: the default session on " << options.scene << " cannot be created: " << e.what() << "\n";
      return false;
    }
    throw InputError("", e.field() == "candidates" ? "--candidates" : "--scene", e.what());
  }
  std::cerr << "created session " << created.at("id").get<std::string>() << " on the " << options.scene << " scene\n";
  return true;
}

HttpServerOptions http_options_of(const ServeCommandOptions& options) {
  HttpServerOptions http_options;
  http_options.host = options.host;
  http_options.port = options.port;
  http_options.web_dir = options.web.empty() ? default_web_dir() : std::filesystem::path(options.web);
  http_options.access_token = options.token;
  http_options.allowed_hosts = options.allowed_hosts;
  http_options.trusted_proxies = options.trusted_proxies;
  http_options.max_connections = options.max_connections;
  http_options.max_connections_per_client = options.max_connections_per_client;
  http_options.request_deadline = options.request_deadline;
  http_options.requests_per_second = options.requests_per_second;
  http_options.request_burst = 2 * options.requests_per_second;
  return http_options;
}

/// Where the server is, on the standard output. With a token, the address to open in a
/// browser carries it (the interface keeps it for the tab and sends it as a header).
void announce_server(const ServeCommandOptions& options, const CommonOptions& common, int port, std::size_t sessions) {
  const std::string url = "http://" + options.host + ":" + std::to_string(port);
  const std::string open_url = options.token.empty() ? url : url + "/?token=" + options.token;
  if (common.json)
    std::cout << nlohmann::json{{"url", url},
                                {"port", port},
                                {"database", options.db},
                                {"sessions", sessions},
                                {"token_required", !options.token.empty()},
                                {"open", open_url}}
                     .dump()
              << std::endl;
  else
    std::cout << "coactive serving on " << url << " (database " << options.db << ")"
              << (options.token.empty() ? "" : "; access token required, open " + open_url) << std::endl;
}

/// Serves until one of `signals` (blocked in every thread) arrives: a watcher thread waits for
/// it and stops the server.
void serve_until_signalled(HttpServer& http, const sigset_t& signals) {
  std::atomic<bool> signalled{false};
  std::thread watcher([&] {
    int signal = 0;
    sigwait(&signals, &signal);
    signalled = true;
    http.stop();
  });
  http.listen();
  if (!signalled) pthread_kill(watcher.native_handle(), SIGTERM);
  watcher.join();
}

}  // namespace

int run_serve(const ServeCommandOptions& options, const CommonOptions& common) {
  // SIGINT and SIGTERM are taken by a watcher thread (sigwait), so block them before any
  // other thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  check_serve_options(options);
  std::unique_ptr<Store> store = open_db(options.db, options.synchronous);
  Service service(*store, service_options_of(options, common));
  for (const auto& [id, why] : service.unavailable_sessions())
    std::cerr << "coactive: session " << id
              << " could not be restored and is answered 503 until a restart finds what it needs: " << why << "\n";
  if (service.session_count() == 0 && !options.no_default_session && !create_default_session(service, options))
    return static_cast<int>(ExitCode::kInfeasible);
  std::unique_ptr<HttpServer> http;
  try {
    http = std::make_unique<HttpServer>(service, http_options_of(options));
  } catch (const std::runtime_error& e) {
    throw InputError(options.web, "--web", e.what());
  }
  int port = 0;
  try {
    port = http->bind();
  } catch (const std::runtime_error& e) {
    throw InputError("", "--port", e.what());
  }
  announce_server(options, common, port, service.session_count());
  serve_until_signalled(*http, signals);
  std::cerr << "coactive: stopped\n";
  return static_cast<int>(ExitCode::kOk);
}

namespace {

/// bench serve's measurements, in seconds: (b) new tasks against sampling alone, (a) re-rank
/// feedback against its references, the store's commit and the TPP update with ranking alone.
struct ServeBenchTimes {
  std::vector<double> new_task, sampling_only;
  std::vector<double> feedback, commit, update_rank;
  std::vector<double> preview, ik_only;  // waypoint previews and the IK alone for the same poses
  std::size_t previews_bent = 0;
  std::string session;     // the first session created, which the feedback goes to
  std::size_t ranked = 0;  // candidates in its ranking
};

/// (b) A new task: sample, featurise and rank the candidates, as POST /api/sessions does it,
/// against sampling alone with the same settings. The sessions' ids go to `created_sessions`.
void time_new_tasks(Service& service, const BenchServeOptions& options, const CommonOptions& common,
                    ServeBenchTimes& times, std::vector<std::string>& created_sessions) {
  for (std::size_t k = 0; k < options.sessions; ++k) {
    const std::uint64_t seed = options.seed + k;
    const nlohmann::json request = {{"user", "bench"}, {"scene", "default"}, {"candidates", options.candidates}, {"seed", seed}};
    auto start = std::chrono::steady_clock::now();
    const ApiResponse created = service.handle("POST", "/api/sessions", request.dump());
    times.new_task.push_back(seconds_since(start));
    if (created.status != 201) throw std::runtime_error("bench: creating a session failed: " + created.body.dump());
    created_sessions.push_back(created.body.at("id").get<std::string>());
    if (times.session.empty()) times.session = created_sessions.back();

    const Scene scene = default_scene();
    const RobotModel robot = RobotModel::load(scene.robot, scene.source, common.package_paths);
    const CollisionWorld world(scene, robot);
    const Eigen::VectorXd q0 = validate_task(world);
    SamplerOptions sampler;
    sampler.count = options.candidates;
    sampler.seed = derive_seed(seed, 0);
    sampler.time_per_trajectory = 600.0;
    sampler.time_budget = 36000.0;
    start = std::chrono::steady_clock::now();
    const SampleReport report = sample_trajectories(world, q0, sampler);
    times.sampling_only.push_back(seconds_since(start));
    (void)report;
  }
}

/// (a) Re-rank feedback to the new ranking, server side (JSON in, store commit, TPP update,
/// ranking, JSON out), each time choosing the candidate ranked last.
void time_feedback(Service& service, const BenchServeOptions& options, ServeBenchTimes& times) {
  const std::string& session = times.session;
  const std::string path = "/api/sessions/" + session + "/tasks/0/rerank";
  std::string last =
      service.handle("GET", "/api/sessions/" + session + "/tasks/0/ranking", "").body.at("ranking").back().at("id");
  for (std::size_t i = 0; i < options.feedbacks; ++i) {
    const std::string body = nlohmann::json{{"chosen", last}}.dump();
    const auto start = std::chrono::steady_clock::now();
    const ApiResponse r = service.handle("POST", path, body);
    times.feedback.push_back(seconds_since(start));
    if (r.status != 200) throw std::runtime_error("bench: feedback failed: " + r.body.dump());
    times.ranked = r.body.at("ranking").size();
    last = r.body.at("ranking").back().at("id").get<std::string>();
  }
}

/// (c) Waypoint previews (POST .../waypoint/preview, what the interface sends while a gizmo is
/// dragged): the top trajectory's tool at each of 20 interior waypoints raised by 1 to 4 cm,
/// against IK alone for the same poses (the same solver, seed and collision check).
void time_previews(Service& service, const CommonOptions& common, ServeBenchTimes& times) {
  const std::string& session = times.session;
  const std::string top =
      service.handle("GET", "/api/sessions/" + session + "/tasks/0/ranking", "").body.at("ranking").front().at("id");
  const nlohmann::json trajectory =
      service.handle("GET", "/api/sessions/" + session + "/tasks/0/trajectories/" + top, "").body;
  const Scene scene = default_scene();
  const RobotModel robot = RobotModel::load(scene.robot, scene.source, common.package_paths);
  const CollisionWorld world(scene, robot);
  IkSolver solver(robot);
  const std::size_t n = trajectory.at("waypoints").size();
  for (std::size_t k = 0; k < 20; ++k) {
    const std::size_t index = 1 + k * (n - 3) / 19;
    nlohmann::json tool = trajectory.at("waypoints")[index].at("tool");
    tool["position"][2] = tool["position"][2].get<double>() + 0.01 * static_cast<double>(1 + k % 4);
    const std::string body = nlohmann::json{{"trajectory", top}, {"index", index}, {"tool", tool}}.dump();
    auto start = std::chrono::steady_clock::now();
    const ApiResponse r = service.handle("POST", "/api/sessions/" + session + "/tasks/0/waypoint/preview", body);
    times.preview.push_back(seconds_since(start));
    if (r.status != 200) throw std::runtime_error("bench: a waypoint preview failed: " + r.body.dump());
    if (r.body.value("bend", false)) ++times.previews_bent;
    IkOptions ik;
    ik.initial_guess = Eigen::Map<const Eigen::VectorXd>(
        trajectory.at("waypoints")[index].at("q").get<std::vector<double>>().data(), static_cast<Eigen::Index>(robot.dof()));
    auto workspace = world.make_workspace();
    const Pose target = pose_from_json(JsonField(tool, "bench"));
    start = std::chrono::steady_clock::now();
    (void)solver.solve(target, ik, [&](const Eigen::VectorXd& q) { return world.is_valid(q, workspace); });
    times.ik_only.push_back(seconds_since(start));
  }
}

/// A reference in the same run: the store's commit of one event with its model version alone.
void time_store_commits(Store& store, const BenchServeOptions& options, ServeBenchTimes& times) {
  const auto events = store.events(times.session);
  const auto model = store.latest_model(times.session);
  for (std::size_t i = 0; i < options.feedbacks; ++i) {
    EventRecord e = events.back();
    EventSideEffects effects;
    effects.model = *model;
    const auto start = std::chrono::steady_clock::now();
    store.append_event(e, effects);
    times.commit.push_back(seconds_since(start));
  }
}

/// A reference in the same run: the TPP update plus ranking alone (no JSON, no store), on
/// random features of the paper's 271 dimensions.
void time_update_rank(const BenchServeOptions& options, ServeBenchTimes& times) {
  const Eigen::Index dims = 271;
  Rng rng(options.seed);
  Eigen::MatrixXd phi(static_cast<Eigen::Index>(options.candidates), dims);
  for (Eigen::Index i = 0; i < phi.size(); ++i) phi.data()[i] = uniform(rng, -1.0, 1.0);
  TrajectoryPreferencePerceptron tpp(static_cast<std::size_t>(dims));
  CandidateSet set{"bench", phi, nullptr, nullptr, nullptr};
  std::size_t top = 0, bottom = static_cast<std::size_t>(phi.rows() - 1);
  for (std::size_t i = 0; i < options.feedbacks; ++i) {
    const auto start = std::chrono::steady_clock::now();
    FeedbackEvent event;
    event.phi_top = phi.row(static_cast<Eigen::Index>(top)).transpose();
    event.phi_feedback = phi.row(static_cast<Eigen::Index>(bottom)).transpose();
    tpp.update(event);
    const auto order = rank_by_score(tpp.score(set), options.seed);
    times.update_rank.push_back(seconds_since(start));
    top = order.front();
    bottom = order.back();
  }
}

/// The medians (and the feedback's 90th percentile) with their ratios, as JSON or text.
void report_serve_bench(const ServeBenchTimes& times, const BenchServeOptions& options, const CommonOptions& common,
                        const std::string& store_kind, bool shared_store) {
  const double fb = median(times.feedback), fb90 = quantile(times.feedback, 0.9), cm = median(times.commit),
               ur = median(times.update_rank);
  const double nt = median(times.new_task), so = median(times.sampling_only);
  const double pv = median(times.preview), pv90 = quantile(times.preview, 0.9), ik = median(times.ik_only);
  if (common.json) {
    std::cout << nlohmann::json{{"machine", machine_text()},
                                {"candidates", options.candidates},
                                {"ranked", times.ranked},
                                {"store", store_kind},
                                {"synchronous", options.synchronous},
                                {"feedback_ms",
                                 {{"median", fb * 1e3}, {"p90", fb90 * 1e3}, {"n", times.feedback.size()}}},
                                {"store_commit_ms", cm * 1e3},
                                {"tpp_update_rank_ms", ur * 1e3},
                                {"ratio_feedback_to_commit", fb / cm},
                                {"new_task_s", {{"median", nt}, {"n", times.new_task.size()}}},
                                {"sampling_only_s", so},
                                {"ratio_new_task_to_sampling", nt / so},
                                {"waypoint_preview_ms",
                                 {{"median", pv * 1e3}, {"p90", pv90 * 1e3}, {"n", times.preview.size()},
                                  {"bent", times.previews_bent}}},
                                {"ik_only_ms", ik * 1e3},
                                {"ratio_preview_to_ik", pv / ik}}
                     .dump(2)
              << "\n";
    return;
  }
  std::cout << std::fixed << std::setprecision(3) << "machine            " << machine_text() << "\n"
            << "store              " << store_kind
            << (shared_store ? std::string() : " synchronous=" + options.synchronous) << "\n"
            << "feedback -> ranking of " << times.ranked << " candidates, server side: median " << fb * 1e3
            << " ms, p90 " << fb90 * 1e3 << " ms (" << times.feedback.size() << " requests)\n"
            << "  reference: store commit of one event + model " << cm * 1e3 << " ms (ratio " << std::setprecision(2)
            << fb / cm << "), TPP update + ranking alone " << std::setprecision(4) << ur * 1e3 << " ms\n"
            << std::setprecision(3) << "new task (sample + featurise + rank " << options.candidates << "): median "
            << nt << " s (" << times.new_task.size() << " sessions)\n"
            << "  reference: sampling alone " << so << " s (ratio " << std::setprecision(2) << nt / so << ")\n"
            << std::setprecision(3) << "waypoint preview (IK + bend, " << times.previews_bent << " of "
            << times.preview.size() << " bent): median " << pv * 1e3 << " ms, p90 " << pv90 * 1e3 << " ms\n"
            << "  reference: IK alone " << ik * 1e3 << " ms (ratio " << std::setprecision(2) << pv / ik << ")\n";
}

}  // namespace

int run_bench_serve(const BenchServeOptions& options, const CommonOptions& common) {
  const ScratchDirectory scratch("coactive-bench-serve-");
  const std::filesystem::path& dir = scratch.path();
  std::unique_ptr<Store> store =
      open_db(options.db.empty() ? (dir / "bench.db").string() : options.db, options.synchronous);
  const std::string store_kind = store->shared() ? "postgresql" : "sqlite";
  std::vector<std::string> created_sessions;  // deleted at the end from a database that outlives the run
  ServiceOptions service_options;
  service_options.candidates = options.candidates;
  service_options.max_candidates = std::max<std::size_t>(200, options.candidates);
  Service service(*store, service_options);

  ServeBenchTimes times;
  time_new_tasks(service, options, common, times, created_sessions);
  time_previews(service, common, times);
  time_feedback(service, options, times);
  time_store_commits(*store, options, times);
  time_update_rank(options, times);

  if (store->shared())
    for (const std::string& id : created_sessions) store->delete_session(id);
  report_serve_bench(times, options, common, store_kind, store->shared());
  return 0;
}

}  // namespace coactive::cli
