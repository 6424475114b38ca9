#include "rimp/symbolic/ltl2ba_cli.hpp"

#include "rimp/symbolic/controller.hpp"
#include "rimp/symbolic/translator.hpp"

#include <ostream>
#include <sstream>

namespace rimp::symbolic {

namespace {
const char* kUsage =
    "usage: rimp ltl2ba [--hoa|--spin|--dot] [--task] [--objects 1,2,...] [--regions r1,r2,...]\n"
    "                   [--stats] FORMULA\n"
    "  Translates an LTL formula (Spin or Spot syntax) into a Büchi automaton.\n"
    "  --hoa      HOA v1 output (default)\n"
    "  --spin     Spin never claim\n"
    "  --dot      Graphviz DOT\n"
    "  --task     task mode: no X, no negation (the paper's fragment)\n"
    "  --objects  object ids that exist (checks grasp_<i> / release_<i>_<region>)\n"
    "  --regions  region names that exist (with --objects)\n"
    "  --stats    print sizes and translation time to stderr\n"
    "  --explain  print what the symbolic controller makes of it (sizes before/after pruning,\n"
    "             distance of the initial state, nominal actions) instead of the automaton\n";

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, ','))
    if (!cur.empty()) out.push_back(cur);
  return out;
}
}  // namespace

int runLtl2ba(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  enum class Format { Hoa, Spin, Dot } format = Format::Hoa;
  ParseOptions parse;
  parse.source = "formula";
  bool stats_wanted = false, have_objects = false, explain = false;
  PredicateSet preds;
  std::string formula;
  int formats = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      out << kUsage;
      return 0;
    }
    if (a == "--hoa") { format = Format::Hoa; ++formats; continue; }
    if (a == "--spin") { format = Format::Spin; ++formats; continue; }
    if (a == "--dot") { format = Format::Dot; ++formats; continue; }
    if (a == "--task") { parse.mode = LtlMode::Task; continue; }
    if (a == "--stats") { stats_wanted = true; continue; }
    if (a == "--explain") { explain = true; continue; }
    if (a == "--objects" || a == "--regions") {
      if (i + 1 >= args.size()) {
        err << "rimp ltl2ba: " << a << " expects a comma-separated list\n" << kUsage;
        return 2;
      }
      auto items = splitList(args[++i]);
      if (a == "--regions") {
        preds.regions = items;
      } else {
        have_objects = true;
        for (const auto& s : items) {
          try {
            std::size_t used = 0;
            int id = std::stoi(s, &used);
            if (used != s.size() || id < 1) throw std::invalid_argument(s);
            preds.objects.push_back(id);
          } catch (const std::exception&) {
            err << "rimp ltl2ba: --objects expects positive integers, got '" << s << "'\n";
            return 2;
          }
        }
      }
      continue;
    }
    if (a.size() > 1 && a[0] == '-' && a[1] == '-') {
      err << "rimp ltl2ba: unknown option '" << a << "'\n" << kUsage;
      return 2;
    }
    formula += (formula.empty() ? "" : " ") + a;  // an unquoted formula arrives as several words
  }
  if (formats > 1) {
    err << "rimp ltl2ba: choose one of --hoa, --spin, --dot\n";
    return 2;
  }
  if (formula.empty()) {
    err << "rimp ltl2ba: missing FORMULA\n" << kUsage;
    return 2;
  }
  if (have_objects || !preds.regions.empty()) parse.predicates = preds;
  try {
    TranslationStats st;
    BuchiAutomaton ba = translateLtl(formula, parse, {}, &st);
    if (explain) {
      SymbolicController c(ba);
      out << c.explain().toString();
      return 0;
    }
    switch (format) {
      case Format::Hoa: writeHoa(ba, out); break;
      case Format::Spin: writeNeverClaim(ba, out); break;
      case Format::Dot: writeDot(ba, out); break;
    }
    if (stats_wanted)
      err << "states " << st.ba_states << ", edges " << st.ba_edges << ", transitions " << st.ba_cubes
          << ", generalized states " << st.gba_states_simplified << ", time " << st.seconds * 1e3 << " ms\n";
    return 0;
  } catch (const LtlParseError& e) {
    err << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    err << "rimp ltl2ba: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "rimp ltl2ba: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace rimp::symbolic
