// Starting and stopping rimp's processes from tests.
#pragma once

#include "rimp/dds/node.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <dirent.h>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace rimp::test {

/// Spins `node` until pred() holds or `timeout` passes; whether it held.
template <class Pred>
bool spinUntil(rimp::dds::Node& node, Pred pred, std::chrono::milliseconds timeout = std::chrono::milliseconds(20000)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    node.spinOnce(std::chrono::milliseconds(5));
    if (pred()) return true;
  }
  return false;
}

/// A whole file as a string ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Environment for a child process on its own domain with the loopback profile, in lockstep.
inline std::vector<std::string> envFor(int domain) {
  return {"RIMP_DOMAIN_ID=" + std::to_string(domain), "RIMP_DDS_PROFILE=loopback",
          "RIMP_DDS_DIR=" RIMP_SOURCE_DIR "/deploy/dds", "RIMP_CLOCK_MODE=lockstep",
          "RIMP_STOP_WITH_PARENT=1"};  // no orphans when ctest kills a test on its timeout
}

/// The same for a whole run through deploy/run.sh or batch.sh, which takes a free domain and
/// holds its lock for the run, so tests started at once never meet on one domain.
inline std::vector<std::string> envForRun() {
  auto env = envFor(0);
  env.erase(env.begin());  // RIMP_DOMAIN_ID
  return env;
}

/// The same settings for the test's own participant.
inline rimp::dds::DdsSettings settingsFor(int domain) {
  rimp::dds::DdsSettings s;
  s.domain_id = domain;
  s.profile = "loopback";
  s.profile_dir = RIMP_SOURCE_DIR "/deploy/dds";
  s.lockstep = true;
  return s;
}

/// A child process, killed (SIGKILL) if the test forgets it.
class Child {
 public:
  Child(const std::string& path, const std::vector<std::string>& args,
        const std::vector<std::string>& env_overrides, const std::string& stdout_file = "/dev/null")
      : path_(path) {
    std::vector<std::string> env;
    for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
    for (const auto& o : env_overrides) {
      const auto key = o.substr(0, o.find('=') + 1);
      for (auto it = env.begin(); it != env.end();) it = it->rfind(key, 0) == 0 ? env.erase(it) : it + 1;
      env.push_back(o);
    }
    std::vector<char*> argv{const_cast<char*>(path.c_str())};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::vector<char*> envp;
    for (auto& e : env) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, path.c_str(), &actions, nullptr, argv.data(), envp.data()) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      int s = 0;
      waitpid(pid_, &s, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& path() const { return path_; }
  bool started() const { return pid_ > 0; }
  void signal(int sig) const { ::kill(pid_, sig); }

  /// Exit code (128 + signal when killed by a signal) if it ended within the timeout.
  std::optional<int> waitExit(std::chrono::milliseconds timeout) {
    if (status_) return status_;
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int s = 0;
      const pid_t r = waitpid(pid_, &s, WNOHANG);
      if (r == pid_) {
        status_ = WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
        return status_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return std::nullopt;
  }
  bool running() {
    if (status_) return false;
    int s = 0;
    const pid_t r = waitpid(pid_, &s, WNOHANG);
    if (r == pid_) {
      status_ = WIFEXITED(s) ? WEXITSTATUS(s) : 128 + WTERMSIG(s);
      return false;
    }
    return true;
  }

 private:
  std::string path_;
  pid_t pid_{-1};
  std::optional<int> status_;
};

/// Fast DDS's shared-memory artefacts (segments, port locks, data-sharing pools) in /dev/shm.
inline std::set<std::string> fastddsShm() {
  std::set<std::string> out;
  if (DIR* d = opendir("/dev/shm")) {
    while (dirent* e = readdir(d)) {
      const std::string n = e->d_name;
      if (n.find("fastrtps") != std::string::npos || n.find("fast_datasharing") != std::string::npos ||
          n.find("fastdds") != std::string::npos)
        out.insert(n);
    }
    closedir(d);
  }
  return out;
}

}  // namespace rimp::test
