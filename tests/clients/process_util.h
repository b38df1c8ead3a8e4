// Spawning the real binaries for the client e2e tests: balance-id-server on
// free loopback ports (it writes them to --ports-file) and balance-id runs
// with captured output.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace balance::clients::testing {

/// Starts argv with stdout/stderr to the given files; returns the pid.
inline pid_t Spawn(const std::vector<std::string>& argv, const std::string& out_file,
                   const std::string& err_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

inline int Wait(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct RunResult {
  int code = -1;
  std::string out, err;
};

/// Runs argv to completion in `dir` files run.out / run.err.
inline RunResult RunToEnd(const std::vector<std::string>& argv, const std::string& dir) {
  RunResult r;
  const pid_t pid = Spawn(argv, dir + "/run.out", dir + "/run.err");
  if (pid < 0) return r;
  r.code = Wait(pid);
  r.out = Slurp(dir + "/run.out");
  r.err = Slurp(dir + "/run.err");
  return r;
}

/// The real server on free loopback ports with a cache in `dir`.
class ServerProcess {
 public:
  explicit ServerProcess(const std::string& dir) {
    const std::string ports = dir + "/ports.json";
    pid_ = Spawn({BALANCE_ID_SERVER_BIN, "--rest-addr", "127.0.0.1:0", "--grpc-addr", "127.0.0.1:0", "--cache",
                  dir + "/cache.sqlite", "--ports-file", ports},
                 dir + "/server.out", dir + "/server.err");
    for (int i = 0; i < 300 && pid_ > 0; ++i) {
      const std::string text = Slurp(ports);
      std::smatch g, r;
      if (std::regex_search(text, g, std::regex("\"grpc\": *([0-9]+)")) &&
          std::regex_search(text, r, std::regex("\"rest\": *([0-9]+)"))) {
        grpc_ = "127.0.0.1:" + g[1].str();
        rest_ = "http://127.0.0.1:" + r[1].str();
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      Wait(pid_);
    }
  }
  bool up() const { return !grpc_.empty(); }
  const std::string& grpc() const { return grpc_; }
  const std::string& rest() const { return rest_; }

 private:
  pid_t pid_ = -1;
  std::string grpc_, rest_;
};

}  // namespace balance::clients::testing
