// libFuzzer target: any input text either parses or raises LtlParseError; what parses translates
// (within small limits) or reports a limit, and its printed form reads back to the same formula.
#include "rimp/symbolic/buchi.hpp"
#include "rimp/symbolic/rewrite.hpp"
#include "rimp/symbolic/translator.hpp"

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

using namespace rimp::symbolic;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 400) return 0;
  std::string text(reinterpret_cast<const char*>(data), size);
  for (int mode = 0; mode < 2; ++mode) {
    LtlContext c;
    ParseOptions o;
    if (mode == 1) {
      o.mode = LtlMode::Task;
      o.predicates = PredicateSet{{1, 2}, {"r1", "r2"}};
    }
    Formula f = nullptr;
    try {
      f = parseLtl(c, text, o);
    } catch (const LtlParseError& e) {
      if (e.line() < 1 || e.column() < 1) std::abort();
      continue;
    }
    Formula back = parseLtl(c, toString(c, f));
    if (toNnf(c, back) != toNnf(c, f)) std::abort();
    if (f->size > 60) continue;
    try {
      TranslateOptions t;
      t.max_states = 3000;
      BuchiAutomaton ba = translate(c, f, t);
      ba.validate();
      std::ostringstream out;
      writeHoa(ba, out);
      writeNeverClaim(ba, out);
      writeDot(ba, out);
    } catch (const std::invalid_argument&) {
    } catch (const std::runtime_error&) {
    }
  }
  return 0;
}
