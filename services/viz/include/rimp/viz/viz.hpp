// Pictures of a recorded run, in the style of the paper's Figs. 4-6.
//
// readRecording() turns a recording (MCAP, JSON messages as `rimp record` writes them) into the
// time series below; renderRun() draws them over the scenario: workspace walls and known
// polygons black, unknown obstacles grey until the robot sensed them and black after, the
// objects' true positions as cyan disks, 2-sigma ellipses of the beliefs, informative waypoints
// (green) with the grasp point x*, the robot path coloured by the current action, regions
// labelled, replans marked; plus det Sigma_i(t) (log scale, with eps and the replans) and
// |mu_online - mu_offline|(t) with eps_mu. The renderer is a tool for people and may read the
// scenario's truth section; no service does.
#pragma once

#include "rimp/geometry/polygon.hpp"
#include "rimp/scenario/scenario.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimp::viz {

using geometry::Polygon;
using geometry::Vec2;

/// A recording or an output that cannot be used; the text says which file and why.
class VizError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What the robot was doing, for the path colour.
enum class Activity { Idle, Grasp, Release };

struct PathPoint {
  double t{0.0};
  Vec2 position{0.0, 0.0};
  double psi{0.0};
  Activity activity{Activity::Idle};
  int held_object{0};  ///< id of the object in the gripper, 0 when none
};

struct BeliefSample {
  double t{0.0};
  int object_id{0};
  Vec2 mean{0.0, 0.0};
  Eigen::Matrix2d covariance{Eigen::Matrix2d::Identity()};
  double det{0.0};
  bool localized{false};
  bool held{false};
};

/// One informative plan (WaypointBundle): w(k), mu_offline(k), det Sigma_offline(k), x*.
struct Plan {
  double t{0.0};  ///< its stamp, or its request's when later (a planner without sim time stamps 0)
  std::uint64_t request_id{0};
  int object_id{0};
  bool found{false};
  std::vector<Vec2> waypoints;
  std::vector<Vec2> mu_offline;
  std::vector<double> det_sigma_offline;
  Vec2 grasp_point{0.0, 0.0};
};

/// A PlanRequest; a replan when reason != "PLAN_INITIAL".
struct PlanRequestEvent {
  double t{0.0};
  std::uint64_t request_id{0};
  int object_id{0};
  Vec2 start{0.0, 0.0};
  std::string reason;
  /// A replan (paper §V-B, or a stall); the plans of Fix mode's sub-actions are first plans.
  bool isReplan() const { return reason != "PLAN_INITIAL" && reason != "PLAN_FIX_MODE"; }
  bool isFixMode() const { return reason == "PLAN_FIX_MODE"; }
};

struct ActionSpan {
  double start{0.0};
  double end{-1.0};  ///< -1 while no result was recorded
  std::uint64_t action_id{0};
  Activity activity{Activity::Idle};
  int object_id{0};
  std::string label;  ///< e.g. "GraspObject(1)"
};

/// The first time a scan ray ended in a 5 cm cell (bounded memory for long runs).
struct ScanHit {
  double t{0.0};
  Vec2 point{0.0, 0.0};
};

/// A recognized polygon reported on rt/rimp/sensor/obstacles.
struct Recognition {
  double t{0.0};
  std::string name;
};

struct RunRecord {
  std::vector<PathPoint> path;
  std::vector<BeliefSample> beliefs;  ///< time order
  std::vector<Plan> plans;
  std::vector<PlanRequestEvent> requests;
  std::vector<ActionSpan> actions;
  std::vector<ScanHit> scan_hits;
  std::vector<Recognition> recognitions;
  std::string final_phase;  ///< last TaskStatus phase, "" when none
  double t_end{0.0};        ///< last sim time in the recording
  std::size_t messages{0};
  bool truncated{false};    ///< the recorder did not finalize the file
};

