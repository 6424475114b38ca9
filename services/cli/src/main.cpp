// rimp: the command for people. Every subcommand adds itself to one CLI11 app (commands.hpp).
//
// Built twice: as `rimp` (RIMP_CLI_FRONT, no DDS library linked), which runs the light subcommands
// itself and execs its sibling `rimp-dds` for anything else (the DDS subcommands, render, the
// top-level help, unknown words); and as `rimp-dds`, which has every subcommand.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include "commands.hpp"

#ifndef RIMP_CLI_FRONT
#include <spdlog/spdlog.h>

#include "rimp/dds/node.hpp"

namespace rimp::cli {
namespace {
rimp::dds::SignalGuard* g_signals = nullptr;
}
StopHook::~StopHook() {
  if (g_signals != nullptr) g_signals->onSignal(nullptr);
}
std::unique_ptr<StopHook> onStopSignal(std::function<void()> stop) {
  if (g_signals != nullptr) g_signals->onSignal([stop = std::move(stop)](int) { stop(); });
  return std::make_unique<StopHook>();
}
}  // namespace rimp::cli
#endif

namespace rimp::cli {
namespace {
Args g_words;
}
const Args& wordsAfterCommand() { return g_words; }
}  // namespace rimp::cli

namespace {

/// The subcommands both executables have (light: no DDS, no Cairo); `rimp` execs `rimp-dds` for
/// every other word.
void addFrontCommands(CLI::App& app, int& exit_code) {
  rimp::cli::addScenario(app, exit_code);
  rimp::cli::addLtl2ba(app, exit_code);
  rimp::cli::addTask(app, exit_code);
  rimp::cli::addRun(app, exit_code);
  rimp::cli::addBatch(app, exit_code);
  rimp::cli::addGenerate(app, exit_code);
}

#ifndef RIMP_CLI_FRONT
void addDdsCommands(CLI::App& app, int& exit_code) {
  rimp::cli::addTopics(app, exit_code);
  rimp::cli::addEcho(app, exit_code);
  rimp::cli::addPub(app, exit_code);
  rimp::cli::addWait(app, exit_code);
  rimp::cli::addMonitor(app, exit_code);
  rimp::cli::addRecord(app, exit_code);
  rimp::cli::addRender(app, exit_code);  // Cairo/X11 would cost the front ~10 ms; CDR is decoded with the DDS types
  rimp::cli::addBridge(app, exit_code);
}
#endif

// --version on every subcommand too, so `rimp <command> --version` answers like `rimp --version`.
void addVersionFlags(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    sub->set_version_flag("--version", rimp::app::versionString(), "print the version and exit");
    addVersionFlags(*sub);
  }
}

// One line per subcommand (and per sub-subcommand) with every option, from the app itself, so
// the overview cannot drift from what the commands accept.
std::string synopsis(const CLI::App& sub) {
  std::string line;
  for (const CLI::Option* opt : sub.get_options()) {
    const std::string name = opt->get_name();
    if (name == "--help" || name == "--version" || name == "-h,--help") continue;
    std::string text = opt->get_option_text();
    if (opt->get_positional()) {
      std::string word = text.empty() ? opt->get_name(true) : text;
      if (opt->get_items_expected_max() > 1) word += "...";
      line += " " + (opt->get_required() ? word : "[" + word + "]");
      continue;
    }
    std::string word = opt->get_name(false, false);
    const auto names = opt->get_lnames();
    if (!names.empty()) word = "--" + names.front();
    if (opt->get_items_expected_max() > 0) word += " " + (text.empty() ? opt->get_type_name() : text);
    line += " " + (opt->get_required() ? word : "[" + word + "]");
  }
  return line;
}

void overview(const CLI::App& app, std::ostream& out) {
  out << "usage: rimp <command> [options]   (rimp <command> --help for each; rimp --version)\n\n"
         "commands:\n";
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    const auto subs = sub->get_subcommands([](const CLI::App*) { return true; });
    if (subs.empty()) {
      out << "  " << sub->get_name() << synopsis(*sub) << "\n      " << sub->get_description() << "\n";
      continue;
    }
    for (const CLI::App* leaf : subs) {
      out << "  " << sub->get_name() << synopsis(*sub) << " " << leaf->get_name() << synopsis(*leaf) << "\n      "
          << leaf->get_description() << "\n";
    }
  }
  out << "\nexit codes: 0 success, 1 failure, 2 bad usage or input (one line says what)\n"
         "environment: RIMP_DOMAIN_ID (0..232, default 0), RIMP_DDS_PROFILE (loopback|lan|discovery_server),\n"
         "             RIMP_DISCOVERY_SERVER (IP:PORT), RIMP_CLOCK_MODE (lockstep|realtime)\n";
}

#ifdef RIMP_CLI_FRONT
// The sibling executable next to this one (both live in the build's services/cli).
[[noreturn]] void execSibling(char** argv) {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  std::string dir = ".";
  if (n > 0) {
    self[n] = '\0';
    dir = self;
    dir = dir.substr(0, dir.rfind('/'));
  }
  const std::string sibling = dir + "/rimp-dds";
  ::execv(sibling.c_str(), argv);  // argv[0] stays "rimp": messages and help name `rimp`
  std::cerr << "rimp: cannot run " << sibling << ": " << std::strerror(errno) << "\n";
  std::exit(1);
}
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("rimp: reactive informative planning for mobile manipulation", "rimp");
  rimp::app::setup(app);
  app.require_subcommand(1);
  int exit_code = 0;
  addFrontCommands(app, exit_code);
#ifdef RIMP_CLI_FRONT
  std::set<std::string> front;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) front.insert(sub->get_name());
  if (argc < 2 || front.count(argv[1]) == 0) execSibling(argv);
#else
  rimp::dds::SignalGuard signals;  // before any thread: Fast DDS's threads inherit the mask
  rimp::cli::g_signals = &signals;
  spdlog::set_level(spdlog::level::warn);
  addDdsCommands(app, exit_code);
#endif
  addVersionFlags(app);
  if (argc >= 2) rimp::cli::g_words.assign(argv + 2, argv + argc);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    if (!app.get_subcommands().empty()) return rimp::app::report(app, e);
    overview(app, std::cout);
    return 0;
  } catch (const CLI::ParseError& e) {
    return rimp::app::report(app, e);
#ifndef RIMP_CLI_FRONT
  } catch (const rimp::dds::DdsError& e) {
    // A malformed environment or profile is the user's input: exit 2 like any bad argument.
    std::cerr << rimp::app::commandPath(app) << ": " << e.what() << "\n";
    return 2;
#endif
  } catch (const std::exception& e) {
    std::cerr << rimp::app::commandPath(app) << ": " << e.what() << "\n";
    return 1;
  }
  return exit_code;
}
