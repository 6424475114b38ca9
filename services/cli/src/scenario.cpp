// rimp scenario check FILE...: validates scenario files with the same loader the processes use.
#include <iostream>

#include "commands.hpp"
#include "rimp/scenario/scenario.hpp"

namespace rimp::cli {

int scenario(const Args& args) {
  if (args.size() < 2 || args[0] != "check") {
    std::cerr << "usage: rimp scenario check FILE...\n";
    return 2;
  }
  int status = 0;
  for (std::size_t i = 1; i < args.size(); ++i) {
    try {
      const auto s = rimp::scenario::loadScenarioWithTruth(args[i]);
      if (const auto problem = taskProblem(s.knowledge)) {
        std::cerr << args[i] << ": task: " << *problem << "\n";
        status = 2;
        continue;
      }
      std::cout << args[i] << ": ok (" << s.knowledge.objects.size() << " objects, "
                << s.knowledge.regions.size() << " regions, task " << s.knowledge.task << ")\n";
    } catch (const rimp::scenario::ScenarioError& e) {
      std::cerr << e.what() << "\n";
      status = 2;
    }
  }
  return status;
}

}  // namespace rimp::cli
