// rimp::viz: a synthetic recording (written with rimp::mcap as `rimp record` would) rendered
// over single_object.yaml gives pictures of the right size that show what was recorded.
#include "rimp/dds/json.hpp"
#include "rimp/dds/raw.hpp"
#include "rimp/mcap/mcap.hpp"
#include "rimp/msg/idl_text.hpp"
#include "rimp/viz/viz.hpp"

#include <cairo.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using nlohmann::json;
using rimp::viz::Vec2;

namespace {

const std::string kScenario = std::string(RIMP_SOURCE_DIR) + "/deploy/scenarios/single_object.yaml";

fs::path tempDir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("rimp_test_viz_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

json header(double t, std::uint64_t seq) { return {{"stamp", t}, {"seq", seq}}; }

struct Recording {
  rimp::mcap::Writer w;
  std::map<std::string, std::uint16_t> channels;
  std::uint32_t seq{0};
  // Small chunks, so a file cut short still holds complete chunks (as a long recording does).
  explicit Recording(const std::string& path) : w(path, options()) {}
  static rimp::mcap::WriterOptions options() {
    rimp::mcap::WriterOptions o;
    o.chunk_size = 4096;
    return o;
  }
  void put(const std::string& topic, double t, const json& j) {
    auto it = channels.find(topic);
    if (it == channels.end()) it = channels.emplace(topic, w.addChannel(0, topic, "json")).first;
    w.write(it->second, ++seq, static_cast<std::uint64_t>(t * 1e9), 0, j.dump());
  }
};

/// A grasp action; the robot drives from (1, 1) to (3, 1) in 10 s; one waypoint plan; one scan
/// ray ends on rock_west at t = 5 s; one replan for the mean deviation at t = 6 s.
void writeSynthetic(const std::string& path, bool with_path) {
  Recording r(path);
  r.put("rt/rimp/task/action", 0.0,
        {{"header", header(0.0, 1)}, {"action_id", 1}, {"kind", "ACTION_GRASP_OBJECT"}, {"object_id", 1},
         {"region", ""}, {"target", {{"x", 0.0}, {"y", 0.0}}}, {"automaton_state", 0}, {"next_state", 1}});
  r.put("rt/rimp/plan/request", 0.1,
        {{"header", header(0.1, 1)}, {"request_id", 1}, {"object_id", 1}, {"start", {{"x", 1.0}, {"y", 1.0}}},
         {"robot_radius", 0.25}, {"priors", json::array()}, {"world_map", json::object()}, {"reason", "PLAN_INITIAL"}});
  json waypoints = json::array();
  for (const Vec2& w : {Vec2(1.0, 1.0), Vec2(1.5, 3.0), Vec2(1.2, 5.5), Vec2(2.0, 6.8)}) {
    waypoints.push_back({{"position", {{"x", w.x()}, {"y", w.y()}}}, {"mu_offline", {{"x", 2.8}, {"y", 7.1}}},
                         {"sigma_offline", {0.1, 0.0, 0.0, 0.1}}, {"det_sigma_offline", 0.01}});
  }
  r.put("rt/rimp/plan/waypoints", 0.2,
        {{"header", header(0.2, 1)}, {"request_id", 1}, {"object_id", 1}, {"outcome", "PLAN_FOUND"}, {"reason", ""},
         {"waypoints", waypoints}, {"grasp_point", {{"x", 2.3}, {"y", 7.0}}}, {"statistics", json::object()}});
  for (int k = 0; k <= 200 && with_path; ++k) {
    const double t = k * 0.05;
    r.put("rt/rimp/robot/state", t,
          {{"header", header(t, k + 1)}, {"step", k}, {"pose", {{"x", 1.0 + 0.2 * t}, {"y", 1.0}, {"psi", 0.0}}},
           {"v", 0.2}, {"omega", 0.0}, {"gripper", "GRIPPER_OPEN"}, {"held_object", 0}, {"collisions", 0}});
  }
  r.put("rt/rimp/sensor/scan", 5.0,
        {{"header", header(5.0, 1)}, {"step", 100}, {"pose", {{"x", 2.0}, {"y", 2.0}, {"psi", M_PI / 2}}},
         {"angle_min", 0.0}, {"angle_increment", 0.1}, {"range_max", 3.0}, {"ranges", {1.55, 3.0}}});
  for (int k = 0; k < 10; ++k) {
    const double t = k;
    const double det = 0.24 * std::pow(0.4, k);
    r.put("rt/rimp/belief", t,
          {{"header", header(t, k + 1)}, {"object_id", 1}, {"mean", {{"x", 2.8 - 0.03 * k}, {"y", 7.1 + 0.04 * k}}},
           {"covariance", {std::sqrt(det), 0.0, 0.0, std::sqrt(det)}}, {"det_covariance", det},
           {"localized", det < 1e-3}, {"held", false}, {"placed", false}});
  }
  r.put("rt/rimp/plan/request", 6.0,
        {{"header", header(6.0, 2)}, {"request_id", 2}, {"object_id", 1}, {"start", {{"x", 2.2}, {"y", 1.0}}},
         {"robot_radius", 0.25}, {"priors", json::array()}, {"world_map", json::object()},
         {"reason", "PLAN_MEAN_DEVIATION"}});
  r.w.close();
}

struct Image {
  cairo_surface_t* s{nullptr};
  explicit Image(const std::string& path) : s(cairo_image_surface_create_from_png(path.c_str())) {}
  ~Image() { cairo_surface_destroy(s); }
  bool ok() const { return cairo_surface_status(s) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(s); }
  int height() const { return cairo_image_surface_get_height(s); }
  /// (r, g, b) in 0..255 at pixel (x, y); ARGB32 is native-endian 0xAARRGGBB.
  std::array<int, 3> rgb(double x, double y) const {
    cairo_surface_flush(s);
    const auto* data = cairo_image_surface_get_data(s);
    const int stride = cairo_image_surface_get_stride(s);
    const auto px = *reinterpret_cast<const std::uint32_t*>(data + static_cast<int>(y) * stride + 4 * static_cast<int>(x));
    return {static_cast<int>((px >> 16) & 0xFF), static_cast<int>((px >> 8) & 0xFF), static_cast<int>(px & 0xFF)};
  }
};

bool isWhite(const std::array<int, 3>& c) { return c[0] > 245 && c[1] > 245 && c[2] > 245; }

}  // namespace

TEST(Viz, ReadRecordingTurnsTopicsIntoTimeSeries) {
  const auto dir = tempDir("read");
  writeSynthetic((dir / "recording.mcap").string(), true);
  const auto run = rimp::viz::readRecording((dir / "recording.mcap").string());
  EXPECT_EQ(run.path.size(), 201U);
  EXPECT_EQ(run.path.back().activity, rimp::viz::Activity::Grasp);
  ASSERT_EQ(run.plans.size(), 1U);
  EXPECT_EQ(run.plans[0].waypoints.size(), 4U);
  ASSERT_EQ(run.requests.size(), 2U);
  EXPECT_FALSE(run.requests[0].isReplan());
  EXPECT_TRUE(run.requests[1].isReplan());
  // A Fix-mode sub-action's plan is a first plan, not a replan (as the executor counts).
  rimp::viz::PlanRequestEvent fix;
  fix.reason = "PLAN_FIX_MODE";
  EXPECT_FALSE(fix.isReplan());
  EXPECT_TRUE(fix.isFixMode());
  EXPECT_EQ(run.beliefs.size(), 10U);
  EXPECT_DOUBLE_EQ(run.t_end, 10.0);
  ASSERT_EQ(run.scan_hits.size(), 1U);  // the ray at range_max is no return
  EXPECT_NEAR(run.scan_hits[0].point.y(), 3.55, 1e-9);
  fs::remove_all(dir);
}

TEST(Viz, ObstacleCountsAsSensedOnlyFromTheFirstScanHitOnIt) {
  const auto dir = tempDir("sensed");
  writeSynthetic((dir / "recording.mcap").string(), true);
  const auto s = rimp::scenario::loadScenarioWithTruth(kScenario);
  const auto run = rimp::viz::readRecording((dir / "recording.mcap").string());
  const auto sensed = rimp::viz::firstSensed(s.truth, run);
  ASSERT_EQ(sensed.count("rock_west"), 1U);
  EXPECT_DOUBLE_EQ(sensed.at("rock_west"), 5.0);
  EXPECT_EQ(sensed.count("pillar"), 0U);
  EXPECT_EQ(sensed.count("crate"), 0U);
  fs::remove_all(dir);
}

TEST(Viz, RenderWritesPicturesOfTheRightSizeWithThePathDrawn) {
  const auto dir = tempDir("render");
  writeSynthetic((dir / "recording.mcap").string(), true);
  const auto s = rimp::scenario::loadScenarioWithTruth(kScenario);
  const auto run = rimp::viz::readRecording((dir / "recording.mcap").string());
  rimp::viz::RenderOptions options;
  options.snapshot_times = {1.0, 9.0};
  const auto files = rimp::viz::renderRun(s, run, dir.string(), options);
  EXPECT_EQ(files.size(), 6U);
  for (const char* name : {"map.png", "map.svg", "det_sigma.png", "mu_deviation.png", "map_t1.png", "map_t9.png"}) {
    EXPECT_TRUE(fs::exists(dir / name)) << name;
    EXPECT_GT(fs::file_size(dir / name), 1000U) << name;
  }
  const auto frame = rimp::viz::mapFrame(s.knowledge.workspace.boundary, options.width);
  Image map((dir / "map.png").string());
  ASSERT_TRUE(map.ok());
  // The 10 m x 10 m workspace: square pixels, so only the title band adds to the height.
  EXPECT_EQ(map.width(), 800);
  EXPECT_EQ(map.height() - static_cast<int>(frame.top), 800);
  EXPECT_EQ(map.height(), frame.height);
  // On the path (grasp: blue) halfway between start and end.
  const auto on_path = map.rgb(frame.px(2.0), frame.py(1.0));
  EXPECT_FALSE(isWhite(on_path));
  EXPECT_GT(on_path[2], on_path[0] + 60) << "path pixel is not the grasp colour";
  // Off the path, in free space, the background stays white.
  EXPECT_TRUE(isWhite(map.rgb(frame.px(5.0), frame.py(2.0))));
  Image det((dir / "det_sigma.png").string());
  ASSERT_TRUE(det.ok());
  EXPECT_EQ(det.width(), 800);
  EXPECT_EQ(det.height(), 400);
  // rock_west: grey before its first scan hit (t = 5 s), black after.
  const Vec2 rock(2.06, 4.0);
  Image before((dir / "map_t1.png").string());
  Image after((dir / "map_t9.png").string());
  const auto grey = before.rgb(frame.px(rock.x()), frame.py(rock.y()));
  const auto black = after.rgb(frame.px(rock.x()), frame.py(rock.y()));
  EXPECT_GT(grey[0], 120);
  EXPECT_LT(grey[0], 220);
  EXPECT_LT(black[0], 40);
  fs::remove_all(dir);
}

TEST(Viz, PanelsPutOneSnapshotPerTimeIntoOneFigure) {
  const auto dir = tempDir("panels");
  writeSynthetic((dir / "recording.mcap").string(), true);
  const auto s = rimp::scenario::loadScenarioWithTruth(kScenario);
  const auto run = rimp::viz::readRecording((dir / "recording.mcap").string());
  rimp::viz::RenderOptions options;
  options.snapshot_times = {1.0, 5.5, 9.0, 10.0};
  options.panels = true;
  const auto files = rimp::viz::renderRun(s, run, dir.string(), options);
  EXPECT_EQ(files.size(), 6U);
  for (const char* name : {"map.png", "map.svg", "det_sigma.png", "mu_deviation.png", "map_panels.png", "map_panels.svg"}) {
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  }
  // One figure instead of the per-time files.
  EXPECT_FALSE(fs::exists(dir / "map_t1.png"));
  const auto frame = rimp::viz::mapFrame(s.knowledge.workspace.boundary, options.width);
  const auto layout = rimp::viz::panelLayout(frame, 4, 3, 600);
  EXPECT_EQ(layout.columns, 3);
  EXPECT_EQ(layout.rows, 2);
  Image fig((dir / "map_panels.png").string());
  ASSERT_TRUE(fig.ok());
  // Three 600 px panels and four 12 px gaps across; two rows of label band + scaled map.
  EXPECT_EQ(fig.width(), 12 + 3 * (600 + 12));
  EXPECT_EQ(fig.height(), 12 + 2 * (26 + static_cast<int>(std::lround(frame.height * 0.75)) + 12));
  EXPECT_EQ(fig.width(), layout.width);
  EXPECT_EQ(fig.height(), layout.height);
  // A world point in panel i, through the panel's translate and scale.
  auto at = [&](std::size_t i, Vec2 w) {
    return fig.rgb(layout.x(i) + frame.px(w.x()) * layout.scale, layout.y(i) + frame.py(w.y()) * layout.scale);
  };
  // The panels differ as the run goes on: rock_west grey before its first scan hit (5 s), black
  // after (a point inside it that no panel's sensing-range circle crosses).
  const Vec2 rock(2.1, 4.3);
  EXPECT_GT(at(0, rock)[0], 120);
  EXPECT_LT(at(0, rock)[0], 220);
  EXPECT_LT(at(1, rock)[0], 40);
  EXPECT_LT(at(2, rock)[0], 40);
  // The grasp path (blue) reaches x = 2.5 m only after t = 7.5 s.
  const Vec2 on_path(2.5, 1.0);
  EXPECT_TRUE(isWhite(at(0, on_path))) << "the path is drawn before the robot got there";
  EXPECT_GT(at(2, on_path)[2], at(2, on_path)[0] + 60) << "no grasp-coloured path in the t = 9 s panel";
  EXPECT_GT(at(3, on_path)[2], at(3, on_path)[0] + 60);
  // Free space stays white in every panel, as in map.png.
  for (std::size_t i = 0; i < 4; ++i) EXPECT_TRUE(isWhite(at(i, Vec2(5.0, 2.0)))) << "panel " << i;
  // Each panel has its label (dark text pixels in its label band); the unused sixth cell is blank.
  for (std::size_t i = 0; i < 6; ++i) {
    int dark = 0;
    for (int x = 0; x < 120; ++x)
      for (int y = 4; y < 22; ++y) dark += fig.rgb(layout.x(i) + x, layout.labelY(i) + y)[0] < 100 ? 1 : 0;
    if (i < 4) EXPECT_GT(dark, 20) << "no label over panel " << i;
    else EXPECT_EQ(dark, 0) << "cell " << i << " should be empty";
  }
  EXPECT_TRUE(isWhite(fig.rgb(layout.x(5) + 300, layout.y(5) + 300)));
  EXPECT_EQ(rimp::viz::panelLabel(1, 5.5), "(b)  t = 5.5 s");
  // The SVG holds the same figure size.
  std::ifstream svg(dir / "map_panels.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("width=\"" + std::to_string(layout.width) + "\""), std::string::npos);
  if (!HasFailure()) fs::remove_all(dir);  // kept to be looked at otherwise
}

