#include "rimp/symbolic/ltl2ba_cli.hpp"

#include "rimp/symbolic/controller.hpp"
#include "rimp/symbolic/translator.hpp"

#include <ostream>

namespace rimp::symbolic {

int runLtl2ba(const Ltl2baRequest& request, std::ostream& out, std::ostream& err) {
  ParseOptions parse;
  parse.source = "formula";
  if (request.task) parse.mode = LtlMode::Task;
  if (request.have_objects || !request.regions.empty()) {
    PredicateSet preds;
    preds.objects = request.objects;
    preds.regions = request.regions;
    parse.predicates = preds;
  }
  TranslateOptions translate;
  translate.max_states = request.max_states;
  try {
    TranslationStats st;
    BuchiAutomaton ba = translateLtl(request.formula, parse, translate, &st);
    if (request.explain) {
      SymbolicController c(ba);
      out << c.explain().toString();
      return 0;
    }
    switch (request.format) {
      case Ltl2baRequest::Format::Hoa: writeHoa(ba, out); break;
      case Ltl2baRequest::Format::Spin: writeNeverClaim(ba, out); break;
      case Ltl2baRequest::Format::Dot: writeDot(ba, out); break;
    }
    if (request.stats)
      err << "states " << st.ba_states << ", edges " << st.ba_edges << ", transitions " << st.ba_cubes
          << ", generalized states " << st.gba_states_simplified << ", time " << st.seconds * 1e3 << " ms\n";
    return 0;
  } catch (const LtlParseError& e) {
    err << e.what() << "\n";
    return 2;
  } catch (const StateLimitError& e) {
    err << "rimp ltl2ba: " << e.what() << "\n";
    return 1;
  } catch (const std::invalid_argument& e) {
    err << "rimp ltl2ba: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "rimp ltl2ba: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace rimp::symbolic