/// Reads RUN/recording.mcap as `rimp record` writes it. Throws VizError (missing file, not
/// MCAP, a message that is not the JSON its topic should carry). A recording whose recorder was
/// killed is read up to its last complete record, with truncated set.
RunRecord readRecording(const std::string& path);

/// Pixel frame of the map: world (x right, y up) to image (x right, y down).
struct MapFrame {
  int width{0};
  int height{0};
  double scale{1.0};  ///< pixels per metre
  double x0{0.0}, y0{0.0};  ///< world coordinates of the workspace's lower-left corner
  double margin{0.0};
  double top{0.0};  ///< title band height [px]
  double px(double x) const { return margin + (x - x0) * scale; }
  double py(double y) const { return height - margin - (y - y0) * scale; }
};
/// The frame for a workspace boundary at a given image width: square pixels, a margin all
/// round and a title band on top.
MapFrame mapFrame(const Polygon& boundary, int width);

/// When each obstacle was first sensed (name -> sim time): unknown obstacles and recognizable
/// polygons once a scan ray ended on them (within `tolerance`), recognizable ones also when
/// rt/rimp/sensor/obstacles named them. Obstacles never sensed are absent.
std::map<std::string, double> firstSensed(const scenario::Truth& truth, const RunRecord& run,
                                          double tolerance = 0.06);

struct RenderOptions {
  int width{800};                    ///< map width [px]
  std::vector<double> snapshot_times;  ///< extra map_t<t>.png pictures, or the panels' times
  /// Instead of one map_t<t>.png per snapshot time: one figure, map_panels.png and
  /// map_panels.svg, with a panel per time in a grid (the paper's Fig. 4 snapshot strips).
  bool panels{false};
  int panels_per_row{3};   ///< columns of the grid (1..kMaxPanels)
  int panel_width{600};    ///< each panel's width [px]: the map is scaled to it
};

/// At most this many panels in one figure (it stays within Cairo's image size limits and
/// readable).
inline constexpr int kMaxPanels = 12;

/// Where the panels of a figure go: panel i (0-based, row by row) has its label band at
/// (x(i), labelY(i)) and its map, `scale` times the MapFrame, at (x(i), y(i)).
struct PanelLayout {
  int columns{1}, rows{1};
  double scale{1.0};      ///< panel pixels per map-frame pixel
  int panel_width{0}, panel_height{0};  ///< the scaled map [px]
  int label_band{26};     ///< height of the "(a)  t = ... s" label above each map [px]
  int gap{12};            ///< white space around and between panels [px]
  int width{0}, height{0};  ///< the whole figure [px]
  double x(std::size_t i) const { return gap + static_cast<double>(i % columns) * (panel_width + gap); }
  double labelY(std::size_t i) const { return gap + static_cast<double>(i / columns) * (label_band + panel_height + gap); }
  double y(std::size_t i) const { return labelY(i) + label_band; }
};
/// The layout of `panels` panels of the map frame `f`. Throws VizError for no panels, more than
/// kMaxPanels, a bad number per row or a panel width under 100 px.
PanelLayout panelLayout(const MapFrame& f, std::size_t panels, int per_row, int panel_width);

/// Writes map.png, map.svg, det_sigma.png, mu_deviation.png and, for the snapshot times, one
/// map_t<t>.png each or (options.panels) map_panels.png and map_panels.svg, into out_dir (which
/// must exist). Returns the files written. Throws VizError, also for a snapshot time outside
/// the run (0..run.t_end) and for panels without snapshot times.
std::vector<std::string> renderRun(const scenario::ScenarioWithTruth& scenario, const RunRecord& run,
                                   const std::string& out_dir, const RenderOptions& options = {});

/// The label of panel i: "(a)  t = 12.5 s", "(b)  ...".
std::string panelLabel(std::size_t i, double t);

/// The file name of a snapshot panel: map_t<t>.png with t in seconds, e.g. map_t12.5.png.
std::string snapshotName(double t);

}  // namespace rimp::viz
