// `rimp ltl2ba`: forwards to the symbolic library, which owns parsing, translation and output.
#include <iostream>

#include "commands.hpp"
#include "rimp/symbolic/ltl2ba_cli.hpp"

namespace rimp::cli {

int ltl2ba(const Args& args) { return rimp::symbolic::runLtl2ba(args, std::cout, std::cerr); }

}  // namespace rimp::cli
