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

namespace {

struct RenderArgs {
  std::string run_dir, out_dir, scenario_path;
  std::vector<double> at;
  bool panels{false};
  int per_row{0};
  CLI::Option* per_row_option{nullptr};
};

int render(RenderArgs& a) {
  const char* usage = "(see rimp render --help)";
  const std::string& run_dir = a.run_dir;
  std::string out_dir = a.out_dir, scenario_path = a.scenario_path;
  viz::RenderOptions options;
  options.snapshot_times = a.at;
  options.panels = a.panels;
  const bool per_row_given = a.per_row_option->count() > 0;
  if (per_row_given) options.panels_per_row = a.per_row;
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

}  // namespace

void addRender(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand(
      "render",
      "pictures of a run (RUN/recording.mcap over RUN/scenario.yaml): map.png/.svg, det_sigma.png, "
      "mu_deviation.png; map_t<T>.png per --at time, or with --panels one map_panels.png/.svg");
  auto a = std::make_shared<RenderArgs>();
  sub->add_option("RUN", a->run_dir, "run folder (deploy/run.sh's --out)")->required()->option_text("RUN");
  sub->add_option("--at", a->at, "snapshot sim times in seconds, comma separated")
      ->delimiter(',')
      ->transform(app::number(0.0, 1e9))
      ->option_text("T1,T2,...");
  sub->add_flag("--panels", a->panels, "the --at snapshots as one figure (the paper's Fig. 4 strips)");
  a->per_row_option = sub->add_option("--per-row", a->per_row, "panels per row, with --panels")
                          ->transform(app::integer<int>(1, viz::kMaxPanels))
                          ->option_text("N");
  sub->add_option("--out", a->out_dir, "output folder (default: RUN)")->option_text("DIR");
  sub->add_option("--scenario", a->scenario_path, "scenario file (default: RUN/scenario.yaml)")->option_text("FILE");
  sub->callback([a, &exit_code] { exit_code = render(*a); });
}

}  // namespace rimp::cli
