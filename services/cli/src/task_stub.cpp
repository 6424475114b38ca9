// Built when the symbolic library is not part of the build: say so instead of pretending.
#include <iostream>

#include "commands.hpp"
#include "rimp/scenario/scenario.hpp"

namespace rimp::cli {

std::optional<std::string> taskProblem(const scenario::Knowledge&) {
  return std::nullopt;  // nothing to check the formula with; rimp-symbolic is not built either
}

void addTask(CLI::App& rimp, int& exit_code) {
  auto* task = rimp.add_subcommand("task", "(not in this build: no symbolic library, services/symbolic)");
  task->allow_extras();
  task->callback([&exit_code] {
    std::cerr << "rimp task: this build has no symbolic library (services/symbolic)\n";
    exit_code = 1;
  });
}

}  // namespace rimp::cli
