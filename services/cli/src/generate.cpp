// rimp generate FAMILY --seed N [--objects K] [--obstacles M] [--hard] [--time-limit S] --out FILE.yaml
// A random solvable scenario of a family (common/worldgen); the file is checked by the same
// loader and task parser as `rimp scenario check` before it is written.
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "rimp/worldgen/generate.hpp"

namespace rimp::cli {
namespace {

void generateUsage(std::ostream& out) {
  out << "usage: rimp generate FAMILY --seed N [--objects K] [--obstacles M] [--hard] [--time-limit S] --out FILE.yaml\n"
         "  FAMILY: ";
  for (const auto& f : worldgen::familyNames()) out << f << " ";
  out << "(swap = rotation of 2)\n"
         "  --out -  writes the scenario to standard output\n";
}

}  // namespace

int generate(const Args& args) {
  worldgen::Options options;
  std::string out;
  bool have_family = false, have_seed = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> const std::string* {
      if (i + 1 >= args.size()) {
        std::cerr << "rimp generate: " << a << " needs a value\n";
        return nullptr;
      }
      return &args[++i];
    };
    long n = 0;
    if (a == "-h" || a == "--help") {
      generateUsage(std::cout);
      return 0;
    } else if (a == "--seed") {
      const auto* v = value();
      if (v == nullptr || !parseInt("generate", a, *v, n)) return 2;
      if (n < 0) {
        std::cerr << "rimp generate: --seed must be non-negative, got " << n << "\n";
        return 2;
      }
      options.seed = static_cast<std::uint64_t>(n);
      have_seed = true;
    } else if (a == "--objects") {
      const auto* v = value();
      if (v == nullptr || !parseInt("generate", a, *v, n)) return 2;
      if (n < 1) {
        std::cerr << "rimp generate: --objects must be at least 1, got " << n << "\n";
        return 2;
      }
      options.objects = static_cast<int>(n);
    } else if (a == "--obstacles") {
      const auto* v = value();
      if (v == nullptr || !parseInt("generate", a, *v, n)) return 2;
      if (n < 0) {
        std::cerr << "rimp generate: --obstacles must be non-negative, got " << n << "\n";
        return 2;
      }
      options.obstacles = static_cast<int>(n);
    } else if (a == "--time-limit") {
      const auto* v = value();
      if (v == nullptr || !parseDouble("generate", a, *v, options.time_limit)) return 2;
      if (!(options.time_limit > 0)) {
        std::cerr << "rimp generate: --time-limit must be positive seconds, got " << *v << "\n";
        return 2;
      }
    } else if (a == "--hard") {
      options.hard = true;
    } else if (a == "--out") {
      const auto* v = value();
      if (v == nullptr) return 2;
      out = *v;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "rimp generate: unknown option '" << a << "'\n";
      generateUsage(std::cerr);
      return 2;
    } else if (!have_family) {
      const auto f = worldgen::parseFamily(a);
      if (!f) {
        std::cerr << "rimp generate: unknown family '" << a << "'\n";
        generateUsage(std::cerr);
        return 2;
      }
      options.family = *f;
      if (a == "swap" && options.objects == 0) options.objects = 2;
      have_family = true;
    } else {
      std::cerr << "rimp generate: one family only (got '" << a << "' too)\n";
      return 2;
    }
  }
  if (!have_family || !have_seed || out.empty()) {
    std::cerr << "rimp generate: " << (!have_family ? "FAMILY" : !have_seed ? "--seed" : "--out") << " is required\n";
    generateUsage(std::cerr);
    return 2;
  }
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

}  // namespace rimp::cli
