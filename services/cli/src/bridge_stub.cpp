// Built when websocketpp or Boost is missing: say so instead of pretending.
#include <iostream>

#include "commands.hpp"

namespace rimp::cli {

int bridge(const Args&) {
  std::cerr << "rimp bridge: this build has no websocketpp (install libwebsocketpp-dev and libboost-dev, "
               "e.g. with deploy/setup.sh, then configure again)\n";
  return 1;
}

}  // namespace rimp::cli
