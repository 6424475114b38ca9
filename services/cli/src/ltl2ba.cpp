// `rimp ltl2ba`: the command line (CLI11) here; translation and output in the symbolic library.
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "rimp/symbolic/ltl2ba_cli.hpp"

namespace rimp::cli {

void addLtl2ba(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand("ltl2ba", "translate an LTL formula (Spin or Spot syntax) to a Büchi automaton");
  struct State {
    symbolic::Ltl2baRequest request;
    std::vector<std::string> words;
    std::vector<std::string> objects, regions;
    bool hoa{false}, spin{false}, dot{false};
  };
  auto s = std::make_shared<State>();
  auto* hoa = sub->add_flag("--hoa", s->hoa, "HOA v1 output (the default)");
  auto* spin = sub->add_flag("--spin", s->spin, "Spin never claim");
  auto* dot = sub->add_flag("--dot", s->dot, "Graphviz DOT");
  hoa->excludes(spin)->excludes(dot);
  spin->excludes(dot);
  sub->add_flag("--task", s->request.task, "task mode: no X, no negation (the paper's fragment)");
  sub->add_option("--objects", s->objects, "object ids that exist (checks grasp_<i> / release_<i>_<region>)")
      ->delimiter(',')
      ->transform(app::integer<int>(1))
      ->option_text("1,2,...");
  sub->add_option("--regions", s->regions, "region names that exist (with --objects)")
      ->delimiter(',')
      ->option_text("r1,r2,...");
  sub->add_flag("--stats", s->request.stats, "print sizes and translation time to stderr");
  sub->add_flag("--explain", s->request.explain,
                "print what the symbolic controller makes of it (sizes before/after pruning, distance of the "
                "initial state, nominal actions) instead of the automaton");
  sub->add_option("--max-states", s->request.max_states,
                  "state limit of the translation (exit 1 with a message when reached)")
      ->transform(app::integer<int>(1, 10'000'000))
      ->option_text("N")
      ->capture_default_str();
  sub->add_option("FORMULA", s->words, "the formula; unquoted words are joined by spaces")
      ->required()
      ->option_text("FORMULA");
  sub->callback([s, &exit_code] {
    auto& r = s->request;
    r.format = s->spin ? symbolic::Ltl2baRequest::Format::Spin
               : s->dot ? symbolic::Ltl2baRequest::Format::Dot
                        : symbolic::Ltl2baRequest::Format::Hoa;
    r.have_objects = !s->objects.empty();
    for (const auto& o : s->objects) r.objects.push_back(std::stoi(o));  // validated above
    for (const auto& name : s->regions)
      if (!name.empty()) r.regions.push_back(name);
    r.formula.clear();
    for (const auto& w : s->words) r.formula += (r.formula.empty() ? "" : " ") + w;
    exit_code = symbolic::runLtl2ba(r, std::cout, std::cerr);
  });
}

}  // namespace rimp::cli
