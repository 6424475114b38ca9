// `rimp ltl2ba [--hoa|--spin|--dot] [--task] [--objects 1,2] [--regions r1,r2] [--stats] [--explain]
//  FORMULA`
// as a library function, so the `rimp` command (services/cli) only forwards to it.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace rimp::symbolic {

/// args are the words after "ltl2ba". Exit codes: 0 success, 1 translation failure (size limit),
/// 2 bad usage or a formula error (the positioned message goes to err).
int runLtl2ba(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace rimp::symbolic
