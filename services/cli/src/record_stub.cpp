// Built when the MCAP library is not part of the build (-DRIMP_EXCLUDE=mcap): say so instead of
// pretending.
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

void addRecord(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("record", "(not in this build: no MCAP library)");
  sub->allow_extras();
  sub->callback([&exit_code] {
    std::cerr << "rimp record: this build has no MCAP library (common/mcap; configured with RIMP_EXCLUDE=mcap?)\n";
    exit_code = 1;
  });
}

}  // namespace rimp::cli