TEST(Viz, PanelsRefuseNoTimesTooManyTimesAndTimesOutsideTheRun) {
  const auto dir = tempDir("panels_bad");
  writeSynthetic((dir / "recording.mcap").string(), true);
  const auto s = rimp::scenario::loadScenarioWithTruth(kScenario);
  const auto run = rimp::viz::readRecording((dir / "recording.mcap").string());
  auto message = [&](const rimp::viz::RenderOptions& o) -> std::string {
    try {
      rimp::viz::renderRun(s, run, dir.string(), o);
    } catch (const rimp::viz::VizError& e) {
      return e.what();
    }
    return "(no error)";
  };
  rimp::viz::RenderOptions o;
  o.panels = true;
  EXPECT_NE(message(o).find("at least one snapshot time"), std::string::npos) << message(o);
  o.snapshot_times.assign(13, 1.0);
  EXPECT_NE(message(o).find("at most 12"), std::string::npos) << message(o);
  o.snapshot_times = {1.0, 10.5};
  EXPECT_NE(message(o).find("outside the run (t = 0..10 s)"), std::string::npos) << message(o);
  o.panels = false;  // per-time files: the same check
  EXPECT_NE(message(o).find("outside the run"), std::string::npos) << message(o);
  EXPECT_FALSE(fs::exists(dir / "map_t1.png")) << "nothing is drawn for a refused request";
  fs::remove_all(dir);
}

