// rimp task explain SCENARIO: what the symbolic controller makes of the scenario's task —
// automaton size before and after pruning, the distance of the initial state, and the nominal
// action sequence if every action succeeds (ties broken by distance from the start pose).
#include <iostream>

#include "commands.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/symbolic/controller.hpp"

namespace rimp::cli {

std::optional<std::string> taskProblem(const scenario::Knowledge& k) {
  // What rimp-symbolic does at start: translate the formula over the scenario's objects and
  // regions (a proposition naming neither is an error there too).
  symbolic::PredicateSet predicates;
  for (const auto& o : k.objects) predicates.objects.push_back(o.id);
  for (const auto& r : k.regions) predicates.regions.push_back(r.name);
  try {
    symbolic::SymbolicController::fromTask(k.task, predicates);
  } catch (const std::exception& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

namespace {

int explain(const std::string& file) {
  scenario::Knowledge k;
  try {
    k = scenario::loadKnowledge(file);
  } catch (const scenario::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  symbolic::PredicateSet predicates;
  for (const auto& o : k.objects) predicates.objects.push_back(o.id);
  for (const auto& r : k.regions) predicates.regions.push_back(r.name);
  try {
    auto controller = symbolic::SymbolicController::fromTask(k.task, predicates);
    const auto start = k.robot.initial_pose.position;
    const auto explanation = controller.explain([&](const symbolic::CandidateAction& a) {
      if (!a.action) return 0.0;
      if (a.action->kind == symbolic::ActionPredicate::Kind::Grasp) {
        const auto* o = k.object(a.action->object);
        return o != nullptr ? (o->mean - start).norm() : 0.0;
      }
      const auto* r = k.region(a.action->region);
      return r != nullptr ? (r->centroid() - start).norm() : 0.0;
    });
    std::cout << "task: " << k.task << "\n" << explanation.toString();
  } catch (const std::exception& e) {
    std::cerr << file << ": task: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

void addTask(CLI::App& rimp, int& exit_code) {
  auto* task = rimp.add_subcommand("task", "what the symbolic controller makes of a scenario's task");
  task->require_subcommand(1);
  auto* sub = task->add_subcommand(
      "explain", "automaton sizes before/after pruning, distance of the initial state, nominal action sequence");
  auto file = std::make_shared<std::string>();
  sub->add_option("SCENARIO", *file, "scenario file (YAML)")->required()->option_text("SCENARIO");
  sub->callback([file, &exit_code] { exit_code = explain(*file); });
}

}  // namespace rimp::cli
