// bench_informative_hard: the informative planner on problems that are hard (issue 14), against
// RIG-tree as a peer baseline, through ompl::tools::Benchmark.
//
// 1. Set-up per request at 20 objects and 30 obstacles (target: at most 1 ms), the collision map
//    kept between requests: cold (first request), warm (same map, new start), after a map update
//    taken by updateMap() (what rimp-informative does on rt/rimp/map: tiles near new obstacles
//    go stale), after one pre-computed in full, and after one that only came with the request.
//    Wall and CPU time: the machine may be shared.
// 2. Hard scenes: N = 5, 12, 20 objects correlated in clusters of 4 (a shared placement error, so
//    measuring one informs the others: the tree carries the joint covariance of the target's
//    cluster), 10 walls and 20 disks, a threshold that needs several close measurements. The
//    exhaustive oracle is run with a node cap to show it cannot finish; the reference J_ref is the
//    best of long runs of both planners (and of every benchmark run). Anytime curves: the median
//    over runs of J(t) / J_ref at fixed times, and the share of runs with a solution by then.
//    ompl::tools::Benchmark writes one .log per scene (OMPL 1.5 format: load them with
//    ompl_benchmark_statistics.py into a database for Planner Arena).
//   bench_informative_hard [--quick] [--runs R] [--time S] [--reference-time S] [--out DIR]
#include "rimp/informative/exact_oracle.hpp"
#include "rimp/informative/informative_planner.hpp"
#include "rimp/informative/rig_tree.hpp"

#include "hard_problems.hpp"

#include <ompl/base/ProblemDefinition.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

using namespace rimp::informative;
using Clock = std::chrono::steady_clock;

namespace {

double cpuNow() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

struct SetupFigure {
  std::vector<double> wall_ms, cpu_ms;
  std::map<std::string, int> outcomes;
  void add(double wall, double cpu) {
    wall_ms.push_back(1e3 * wall);
    cpu_ms.push_back(1e3 * cpu);
  }
  void print(const char* label) const {
    std::string answers;
    for (const auto& [outcome, count] : outcomes) answers += " " + outcome + " " + std::to_string(count);
    std::printf("  %-34s wall median %7.3f ms (max %7.3f)  CPU median %7.3f ms (max %7.3f)  [%zu requests:%s]\n", label,
                median(wall_ms), *std::max_element(wall_ms.begin(), wall_ms.end()), median(cpu_ms),
                *std::max_element(cpu_ms.begin(), cpu_ms.end()), wall_ms.size(), answers.c_str());
  }
};

// One request with a one-iteration search: its CPU is the set-up's (plus one iteration).
void timedRequest(InformativePlanner& planner, PlanRequest request, SetupFigure& figure) {
  request.params.max_iterations = 1;
  const double cpu0 = cpuNow();
  const PlanResult result = planner.plan(request);
  figure.add(planner.lastSetupSeconds(), cpuNow() - cpu0);
  // A search of one iteration rarely finds the plan: "infeasible (budget)" is the expected answer.
  ++figure.outcomes[result.outcome == PlanOutcome::infeasible && result.stats.iterations > 0 ? "searched"
                                                                                             : toString(result.outcome)];
}

void setupBenchmark() {
  std::printf("set-up per request, 20 objects, 30 obstacles (10 walls, 20 disks), 14 m x 14 m, step 0.5 m "
              "(target <= 1 ms)\n");
  SetupFigure cold, warm, updated, prebuilt, grown, fresh_planner;
  for (std::uint64_t scene = 1; scene <= 8; ++scene) {
    testing::HardSceneSpec spec;
    spec.objects = 20;
    const PlanRequest base = testing::hardScene(spec, scene);
    // The map seen so far: two thirds of the disks; the rest are sensed later.
    PlanRequest request = base;
    request.map.disks.resize(14);
    InformativePlanner planner;
    timedRequest(planner, request, cold);
    const CollisionMap probe(base.map, false);
    std::mt19937_64 rng(scene);
    std::uniform_real_distribution<double> unit(0.0, spec.size);
    const auto moveStart = [&](PlanRequest& r) {
      for (;;) {
        const Vec2 p(unit(rng), unit(rng));
        if (probe.isDiskFree(p, r.robot_radius + 0.05)) {
          r.start.position = p;
          return;
        }
      }
    };
    for (int k = 0; k < 5; ++k) {
      moveStart(request);
      timedRequest(planner, request, warm);
    }
    // A map update with three more disks, taken between requests as rimp-informative does (the
    // kept map grown, tiles near the new disks stale), then fully pre-computed.
    request.map.disks.assign(base.map.disks.begin(), base.map.disks.begin() + 16);
    planner.updateMap(request.map);
    moveStart(request);
    timedRequest(planner, request, updated);
    request.map.disks.assign(base.map.disks.begin(), base.map.disks.begin() + 17);
    planner.updateMap(request.map, true);
    moveStart(request);
    timedRequest(planner, request, prebuilt);
    // Three more, arriving only with the request.
    request.map = base.map;
    moveStart(request);
    timedRequest(planner, request, grown);
    InformativePlanner once;  // what every request cost before the map was kept
    timedRequest(once, request, fresh_planner);
  }
  cold.print("cold (first request, map built)");
  warm.print("warm (kept map, new start)");
  updated.print("after a map update (lazy tiles)");
  prebuilt.print("after a pre-computed map update");
  grown.print("after a map update in the request");
  fresh_planner.print("fresh planner per request");
  std::printf("  target <= 1 ms per request on a kept map: warm CPU median %.3f ms -> %s\n\n", median(warm.cpu_ms),
              median(warm.cpu_ms) <= 1.0 ? "met" : "NOT met");
}

// ---- hard scenes through ompl::tools::Benchmark ------------------------------------------------

struct Scene {
  std::string name;
  PlanRequest request;
  std::shared_ptr<PlanningContext> context;
};

double bestOfLongRuns(const Scene& scene, double seconds, int runs) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < runs; ++k) {
    PlanRequest request = scene.request;
    request.params.seed = 1000 + k;
    request.params.max_iterations = 100000000;
    auto context = std::make_shared<PlanningContext>(request);
    std::shared_ptr<ompl::base::Planner> planner;
    if (k % 3 == 2) {
      planner = std::make_shared<RigTree>(context->spaceInformation(), context);
      planner->params().setParam("max_iterations", "100000000");
    } else {
      auto tree = std::make_shared<InformationTree>(context->spaceInformation(), context);
      if (k % 3 == 1) tree->setGroupCap(10);  // a different heuristic cap widens the reference
      planner = tree;
    }
    auto pdef = std::make_shared<ompl::base::ProblemDefinition>(context->spaceInformation());
    ompl::base::ScopedState<> start(context->spaceInformation());
    fromVec2(request.start.position, start.get());
    pdef->addStartState(start);
    pdef->setGoal(std::make_shared<InformationGoal>(context->spaceInformation()));
    planner->setProblemDefinition(pdef);
    planner->setup();
    planner->solve(seconds);
    const double cost = std::stod(planner->getPlannerProgressProperties().at("best cost REAL")());
    std::printf("    reference run %d (%s%s): J %.6g\n", k, planner->getName().c_str(),
                k % 3 == 1 ? ", group cap 10" : "", cost);
    best = std::min(best, cost);
  }
  return best;
}

