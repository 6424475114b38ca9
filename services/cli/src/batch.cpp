// rimp run / rimp batch: whole process sets are started by the deploy scripts (deploy/run.sh,
// deploy/batch.sh); these commands check the options they know, then hand the words over to the
// scripts unchanged, with RIMP_BUILD_DIR set to the build this executable belongs to (so
// build-asan/services/cli/rimp runs build-asan's processes). Options they do not know pass
// through (allow_extras): the script is the one authority on its options and refuses unknown
// ones with exit 2.
#include <limits.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <vector>

#include "commands.hpp"

namespace rimp::cli {
namespace {

// This executable lives in <build>/services/cli.
std::string ownBuildDir() {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return {};
  self[n] = '\0';
  std::string dir(self);
  for (int up = 0; up < 3 && !dir.empty(); ++up) dir = dir.substr(0, dir.rfind('/'));
  return dir;
}

int execScript(const std::string& name) {
  const std::string script = RIMP_SOURCE_DIR "/deploy/" + name;
  const std::string build = ownBuildDir();
  if (!build.empty()) ::setenv("RIMP_BUILD_DIR", build.c_str(), 1);
  std::vector<std::string> words{"/bin/bash", script};
  const auto& rest = wordsAfterCommand();
  words.insert(words.end(), rest.begin(), rest.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::cout.flush();
  ::execv("/bin/bash", argv.data());
  std::cerr << "rimp: cannot run " << script << ": " << std::strerror(errno) << "\n";
  return 1;
}

}  // namespace

void addRun(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("run", "the four processes on one scenario (deploy/run.sh); exit code as run.sh's");
  sub->allow_extras();
  // Checked here, used by run.sh: the values only need to live as long as the app.
  struct RunArgs {
    std::string scenario, out, server;
    std::uint64_t seed{0}, randomize{0};
    double time_limit{0};
  };
  auto a = std::make_shared<RunArgs>();
  auto* scenario = &a->scenario;
  auto* seed = &a->seed;
  auto* randomize = &a->randomize;
  auto* time_limit = &a->time_limit;
  auto* out = &a->out;
  auto* server = &a->server;
  sub->add_option("SCENARIO", *scenario, "scenario file (YAML)")->required()->option_text("SCENARIO");
  sub->add_option("--seed", *seed, "seed of the simulator's noise")->check(app::integer<std::uint64_t>())->option_text("N");
  sub->add_flag("--realtime", "step in real time instead of lockstep");
  sub->add_option("--time-limit", *time_limit, "sim seconds before the run is stopped (default: the scenario's sim.time_limit)")
      ->check(app::seconds())
      ->option_text("S");
  sub->add_option("--out", *out, "output folder (default runs/<date>-<name>); must be empty")->option_text("DIR");
  auto* lan = sub->add_flag("--lan", "the LAN profile (multicast discovery) instead of loopback");
  sub->add_option("--discovery-server", *server, "the discovery-server profile")->option_text("IP:PORT")->excludes(lan);
  sub->add_option("--randomize-truth", *randomize, "objects drawn from their priors, unknown obstacles jittered")
      ->check(app::integer<std::uint64_t>())
      ->option_text("SEED");
  sub->add_flag("--no-replan", "baseline: the first plan only (see rimp-reactive --help)");
  sub->add_flag("--no-informative", "baseline: go to the prior means (see rimp-reactive --help)");
  sub->footer("Other options are handed to deploy/run.sh, which lists them with --help there.");
  sub->callback([a, &exit_code] { exit_code = execScript("run.sh"); });
}

void addBatch(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand(
      "batch", "N runs with randomized truth, or of generated worlds (deploy/batch.sh): accomplished, collisions, placement mismatches, replans; writes batch.json");
  sub->allow_extras();
  struct BatchArgs {
    std::string scenario, out;
    long runs{0};
    std::uint64_t seed{0};
  };
  auto a = std::make_shared<BatchArgs>();
  auto* scenario = &a->scenario;
  auto* runs = &a->runs;
  auto* seed = &a->seed;
  auto* out = &a->out;
  sub->add_option("SCENARIO", *scenario, "scenario file (YAML)")->option_text("SCENARIO");
  sub->add_option("--runs", *runs, "number of runs (default 10)")->check(app::integer<long>(1, 1'000'000))->option_text("N");
  // batch.sh adds the run index in bash's signed 64-bit arithmetic: half of that range is left.
  sub->add_option("--seed", *seed, "first seed (default 1); run i uses seed S+i")
      ->check(app::integer<std::uint64_t>(0, std::uint64_t{1} << 62))
      ->option_text("S");
  sub->add_option("--out", *out, "output folder (default runs/<date>-batch-<name>); must be empty")->option_text("DIR");
  sub->add_flag("--no-replan", "baseline: the first plan only");
  sub->add_flag("--no-informative", "baseline: go to the prior means");
  sub->add_flag("--compare", "the full system and both baselines on the same seeds, side by side");
  auto generated = std::make_shared<std::string>();
  auto jobs = std::make_shared<long>();
  auto objects = std::make_shared<long>();
  auto time_limit = std::make_shared<double>();
  auto guide = std::make_shared<std::string>();
  sub->add_option("--generated", *generated, "run N worlds of `rimp generate FAMILY` (all: every family in turn, every other round hard)")
      ->option_text("FAMILY");
  sub->add_flag("--hard", "with --generated: hard worlds");
  sub->add_option("--objects", *objects, "with --generated: --objects of rimp generate")->check(app::integer<long>(1, 30))->option_text("K");
  sub->add_option("--jobs", *jobs, "runs at once, each on its own DDS domain (default 1; same results)")
      ->check(app::integer<long>(1, 16))
      ->option_text("J");
  sub->add_option("--time-limit", *time_limit, "sim seconds per run (default: each scenario's sim.time_limit)")
      ->check(app::seconds())
      ->option_text("S");
  sub->add_option("--guide", *guide, "rimp-reactive's --guide (e.g. none)")->option_text("MODE");
  sub->add_flag("--randomize-truth", "redraw the truth from the priors (always so for a scenario file)");
  sub->footer("Other options are handed to deploy/batch.sh.");
  sub->callback([a, &exit_code] { exit_code = execScript("batch.sh"); });
}

}  // namespace rimp::cli