TEST(Viz, WithoutRobotStatesThePathPixelsStayBackground) {
  const auto dir = tempDir("nopath");
  writeSynthetic((dir / "recording.mcap").string(), false);
  const auto s = rimp::scenario::loadScenarioWithTruth(kScenario);
  const auto run = rimp::viz::readRecording((dir / "recording.mcap").string());
  rimp::viz::renderRun(s, run, dir.string());
  const auto frame = rimp::viz::mapFrame(s.knowledge.workspace.boundary, 800);
  Image map((dir / "map.png").string());
  ASSERT_TRUE(map.ok());
  EXPECT_TRUE(isWhite(map.rgb(frame.px(2.0), frame.py(1.0))));
  fs::remove_all(dir);
}

TEST(Viz, RecordingOfAKilledRecorderIsDrawnUpToItsLastCompleteMessage) {
  const auto dir = tempDir("killed");
  const auto path = (dir / "recording.mcap").string();
  writeSynthetic(path, true);
  // Keep only the first two thirds: no summary, no footer, a message cut in half.
  fs::resize_file(path, fs::file_size(path) * 2 / 3);
  const auto run = rimp::viz::readRecording(path);
  EXPECT_TRUE(run.truncated);
  EXPECT_GT(run.path.size(), 10U);
  EXPECT_LT(run.path.size(), 201U);
  const auto s = rimp::scenario::loadScenarioWithTruth(kScenario);
  EXPECT_NO_THROW(rimp::viz::renderRun(s, run, dir.string()));
  fs::remove_all(dir);
}

