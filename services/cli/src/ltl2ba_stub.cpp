// Built when the symbolic library is not part of the build: say so instead of pretending.
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

void addLtl2ba(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("ltl2ba", "(not in this build: no symbolic library)");
  sub->allow_extras();
  sub->callback([&exit_code] {
    std::cerr << "rimp ltl2ba: this build has no symbolic library (services/symbolic)\n";
    exit_code = 1;
  });
}

}  // namespace rimp::cli
