// Built when the symbolic library is not part of the build: say so instead of pretending.
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

int task(const Args&) {
  std::cerr << "rimp task: this build has no symbolic library (services/symbolic)\n";
  return 1;
}

}  // namespace rimp::cli