TEST(Viz, MissingRecordingIsAClearError) {
  try {
    rimp::viz::readRecording("/nonexistent/recording.mcap");
    FAIL();
  } catch (const rimp::viz::VizError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/recording.mcap"), std::string::npos);
  }
}

TEST(Viz, MessageThatIsNotTheTopicsJsonIsAClearError) {
  const auto dir = tempDir("badjson");
  {
    rimp::mcap::Writer w((dir / "recording.mcap").string());
    const auto ch = w.addChannel(0, "rt/rimp/belief", "json");
    w.write(ch, 7, 0, 0, "{\"header\": {\"stamp\": 1.0}}");
    w.close();
  }
  try {
    rimp::viz::readRecording((dir / "recording.mcap").string());
    FAIL();
  } catch (const rimp::viz::VizError& e) {
    EXPECT_NE(std::string(e.what()).find("rt/rimp/belief"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sequence 7"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

#ifdef RIMP_CLI
namespace {
struct CliRun {
  int exit_code{-1};
  std::string out, err;
};
/// `rimp render ARGS` with stdout and stderr captured.
CliRun render(const fs::path& dir, const std::string& args) {
  const std::string cmd = std::string(RIMP_CLI) + " render " + args + " >" + (dir / "out.txt").string() + " 2>" +
                          (dir / "err.txt").string();
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream out(dir / "out.txt"), err(dir / "err.txt");
  r.out.assign(std::istreambuf_iterator<char>(out), std::istreambuf_iterator<char>());
  r.err.assign(std::istreambuf_iterator<char>(err), std::istreambuf_iterator<char>());
  return r;
}
}  // namespace

TEST(Viz, RenderCommandDrawsPanelsAndRefusesBadPanelRequests) {
  const auto dir = tempDir("cli_panels");
  writeSynthetic((dir / "recording.mcap").string(), true);
  fs::copy_file(kScenario, dir / "scenario.yaml");
  const auto out = dir / "pictures";
  const std::string run = dir.string() + " --out " + out.string();

  auto r = render(dir, run + " --panels");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--panels needs the panels' times: --at"), std::string::npos) << r.err;
  r = render(dir, run + " --at 1,50 --panels");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--at 50 lies outside the run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("t = 0..10 s"), std::string::npos) << r.err;
  r = render(dir, run + " --at 1,5 --per-row 2");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--per-row only applies with --panels"), std::string::npos) << r.err;
  r = render(dir, run + " --at 1,5 --panels --per-row 0");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = render(dir, run + " --at 1,2,3,4,5,6,7,8,9,10,1,2,3 --panels");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("at most 12 panels"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "map_panels.png")) << "refused requests draw nothing";

  r = render(dir, run + " --at 1,9 --panels --per-row 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("map_panels.png"), std::string::npos) << r.out;
  Image fig((out / "map_panels.png").string());
  ASSERT_TRUE(fig.ok());
  const auto s = rimp::scenario::loadScenarioWithTruth(kScenario);
  const auto frame = rimp::viz::mapFrame(s.knowledge.workspace.boundary, 800);
  const auto layout = rimp::viz::panelLayout(frame, 2, 1, 600);
  EXPECT_EQ(layout.columns, 1);
  EXPECT_EQ(fig.width(), layout.width);
  EXPECT_EQ(fig.height(), layout.height);
  EXPECT_TRUE(fs::exists(out / "map_panels.svg"));
  EXPECT_FALSE(fs::exists(out / "map_t1.png"));

  // Without --panels the per-time files are still written.
  r = render(dir, run + " --at 1,9");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "map_t1.png"));
  EXPECT_TRUE(fs::exists(out / "map_t9.png"));
  fs::remove_all(dir);
}

TEST(Viz, RenderCommandExitsWith2OnAMissingRecording) {
  const auto dir = tempDir("cli");
  const std::string cmd = std::string(RIMP_CLI) + " render " + dir.string() + " 2>" + (dir / "err.txt").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(dir / "err.txt");
  const std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find("recording.mcap"), std::string::npos) << err;
  fs::remove_all(dir);
}
#endif

