#pragma once
// A private PostgreSQL server for one test: a fresh cluster (initdb) in a scratch directory,
// listening on a Unix socket in that directory only (no TCP), stopped and removed when the
// test ends. initdb refuses to run as root, so as root the cluster belongs to the postgres
// user and its programs run as that user (runuser). Tests skip when PostgreSQL's programs are
// not installed (Debian: postgresql).

#include <pwd.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace coactive {

class PrivatePostgres {
 public:
  PrivatePostgres() {
    for (const char* version : {"17", "16", "15", "14", "13"}) {
      const std::filesystem::path bin = std::filesystem::path("/usr/lib/postgresql") / version / "bin";
      if (std::filesystem::exists(bin / "initdb") && std::filesystem::exists(bin / "pg_ctl")) {
        bin_ = bin;
        break;
      }
    }
    if (bin_.empty()) {
      problem_ = "PostgreSQL's initdb is not installed (Debian: apt-get install postgresql)";
      return;
    }
    char pattern[] = "/tmp/coactive-pg-XXXXXX";
    if (!mkdtemp(pattern)) {
      problem_ = "cannot make a scratch directory";
      return;
    }
    dir_ = pattern;
    as_ = "";
    if (geteuid() == 0) {
      const passwd* user = getpwnam("postgres");
      if (!user) {
        problem_ = "running as root and there is no postgres user to run initdb as";
        return;
      }
      if (chown(dir_.c_str(), user->pw_uid, user->pw_gid) != 0) {
        problem_ = "cannot give the scratch directory to the postgres user";
        return;
      }
      as_ = "runuser -u postgres -- ";
    }
    // A port number only names the socket file: any will do, one per process keeps tests apart.
    port_ = 20000 + static_cast<int>(getpid() % 20000);
    const std::string data = (dir_ / "data").string();
    if (!run(as_ + (bin_ / "initdb").string() + " -D " + data + " -A trust -U postgres -E UTF8 --locale=C --no-sync > " +
             (dir_ / "initdb.log").string() + " 2>&1")) {
      problem_ = "initdb failed (see " + (dir_ / "initdb.log").string() + ")";
      return;
    }
    const std::string options = "-k " + dir_.string() + " -c listen_addresses= -p " + std::to_string(port_) +
                                " -c fsync=off -c max_connections=40";
    if (!run(as_ + (bin_ / "pg_ctl").string() + " -D " + data + " -w -t 60 -l " + (dir_ / "server.log").string() +
             " -o '" + options + "' start > /dev/null 2>&1")) {
      problem_ = "the server did not start (see " + (dir_ / "server.log").string() + ")";
      return;
    }
    started_ = true;
    if (!run(as_ + (bin_ / "createdb").string() + " -h " + dir_.string() + " -p " + std::to_string(port_) +
             " -U postgres coactive > /dev/null 2>&1")) {
      problem_ = "createdb failed";
      return;
    }
  }
  ~PrivatePostgres() {
    if (started_)
      run(as_ + (bin_ / "pg_ctl").string() + " -D " + (dir_ / "data").string() + " -m immediate stop > /dev/null 2>&1");
    std::error_code ignored;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ignored);
  }
  PrivatePostgres(const PrivatePostgres&) = delete;
  PrivatePostgres& operator=(const PrivatePostgres&) = delete;

  /// Empty when the server runs; else why it does not.
  const std::string& problem() const { return problem_; }
  /// The libpq URI of its database `coactive`.
  std::string uri() const {
    return "postgresql:///coactive?host=" + dir_.string() + "&port=" + std::to_string(port_) + "&user=postgres";
  }

 private:
  static bool run(const std::string& command) { return std::system(command.c_str()) == 0; }

  std::filesystem::path bin_, dir_;
  std::string as_;
  int port_ = 0;
  bool started_ = false;
  std::string problem_;
};

}  // namespace coactive
