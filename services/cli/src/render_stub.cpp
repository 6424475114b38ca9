// Built when the viz library is not part of the build (-DRIMP_EXCLUDE=viz): say so instead of
// pretending.
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

int render(const Args&) {
  std::cerr << "rimp render: this build has no viz library (services/viz; configured with RIMP_EXCLUDE=viz?)\n";
  return 1;
}

}  // namespace rimp::cli