// ---------------------------------------------------------------------------------------------
// Both forms of `rimp record`: the same typed messages written as CDR (as on the wire, omgidl
// schemas) and as JSON read into the same RunRecord.
namespace {

struct TypedRecording {
  rimp::mcap::Writer w;
  bool cdr;
  std::map<std::string, std::uint16_t> channels;
  TypedRecording(const std::string& path, bool as_cdr) : w(path, Recording::options()), cdr(as_cdr) {}
  template <class T>
  void put(const rimp::dds::Topic<T>& topic, T m) {
    auto it = channels.find(topic.name);
    if (it == channels.end()) {
      const std::string type = std::string("rimp::msg::") + rimp::dds::MessageTraits<T>::kName;
      const auto schema = cdr ? w.addSchema(type, "omgidl", rimp::msg::idlText(rimp::dds::MessageTraits<T>::kName))
                              : w.addSchema(type, "jsonschema", "{}");
      it = channels.emplace(topic.name, w.addChannel(schema, topic.name, cdr ? "cdr" : "json")).first;
    }
    const auto log_time = static_cast<std::uint64_t>(std::llround(m.header().stamp() * 1e9));
    if (cdr) {
      const auto raw = rimp::dds::encodeRaw(m);
      w.write(it->second, static_cast<std::uint32_t>(m.header().seq()), log_time, 0, raw.bytes.data(), raw.bytes.size());
    } else {
      w.write(it->second, static_cast<std::uint32_t>(m.header().seq()), log_time, 0, rimp::dds::toJson(m).dump());
    }
  }
};

rimp::msg::Header typedHeader(double t, std::uint64_t seq) {
  rimp::msg::Header h;
  h.stamp(t);
  h.seq(seq);
  return h;
}

void writeTyped(const std::string& path, bool cdr) {
  namespace t = rimp::dds::topics;
  TypedRecording r(path, cdr);
  rimp::msg::SymbolicAction a;
  a.header(typedHeader(0.0, 1));
  a.action_id(1);
  a.kind(rimp::msg::ACTION_RELEASE_OBJECT);
  a.object_id(1);
  a.region("r1");
  r.put(t::kAction, a);
  rimp::msg::PlanRequest q;
  q.header(typedHeader(0.1, 1));
  q.request_id(1);
  q.object_id(1);
  q.start().x(1.0);
  q.reason(rimp::msg::PLAN_UNCERTAINTY);
  r.put(t::kPlanRequest, q);
  rimp::msg::WaypointBundle b;
  b.header(typedHeader(0.2, 1));
  b.request_id(1);
  b.object_id(1);
  b.outcome(rimp::msg::PLAN_FOUND);
  for (int k = 0; k < 3; ++k) {
    rimp::msg::Waypoint w;
    w.position().x(1.0 + k);
    w.position().y(2.0 - 0.5 * k);
    w.det_sigma_offline(0.1 / (k + 1));
    b.waypoints().push_back(w);
  }
  b.grasp_point().x(2.3);
  r.put(t::kWaypoints, b);
  for (int k = 0; k <= 100; ++k) {
    rimp::msg::RobotState s;
    s.header(typedHeader(0.05 * k, k + 1));
    s.step(k);
    s.pose().x(1.0 + 0.01 * k);
    s.pose().y(1.0);
    s.pose().psi(0.1);
    s.held_object(k > 50 ? 1 : 0);
    r.put(t::kRobotState, s);
    if (k % 10 == 0) {
      rimp::msg::ObjectBelief o;
      o.header(typedHeader(0.05 * k, k / 10 + 1));
      o.object_id(1);
      o.mean().x(2.8 - 0.01 * k);
      o.covariance({0.2 / (k + 1), 0.01, 0.01, 0.1 / (k + 1)});
      o.det_covariance(0.02 / ((k + 1.0) * (k + 1.0)));
      o.held(k > 50);
      r.put(t::kBelief, o);
    }
  }
  rimp::msg::LaserScan scan;
  scan.header(typedHeader(2.5, 1));
  scan.pose().x(2.0);
  scan.pose().y(2.0);
  scan.angle_increment(0.1f);
  scan.range_max(3.0f);
  scan.ranges({1.5f, 3.0f, 2.25f});
  r.put(t::kScan, scan);
  rimp::msg::TaskStatus st;
  st.header(typedHeader(5.0, 1));
  st.phase(rimp::msg::TASK_ACCOMPLISHED);
  r.put(t::kTaskStatus, st);
  r.w.close();
}

}  // namespace

