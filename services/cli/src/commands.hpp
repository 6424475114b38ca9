// The `rimp` command for people: one function per subcommand, each returning an exit code
// (0 success, 1 runtime failure, 2 bad usage or input).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace rimp::scenario {
struct Knowledge;
}

namespace rimp::cli {

using Args = std::vector<std::string>;

/// Commands that spin register their stop here, so SIGINT/SIGTERM ends them cleanly. Keep the
/// returned hook alive no longer than what `stop` refers to: its destructor unregisters.
class StopHook {
 public:
  StopHook() = default;
  StopHook(const StopHook&) = delete;
  StopHook& operator=(const StopHook&) = delete;
  ~StopHook();
};
[[nodiscard]] std::unique_ptr<StopHook> onStopSignal(std::function<void()> stop);

int topics(const Args& args);
int echo(const Args& args);
int pub(const Args& args);
int scenario(const Args& args);
int ltl2ba(const Args& args);
int task(const Args& args);
/// Why the scenario's task formula would be refused by rimp-symbolic, if it would (nothing in a
/// build without the symbolic library).
std::optional<std::string> taskProblem(const scenario::Knowledge& knowledge);
int wait(const Args& args);
int monitor(const Args& args);
int batch(const Args& args);
int run(const Args& args);
int record(const Args& args);
int render(const Args& args);
/// rimp generate FAMILY --seed N ... --out FILE.yaml (services/cli/src/generate.cpp).
int generate(const Args& args);

/// Parses a number option value, printing "rimp <cmd>: <option> expects ..." on failure.
bool parseDouble(const std::string& command, const std::string& option, const std::string& text,
                 double& out);
bool parseInt(const std::string& command, const std::string& option, const std::string& text,
              long& out);

}  // namespace rimp::cli
