// The `rimp` command for people: one subcommand per file, each adding itself to the CLI11 app.
// Exit codes: 0 success, 1 runtime failure, 2 bad usage or input (with one line saying what).
//
// Two executables share these files (see CMakeLists.txt): `rimp` links no DDS library and runs
// the light subcommands itself (ltl2ba, task, scenario, run, batch, ...); for any other word it
// execs its sibling `rimp-dds`, which has every subcommand. So translating a formula never pays
// for loading Fast DDS (or Cairo).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rimp/app/cli.hpp"

namespace rimp::scenario {
struct Knowledge;
}

namespace rimp::cli {

using Args = std::vector<std::string>;

/// Each subcommand adds itself to the `rimp` app; its callback runs the command and sets exit_code.
// Light, in both executables (no DDS, no Cairo):
void addScenario(CLI::App& rimp, int& exit_code);
void addLtl2ba(CLI::App& rimp, int& exit_code);
void addTask(CLI::App& rimp, int& exit_code);
void addRun(CLI::App& rimp, int& exit_code);
void addBatch(CLI::App& rimp, int& exit_code);
void addGenerate(CLI::App& rimp, int& exit_code);
// rimp-dds only:
void addRender(CLI::App& rimp, int& exit_code);  // also: CDR recordings are decoded with the DDS types
void addTopics(CLI::App& rimp, int& exit_code);
void addEcho(CLI::App& rimp, int& exit_code);
void addPub(CLI::App& rimp, int& exit_code);
void addWait(CLI::App& rimp, int& exit_code);
void addMonitor(CLI::App& rimp, int& exit_code);
void addRecord(CLI::App& rimp, int& exit_code);
void addBridge(CLI::App& rimp, int& exit_code);

/// Why the scenario's task formula would be refused by rimp-symbolic, if it would (nothing in a
/// build without the symbolic library).
std::optional<std::string> taskProblem(const scenario::Knowledge& knowledge);

/// The words typed after the subcommand's name, as they were (run and batch hand them to the
/// deploy scripts unchanged). Set by main before parsing.
const Args& wordsAfterCommand();

/// Commands that spin register their stop here, so SIGINT/SIGTERM ends them cleanly. Keep the
/// returned hook alive no longer than what `stop` refers to: its destructor unregisters.
/// (rimp-dds only: it is defined next to the DDS signal guard.)
class StopHook {
 public:
  StopHook() = default;
  StopHook(const StopHook&) = delete;
  StopHook& operator=(const StopHook&) = delete;
  ~StopHook();
};
[[nodiscard]] std::unique_ptr<StopHook> onStopSignal(std::function<void()> stop);

}  // namespace rimp::cli