TEST(Viz, CdrAndJsonRecordingsOfTheSameMessagesReadTheSame) {
  const auto dir = tempDir("forms");
  const auto cdr_path = (dir / "cdr.mcap").string();
  const auto json_path = (dir / "json.mcap").string();
  writeTyped(cdr_path, true);
  writeTyped(json_path, false);
  const auto c = rimp::viz::readRecording(cdr_path);
  const auto j = rimp::viz::readRecording(json_path);
  EXPECT_EQ(c.messages, j.messages);
  ASSERT_EQ(c.path.size(), 101U);
  ASSERT_EQ(j.path.size(), c.path.size());
  for (std::size_t i = 0; i < c.path.size(); ++i) {
    EXPECT_EQ(c.path[i].t, j.path[i].t);
    EXPECT_EQ(c.path[i].position, j.path[i].position);
    EXPECT_EQ(c.path[i].psi, j.path[i].psi);
    EXPECT_EQ(c.path[i].held_object, j.path[i].held_object);
    EXPECT_EQ(c.path[i].activity, rimp::viz::Activity::Release);
  }
  ASSERT_EQ(c.beliefs.size(), 11U);
  ASSERT_EQ(j.beliefs.size(), c.beliefs.size());
  for (std::size_t i = 0; i < c.beliefs.size(); ++i) {
    EXPECT_EQ(c.beliefs[i].mean, j.beliefs[i].mean);
    EXPECT_EQ(c.beliefs[i].covariance, j.beliefs[i].covariance);
    EXPECT_EQ(c.beliefs[i].det, j.beliefs[i].det);
    EXPECT_EQ(c.beliefs[i].held, j.beliefs[i].held);
  }
  ASSERT_EQ(c.plans.size(), 1U);
  EXPECT_EQ(c.plans[0].waypoints, j.plans[0].waypoints);
  EXPECT_EQ(c.plans[0].grasp_point, j.plans[0].grasp_point);
  ASSERT_EQ(c.requests.size(), 1U);
  EXPECT_EQ(c.requests[0].reason, "PLAN_UNCERTAINTY");
  EXPECT_EQ(j.requests[0].reason, "PLAN_UNCERTAINTY");
  ASSERT_EQ(c.actions.size(), 1U);
  EXPECT_EQ(c.actions[0].label, "ReleaseObject(1, r1)");
  EXPECT_EQ(c.actions[0].label, j.actions[0].label);
  ASSERT_EQ(c.scan_hits.size(), 2U);  // the ray at range_max is no return
  ASSERT_EQ(j.scan_hits.size(), 2U);
  EXPECT_EQ(c.scan_hits[1].point, j.scan_hits[1].point);
  EXPECT_EQ(c.final_phase, "TASK_ACCOMPLISHED");
  EXPECT_EQ(c.final_phase, j.final_phase);
  EXPECT_DOUBLE_EQ(c.t_end, 5.0);
  EXPECT_EQ(c.t_end, j.t_end);
  fs::remove_all(dir);
}

