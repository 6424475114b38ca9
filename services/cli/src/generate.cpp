// rimp generate FAMILY --seed N [--objects K] [--obstacles M] [--hard] [--time-limit S] --out FILE.yaml
// A random solvable scenario of a family (common/worldgen); the file is checked by the same
// loader and task parser as `rimp scenario check` before it is written.
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "rimp/worldgen/generate.hpp"

namespace rimp::cli {
namespace {

int writeWorld(const worldgen::Options& options, const std::string& out) {
  worldgen::World world;
  try {
    world = worldgen::generate(options);
  } catch (const worldgen::GenerateError& e) {
    std::cerr << "rimp generate: " << e.what() << "\n";
    return e.badOptions() ? 2 : 1;
  }
  if (const auto problem = taskProblem(world.scenario.knowledge)) {
    std::cerr << "rimp generate: the generated task is refused: " << *problem << "\n";
    return 1;
  }
  if (out == "-") {
    std::cout << world.yaml;
    return 0;
  }
  std::ofstream file(out);
  file << world.yaml;
  file.close();
  if (!file) {
    std::cerr << "rimp generate: cannot write " << out << "\n";
    return 1;
  }
  // What was written is what every process will load.
  const auto problems = scenario::validateFile(out);
  for (const auto& p : problems) std::cerr << p.format() << "\n";
  if (!problems.empty()) return 1;
  std::cerr << "rimp generate: " << out << " (" << worldgen::toString(options.family) << (options.hard ? ", hard" : "")
            << ", seed " << options.seed << ", " << world.scenario.knowledge.objects.size() << " objects, "
            << world.scenario.truth.unknown_obstacles.size() << " unknown obstacles, draw " << world.attempt + 1 << ")\n";
  return 0;
}

}  // namespace

void addGenerate(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("generate", "a random solvable scenario of a family (common/worldgen); checked like `rimp scenario check`");
  auto family = std::make_shared<std::string>();
  auto options = std::make_shared<worldgen::Options>();
  auto out = std::make_shared<std::string>();
  std::string names;
  for (const auto& f : worldgen::familyNames()) names += (names.empty() ? "" : ", ") + f;
  sub->add_option("FAMILY", *family, "one of " + names + ", swap (rotation of 2)")
      ->required()
      ->check(CLI::IsMember([] {
        auto all = worldgen::familyNames();
        all.push_back("swap");
        return all;
      }()))
      ->option_text("FAMILY");
  sub->add_option("--seed", options->seed, "the world's seed (the same seed gives the same file)")
      ->required()
      ->check(app::integer<std::uint64_t>())
      ->option_text("N");
  sub->add_option("--objects", options->objects, "task objects (clutter: all objects; default per family)")
      ->check(app::integer<int>(1, 30))
      ->option_text("K");
  sub->add_option("--obstacles", options->obstacles, "unknown obstacles (default per family)")
      ->check(app::integer<int>(0, 60))
      ->option_text("M");
  sub->add_flag("--hard", options->hard,
                "gaps down to 2r + 0.08 m, doorways 0.8-1.1 m, 180/270 deg fields of view, correlated and "
                "overlapping priors, truth up to 3.5 sigma away");
  sub->add_option("--time-limit", options->time_limit, "sim.time_limit (default: estimated from the world)")
      ->check(app::seconds())
      ->option_text("S");
  sub->add_option("--out", *out, "the scenario file to write (- for standard output)")->required()->option_text("FILE.yaml");
  sub->callback([family, options, out, &exit_code] {
    worldgen::Options o = *options;
    o.family = *worldgen::parseFamily(*family);
    if (*family == "swap" && o.objects == 0) o.objects = 2;
    exit_code = writeWorld(o, *out);
  });
}

}  // namespace rimp::cli
