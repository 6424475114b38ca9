// Built when the MCAP library is not part of the build (-DRIMP_EXCLUDE=mcap): say so instead of
// pretending.
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

int record(const Args&) {
  std::cerr << "rimp record: this build has no MCAP library (common/mcap; configured with RIMP_EXCLUDE=mcap?)\n";
  return 1;
}

}  // namespace rimp::cli
