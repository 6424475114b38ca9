// libFuzzer target: any bytes given as a scenario file produce diagnostics or a scenario, never a
// crash, hang or an exception other than ScenarioError.
#include "rimp/scenario/scenario.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto diagnostics = rimp::scenario::validateText(text, "fuzz.yaml");
  for (const auto& d : diagnostics) {
    if (d.reason.empty()) __builtin_trap();
  }
  try {
    (void)rimp::scenario::parseScenarioWithTruth(text, "fuzz.yaml");
    if (!diagnostics.empty()) __builtin_trap();  // the two entry points must agree
  } catch (const rimp::scenario::ScenarioError& error) {
    if (error.diagnostics().size() != diagnostics.size()) __builtin_trap();
  }
  return 0;
}
