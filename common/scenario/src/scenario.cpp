// The parts of the scenario API that are not the loader: diagnostics and look-ups.
#include "rimp/scenario/scenario.hpp"

#include <algorithm>

namespace rimp::scenario {
namespace {

std::string joinDiagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string text;
  for (std::size_t i = 0; i < diagnostics.size(); ++i) {
    if (i) text += '\n';
    text += diagnostics[i].format();
  }
  return text;
}

}  // namespace

std::string Diagnostic::format() const {
  // The compiler convention "file:line:column: ..." lets editors jump to the problem.
  std::string text = file;
  if (line > 0) {
    text += ":" + std::to_string(line);
    if (column > 0) text += ":" + std::to_string(column);
  }
  text += ": ";
  if (!key.empty()) text += key + ": ";
  text += reason;
  return text;
}

ScenarioError::ScenarioError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(joinDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

const ObjectPrior* Knowledge::object(int id) const {
  const auto found = std::find_if(objects.begin(), objects.end(),
                                  [id](const ObjectPrior& o) { return o.id == id; });
  return found == objects.end() ? nullptr : &*found;
}

const Region* Knowledge::region(const std::string& region_name) const {
  const auto found = std::find_if(regions.begin(), regions.end(),
                                  [&](const Region& r) { return r.name == region_name; });
  return found == regions.end() ? nullptr : &*found;
}

}  // namespace rimp::scenario
