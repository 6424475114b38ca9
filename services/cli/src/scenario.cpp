// rimp scenario check FILE...: validates scenario files with the same loader the processes use.
#include <iostream>

#include "commands.hpp"
#include "rimp/scenario/scenario.hpp"

namespace rimp::cli {

namespace {

int check(const Args& files) {
  int status = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    try {
      const auto s = rimp::scenario::loadScenarioWithTruth(files[i]);
      if (const auto problem = taskProblem(s.knowledge)) {
        std::cerr << files[i] << ": task: " << *problem << "\n";
        status = 2;
        continue;
      }
      std::cout << files[i] << ": ok (" << s.knowledge.objects.size() << " objects, "
                << s.knowledge.regions.size() << " regions, task " << s.knowledge.task << ")\n";
    } catch (const rimp::scenario::ScenarioError& e) {
      std::cerr << e.what() << "\n";
      status = 2;
    }
  }
  return status;
}

}  // namespace

void addScenario(CLI::App& rimp, int& exit_code) {
  auto* scenario = rimp.add_subcommand("scenario", "scenario files");
  scenario->require_subcommand(1);
  auto* sub = scenario->add_subcommand(
      "check", "validate scenario files, task formula included (exit 2 at an invalid one, with file:line:col)");
  auto files = std::make_shared<Args>();
  sub->add_option("FILE", *files, "scenario files (YAML)")->required()->option_text("FILE");
  sub->callback([files, &exit_code] { exit_code = check(*files); });
}

}  // namespace rimp::cli
