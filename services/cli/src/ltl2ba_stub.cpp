// Built when the symbolic library is not part of the build: say so instead of pretending.
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

int ltl2ba(const Args&) {
  std::cerr << "rimp ltl2ba: this build has no symbolic library (services/symbolic)\n";
  return 1;
}

}  // namespace rimp::cli
