// `rimp ltl2ba [--hoa|--spin|--dot] [--task] [--objects 1,2] [--regions r1,r2] [--stats] [--explain]
//  [--max-states N] FORMULA` as a library function: the `rimp` command (services/cli) parses the
// command line (CLI11) and hands the request here, which owns translation and output.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "rimp/symbolic/translator.hpp"

namespace rimp::symbolic {

struct Ltl2baRequest {
  enum class Format { Hoa, Spin, Dot };
  Format format{Format::Hoa};
  bool task{false};             ///< the paper's fragment: no X, no negation
  bool have_objects{false};     ///< objects and regions given: check grasp_<i> / release_<i>_<r>
  std::vector<int> objects;
  std::vector<std::string> regions;
  bool stats{false};            ///< sizes and translation time to err
  bool explain{false};          ///< the controller's view instead of the automaton
  int max_states{kDefaultMaxStates};
  std::string formula;          ///< words of an unquoted formula joined by spaces
};

/// Exit codes: 0 success, 1 translation failure (state limit), 2 a formula error (the positioned
/// message goes to err).
int runLtl2ba(const Ltl2baRequest& request, std::ostream& out, std::ostream& err);

}  // namespace rimp::symbolic
