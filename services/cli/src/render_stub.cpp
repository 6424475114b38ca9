// Built when the viz library is not part of the build (-DRIMP_EXCLUDE=viz): say so instead of
// pretending.
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

void addRender(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("render", "(not in this build: no viz library)");
  sub->allow_extras();
  sub->callback([&exit_code] {
    std::cerr << "rimp render: this build has no viz library (services/viz; configured with RIMP_EXCLUDE=viz?)\n";
    exit_code = 1;
  });
}

}  // namespace rimp::cli