void hardBenchmark(const std::string& out_dir, int runs, double seconds, double reference_seconds, int reference_runs) {
  std::filesystem::create_directories(out_dir);
  const std::vector<double> checkpoints{0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0};
  std::printf("hard scenes: clusters of 5 correlated objects within 4 m (shared variance 0.9 of 4 m^2), 10 walls + 20 disks, "
              "14 m x 14 m, range 3 m, sigma_min 0.05 m, eps 5e-8; %d runs x %.1f s per planner\n",
              runs, seconds);
  for (int n : {5, 12, 20}) {
    Scene scene;
    testing::HardSceneSpec spec;
    spec.objects = n;
    scene.name = "hard_N" + std::to_string(n);
    scene.request = testing::hardScene(spec, static_cast<std::uint64_t>(n));
    scene.request.params.max_iterations = 100000000;  // time-bounded runs
    scene.context = std::make_shared<PlanningContext>(scene.request);
    std::printf("\n%s: component %zu objects (joint %zux%zu per node), sensing region %zu cells, %d lattice cells%s\n",
                scene.name.c_str(), scene.context->component().size(), 2 * scene.context->component().size(),
                2 * scene.context->component().size(), scene.context->sensingRegion().size(),
                scene.context->lattice().cellCount(),
                scene.context->infeasibility().empty() ? "" : (" INFEASIBLE: " + scene.context->infeasibility()).c_str());
    if (!scene.context->infeasibility().empty()) continue;

    // The exhaustive oracle with a growing node cap, until it completes or 10 s have gone (its
    // dominance test against every node of a cell grows quadratically with the archive).
    {
      const auto t_oracle = Clock::now();
      OracleResult oracle;
      long cap = 5000;
      for (; std::chrono::duration<double>(Clock::now() - t_oracle).count() < 10.0; cap *= 2) {
        oracle = solveExactly(*scene.context, cap);
        if (oracle.complete) break;
      }
      std::printf("  exhaustive oracle: %s after %ld nodes, %.1f s in all%s\n",
                  oracle.complete ? "complete" : "did not finish (node cap)", oracle.nodes,
                  std::chrono::duration<double>(Clock::now() - t_oracle).count(),
                  oracle.complete ? (", J* " + std::to_string(oracle.cost)).c_str() : "");
    }

    double reference = bestOfLongRuns(scene, reference_seconds, reference_runs);

    // ompl::tools::Benchmark over the scene's SimpleSetup.
    ompl::geometric::SimpleSetup setup(scene.context->spaceInformation());
    ompl::base::ScopedState<> start(scene.context->spaceInformation());
    fromVec2(scene.request.start.position, start.get());
    setup.setStartState(start);
    setup.setGoal(std::make_shared<InformationGoal>(scene.context->spaceInformation()));
    ompl::tools::Benchmark benchmark(setup, scene.name);
    benchmark.addExperimentParameter("objects", "INTEGER", std::to_string(n));
    benchmark.addExperimentParameter("obstacles", "INTEGER", std::to_string(spec.walls + spec.disks));
    benchmark.addExperimentParameter("eps", "REAL", std::to_string(spec.eps));
    benchmark.addExperimentParameter("component", "INTEGER", std::to_string(scene.context->component().size()));
    benchmark.addPlanner(std::make_shared<InformationTree>(scene.context->spaceInformation(), scene.context));
    benchmark.addPlanner(std::make_shared<RigTree>(scene.context->spaceInformation(), scene.context));
    // A new seed per run (the planners own their RNGs), and J of the run as a run property.
    int run_counter = 0;
    benchmark.setPreRunEvent([&](const ompl::base::PlannerPtr& planner) {
      planner->params().setParam("seed", std::to_string(++run_counter));
    });
    benchmark.setPostRunEvent([](const ompl::base::PlannerPtr& planner, ompl::tools::Benchmark::RunProperties& run) {
      run["information cost REAL"] = planner->getPlannerProgressProperties().at("best cost REAL")();
      run["iterations INTEGER"] = planner->getPlannerProgressProperties().at("iterations INTEGER")();
    });
    ompl::tools::Benchmark::Request request(seconds, 4096.0, static_cast<unsigned>(runs), 0.01, false, false, false);
    benchmark.benchmark(request);
    const std::string log = out_dir + "/" + scene.name + ".log";
    benchmark.saveResultsToFile(log.c_str());

    const auto& data = benchmark.getRecordedExperimentData();
    for (const auto& planner : data.planners)
      for (const auto& run : planner.runs)
        if (run.count("information cost REAL")) reference = std::min(reference, std::stod(run.at("information cost REAL")));
    std::printf("  J_ref = %.6g (best of the reference runs and of every benchmark run)\n", reference);
    std::printf("  %-16s", "J(t)/J_ref at t =");
    for (double t : checkpoints)
      if (t <= seconds + 1e-9) std::printf(" %9gs", t);
    std::printf("\n");
    for (const auto& planner : data.planners) {
      std::printf("  %-16s", planner.name.c_str());
      for (double t : checkpoints) {
        if (t > seconds + 1e-9) continue;
        std::vector<double> ratios;
        int solved = 0;
        for (const auto& progress : planner.runsProgressData) {
          double cost = std::numeric_limits<double>::infinity();
          for (const auto& sample : progress)
            if (std::stod(sample.at("time REAL")) <= t) cost = std::stod(sample.at("best cost REAL"));
          if (std::isfinite(cost)) ++solved;
          ratios.push_back(cost / reference);
        }
        if (solved * 2 > static_cast<int>(ratios.size()))
          std::printf(" %6.3f/%-2d", median(ratios), solved);
        else
          std::printf("     -/%-2d", solved);
      }
      std::vector<double> first;
      for (const auto& progress : planner.runsProgressData)
        for (const auto& sample : progress)
          if (std::isfinite(std::stod(sample.at("best cost REAL")))) {
            first.push_back(std::stod(sample.at("time REAL")));
            break;
          }
      std::printf("   first solution median %s\n",
                  first.empty() ? "none" : (std::to_string(1e3 * median(first)) + " ms (progress sampling 10 ms)").c_str());
    }
    std::printf("  (median J/J_ref over the runs / number of runs with a solution by then; '-' while fewer than half "
                "have one)\n  log: %s\n", log.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  installOmplSpdlogHandler();
  int runs = 5;
  double seconds = 3.0;
  double reference_seconds = 10.0;
  int reference_runs = 3;
  std::string out = "runs/bench_informative_hard";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_informative_hard: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--quick") {
      runs = 3;
      seconds = 1.0;
      reference_seconds = 3.0;
    } else if (a == "--runs") {
      runs = std::stoi(value());
    } else if (a == "--time") {
      seconds = std::stod(value());
    } else if (a == "--reference-time") {
      reference_seconds = std::stod(value());
    } else if (a == "--out") {
      out = value();
    } else {
      std::fprintf(stderr, "usage: bench_informative_hard [--quick] [--runs R] [--time S] [--reference-time S] [--out DIR]\n");
      return 2;
    }
  }
  if (runs < 1 || !(seconds > 0.0) || !(reference_seconds > 0.0)) {
    std::fprintf(stderr, "bench_informative_hard: --runs >= 1, --time and --reference-time > 0\n");
    return 2;
  }
  std::string load;
  std::getline(std::ifstream("/proc/loadavg"), load);
  std::printf("bench_informative_hard: load average %s, %u hardware threads\n\n", load.c_str(),
              std::thread::hardware_concurrency());
  setupBenchmark();
  hardBenchmark(out, runs, seconds, reference_seconds, reference_runs);
  return 0;
}
