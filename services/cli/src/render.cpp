// rimp render RUN [--at t1,t2,... [--panels [--per-row N]]] [--out DIR] [--scenario FILE]:
// pictures of a recorded run (RUN/recording.mcap over RUN/scenario.yaml) in the style of the
// paper's Figs. 4-6; --panels puts the --at snapshots into one figure (Fig. 4's strips).
#include <filesystem>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "rimp/scenario/scenario.hpp"
#include "rimp/viz/viz.hpp"

namespace rimp::cli {

int render(const Args& args) {
  const char* usage =
      "(usage: rimp render RUN [--at t1,t2,... [--panels [--per-row N]]] [--out DIR] [--scenario FILE])";
  std::string run_dir, out_dir, scenario_path;
  viz::RenderOptions options;
  bool per_row_given = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--at" && i + 1 < args.size()) {
      std::stringstream list(args[++i]);
      std::string item;
      while (std::getline(list, item, ',')) {
        double t = 0;
        if (!parseDouble("render", "--at", item, t) || t < 0) {
          std::cerr << "rimp render: --at expects non-negative sim times in seconds, comma separated\n";
          return 2;
        }
        options.snapshot_times.push_back(t);
      }
    } else if (args[i] == "--panels") {
      options.panels = true;
    } else if (args[i] == "--per-row" && i + 1 < args.size()) {
      long n = 0;
      if (!parseInt("render", "--per-row", args[++i], n)) return 2;
      if (n < 1 || n > viz::kMaxPanels) {
        std::cerr << "rimp render: --per-row expects 1.." << viz::kMaxPanels << " panels per row\n";
        return 2;
      }
      options.panels_per_row = static_cast<int>(n);
      per_row_given = true;
    } else if (args[i] == "--out" && i + 1 < args.size()) {
      out_dir = args[++i];
    } else if (args[i] == "--scenario" && i + 1 < args.size()) {
      scenario_path = args[++i];
    } else if (run_dir.empty() && args[i].rfind("--", 0) != 0) {
      run_dir = args[i];
    } else {
      std::cerr << "rimp render: unknown argument '" << args[i] << "' " << usage << "\n";
      return 2;
    }
  }
  if (run_dir.empty()) {
    std::cerr << "rimp render: which run folder? " << usage << "\n";
    return 2;
  }
  if (options.panels && options.snapshot_times.empty()) {
    std::cerr << "rimp render: --panels needs the panels' times: --at t1,t2,... " << usage << "\n";
    return 2;
  }
  if (per_row_given && !options.panels) {
    std::cerr << "rimp render: --per-row only applies with --panels " << usage << "\n";
    return 2;
  }
  if (options.panels && options.snapshot_times.size() > static_cast<std::size_t>(viz::kMaxPanels)) {
    std::cerr << "rimp render: --panels draws at most " << viz::kMaxPanels << " panels, --at gave "
              << options.snapshot_times.size() << " times\n";
    return 2;
  }
  const auto run = std::filesystem::path(run_dir);
  const std::string recording = (run / "recording.mcap").string();
  if (!std::filesystem::exists(recording)) {
    std::cerr << "rimp render: " << recording
              << ": no recording (deploy/run.sh leaves one; or record with `rimp record --out FILE.mcap`)\n";
    return 2;
  }
  if (scenario_path.empty()) scenario_path = (run / "scenario.yaml").string();
  if (!std::filesystem::exists(scenario_path)) {
    std::cerr << "rimp render: " << scenario_path << ": no scenario (give one with --scenario FILE)\n";
    return 2;
  }
  if (out_dir.empty()) out_dir = run_dir;
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "rimp render: " << out_dir << ": cannot create the folder: " << ec.message() << "\n";
    return 2;
  }
  scenario::ScenarioWithTruth scenario;
  try {
    scenario = scenario::loadScenarioWithTruth(scenario_path);
  } catch (const scenario::ScenarioError& e) {
    for (const auto& d : e.diagnostics()) std::cerr << "rimp render: " << d.format() << "\n";
    return 2;
  }
  viz::RunRecord record;
  try {
    record = viz::readRecording(recording);
  } catch (const viz::VizError& e) {
    std::cerr << "rimp render: " << e.what() << "\n";
    return 2;
  }
  if (record.truncated) {
    std::cerr << "rimp render: warning: " << recording
              << " was not finalized (recorder killed?); drawing what it holds\n";
  }
  // Times are checked against the recording here, so a wrong one is a usage error (exit 2)
  // with the run's span, before any picture is written.
  for (double t : options.snapshot_times) {
    if (t > record.t_end + 1e-6) {
      std::cerr << "rimp render: --at " << t << " lies outside the run: " << recording << " spans t = 0.."
                << record.t_end << " s\n";
      return 2;
    }
  }
  std::vector<std::string> files;
  try {
    files = viz::renderRun(scenario, record, out_dir, options);
  } catch (const viz::VizError& e) {
    std::cerr << "rimp render: " << e.what() << "\n";
    return 1;
  }
  std::cout << "rimp render: " << record.messages << " messages, t = 0.." << record.t_end << " s:\n";
  for (const auto& f : files) std::cout << "  " << f << "\n";
  return 0;
}

}  // namespace rimp::cli
