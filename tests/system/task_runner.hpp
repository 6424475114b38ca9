// The whole task with the symbolic controller choosing the actions, as rimp-symbolic drives
// it, on top of the in-process harness: shared by the task tests and the generated-world tests.
#pragma once

#include "harness.hpp"

#include "rimp/symbolic/controller.hpp"

#include <iostream>
#include <string>

namespace rimp::test {

namespace sym = rimp::symbolic;
using rimp::geometry::Vec2;

struct TaskRun {
  sym::DecisionKind end{sym::DecisionKind::Infeasible};
  std::string message;
  double sim_time{0.0};
  int actions{0};
  int failures{0};
  int fix_episodes{0};
};

// rimp-symbolic's cost (services/symbolic/app/main.cpp): a grasp costs the distance from the
// robot to the object's belief mean (published by the reactive controller), a release the
// distance to the region's centroid.
inline double symbolicCost(const sym::CandidateAction& a, const rimp::scenario::Knowledge& k,
                    const rimp::reactive::ActionExecutor& ex, const Vec2& robot) {
  if (!a.action) return 0.0;
  if (a.action->kind == sym::ActionPredicate::Kind::Grasp) {
    const auto* b = ex.belief(a.action->object);
    return b != nullptr ? (b->mean - robot).norm() : 0.0;
  }
  const auto* region = k.region(a.action->region);
  return region != nullptr ? (region->centroid() - robot).norm() : 0.0;
}

inline TaskRun runTask(rimp::test::SystemHarness& h, const rimp::scenario::Knowledge& k, double time_limit) {
  sym::PredicateSet predicates;
  for (const auto& o : k.objects) predicates.objects.push_back(o.id);
  for (const auto& r : k.regions) predicates.regions.push_back(r.name);
  auto controller = sym::SymbolicController::fromTask(k.task, predicates);
  TaskRun run;
  std::uint64_t id = 1;
  const double t0 = h.sim().robotState().time;
  while (true) {
    const Vec2 robot = h.sim().robotState().pose.position;
    const auto d = controller.next(
        [&](const sym::CandidateAction& a) { return symbolicCost(a, k, h.executor(), robot); });
    if (d.kind != sym::DecisionKind::Command || !d.action.action) {
      run.end = d.kind;
      run.message = d.message;
      break;
    }
    const auto& p = *d.action.action;
    rimp::reactive::Action a;
    a.id = id++;
    a.object = p.object;
    if (p.kind == sym::ActionPredicate::Kind::Grasp) {
      a.kind = rimp::reactive::ActionKind::Grasp;
    } else {
      a.kind = rimp::reactive::ActionKind::Release;
      a.region = p.region;
      a.target = k.region(p.region)->centroid();
    }
    const double left = time_limit - (h.sim().robotState().time - t0);
    if (left <= 0.0) {
      run.message = "sim-time limit reached";
      break;
    }
    const double start = h.sim().robotState().time;
    const auto outcome = h.run(a, left);
    const auto& st = h.executor().status();
    run.fix_episodes += st.fix_episodes;
    ++run.actions;
    std::cout << "  " << p.toString() << ": "
              << (outcome ? (outcome->succeeded ? "ok" : "FAILED (" + outcome->message + ")") : "did not end")
              << ", sim " << h.sim().robotState().time - start << " s, replans " << st.replans << ", fix episodes "
              << st.fix_episodes << (d.fallback_level > 0 ? ", fallback level " + std::to_string(d.fallback_level) : "")
              << "\n";
    if (!outcome) {
      run.message = "sim-time limit reached during " + p.toString();
      break;
    }
    if (outcome->succeeded) {
      controller.onSuccess();
    } else {
      ++run.failures;
      controller.onFailure();
    }
  }
  run.sim_time = h.sim().robotState().time - t0;
  std::cout << "  task: " << (run.end == sym::DecisionKind::Accomplished ? "accomplished" : "NOT accomplished")
            << " after " << run.actions << " actions (" << run.failures << " failed), sim " << run.sim_time
            << " s, fix episodes " << run.fix_episodes << ", collisions " << h.sim().collisionCount() << "\n";
  return run;
}

}  // namespace rimp::test