TEST(Viz, ACdrMessageThatIsNotItsTypeIsAnErrorNamingTheTopic) {
  const auto dir = tempDir("badcdr");
  const auto path = (dir / "recording.mcap").string();
  {
    rimp::mcap::Writer w(path);
    const auto schema = w.addSchema("rimp::msg::WaypointBundle", "omgidl", rimp::msg::idlText("WaypointBundle"));
    const auto ch = w.addChannel(schema, "rt/rimp/plan/waypoints", "cdr");
    // A header, then a sequence length far beyond the bytes that follow.
    const std::string bad("\x00\x01\x00\x00" "\x00\x00\x00\x00\x00\x00\xf0\x3f" "\x01\x00\x00\x00\x00\x00\x00\x00"
                          "\x01\x00\x00\x00\x00\x00\x00\x00" "\x01\x00\x00\x00" "\x00\x00\x00\x00" "\x00\x00\x00\x00"
                          "\xff\xff\xff\x7f", 40);
    w.write(ch, 1, 1'000'000'000, 0, bad);
    w.close();
  }
  try {
    rimp::viz::readRecording(path);
    FAIL() << "a malformed CDR message was accepted";
  } catch (const rimp::viz::VizError& e) {
    EXPECT_NE(std::string(e.what()).find("rt/rimp/plan/waypoints"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
