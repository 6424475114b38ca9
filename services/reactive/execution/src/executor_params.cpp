#include "rimp/reactive/executor_params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rimp::reactive {

ExecutorParams ExecutorParams::fromScenario(const scenario::Knowledge& knowledge) {
  ExecutorParams p;
  static_cast<scenario::ExecutorSettings&>(p) = knowledge.executor;
  return p;
}

void ExecutorParams::validate() const {
  // The loader checked a scenario's section with file:line:col; this guards values set in code.
  std::vector<std::string> problems;
  for (const auto& q : scenario::executorParameters()) {
    using K = scenario::ExecutorParameter::Kind;
    double v = 0.0;
    if (q.kind == K::Real) v = this->*(q.real);
    else if (q.kind == K::Integer) v = this->*(q.integer);
    else if (q.kind == K::Choice) {
      bool ok = false;
      for (const auto& c : q.choices) ok = ok || c == this->*(q.text);
      if (!ok) problems.push_back(std::string(q.name) + " = '" + this->*(q.text) + "' is not one of the choices");
      continue;
    } else {
      continue;
    }
    if (!std::isfinite(v) || (q.min_open ? v <= q.min : v < q.min))
      problems.push_back(std::string(q.name) + " = " + scenario::valueText(*this, q) + " must be " +
                         (q.min_open ? "> " : ">= ") + std::to_string(q.min));
  }
  for (const auto& p : scenario::crossCheck(*this)) problems.push_back(p);
  if (problems.empty()) return;
  std::string all = "executor parameters: ";
  for (std::size_t k = 0; k < problems.size(); ++k) all += (k ? "; " : "") + problems[k];
  throw std::invalid_argument(all);
}

std::string ExecutorParams::describe() const {
  std::ostringstream o;
  o << "replan = " << (replan ? "true" : "false") << " (command line)\n";
  o << "informative = " << (informative ? "true" : "false") << " (command line)\n";
  for (const auto& q : scenario::executorParameters()) {
    o << q.name << " = " << scenario::valueText(*this, q);
    if (*q.unit) o << " " << q.unit;
    o << "\n";
  }
  return o.str();
}

}  // namespace rimp::reactive
