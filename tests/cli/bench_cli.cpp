// bench_cli: the cost of one `rimp ltl2ba` call as a user pays it (exec, dynamic loading, parsing,
// translation, output), against the target of issue 14: under 5 ms per call. Printed beside it:
// the same call through rimp-dds (which links Fast DDS) and a bare exec of /bin/true, so the
// loading cost the front executable avoids is visible. The target is judged on CPU time per call
// (user + system of the children, as the issue measured it: 22-31 ms with Fast DDS linked); the
// median wall time is printed too, but on a loaded machine it mostly measures waiting for a core.
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

extern char** environ;

namespace {

struct Figure {
  double median_ms{0};
  double cpu_ms{0};
  int failures{0};
};

double cpuMs() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 + (u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e3;
}

Figure measure(const std::vector<std::string>& command, int calls) {
  std::vector<char*> argv;
  for (const auto& w : command) argv.push_back(const_cast<char*>(w.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  std::vector<double> wall;
  Figure f;
  const double cpu0 = cpuMs();
  for (int i = 0; i < calls; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    pid_t pid = -1;
    if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
      ++f.failures;
      continue;
    }
    int status = 0;
    waitpid(pid, &status, 0);
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++f.failures;
  }
  posix_spawn_file_actions_destroy(&actions);
  f.cpu_ms = (cpuMs() - cpu0) / calls;
  if (!wall.empty()) {
    std::sort(wall.begin(), wall.end());
    f.median_ms = wall[wall.size() / 2];
  }
  return f;
}

}  // namespace

int main() {
  constexpr int kCalls = 200;
  constexpr double kTargetMs = 5.0;
  const std::string formula = "F(grasp_1 && F(release_1_r1 && F(grasp_2 && F release_2_r2)))";
  struct Row {
    const char* name;
    std::vector<std::string> command;
  };
  const std::vector<Row> rows{
      {"/bin/true (exec floor)", {"/bin/true"}},
      {"rimp ltl2ba --task", {RIMP_CLI_EXE, "ltl2ba", "--task", formula}},
      {"rimp-dds ltl2ba --task", {RIMP_CLI_DDS_EXE, "ltl2ba", "--task", formula}},
  };
  std::printf("bench_cli: %d calls each, formula %s\n", kCalls, formula.c_str());
  std::printf("%-28s %14s %14s\n", "command", "median wall ms", "CPU ms/call");
  bool ok = true;  // the calls themselves worked (a missed target is printed, not an error)
  for (const auto& r : rows) {
    const Figure f = measure(r.command, kCalls);
    std::printf("%-28s %14.2f %14.2f%s\n", r.name, f.median_ms, f.cpu_ms,
                f.failures ? "   (some calls failed)" : "");
    if (std::string(r.name).rfind("rimp ltl2ba", 0) == 0) {
      const bool met = f.cpu_ms < kTargetMs;
      std::printf("  target: under %.0f ms of CPU per call: %s (%.2f ms)\n", kTargetMs, met ? "met" : "NOT met", f.cpu_ms);
    }
    ok = ok && f.failures == 0;
  }
  return ok ? 0 : 1;
}
