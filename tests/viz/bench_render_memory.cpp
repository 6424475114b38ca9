// Peak memory of `rimp render` on a long CDR recording (target: under 100 MB for a 6000 s run,
// flat in the recording's size). Writes a synthetic recording of RIMP_BENCH_SECONDS (default
// 6000) sim seconds at 20 Hz with what a run records per step (RobotState, LaserScan of 101
// rays, ObjectMeasurements, ObstacleDetections, SimClock, VelocityCommand; a belief per object
// every 10 steps; a plan request and waypoints every 30 s), runs `rimp render` on it as a child
// and reads the child's peak RSS (wait4). Prints the figures against the target.
#include "rimp/dds/raw.hpp"
#include "rimp/mcap/mcap.hpp"
#include "rimp/msg/idl_text.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <spawn.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

extern char** environ;
namespace fs = std::filesystem;

namespace {

struct Writer {
  rimp::mcap::Writer w;
  std::map<std::string, std::uint16_t> channels;
  explicit Writer(const std::string& path) : w(path) {}
  template <class T>
  void put(const rimp::dds::Topic<T>& topic, T m, double t, std::uint64_t seq) {
    m.header().stamp(t);
    m.header().seq(seq);
    auto it = channels.find(topic.name);
    if (it == channels.end()) {
      const auto schema = w.addSchema(std::string("rimp::msg::") + rimp::dds::MessageTraits<T>::kName, "omgidl",
                                      rimp::msg::idlText(rimp::dds::MessageTraits<T>::kName));
      it = channels.emplace(topic.name, w.addChannel(schema, topic.name, "cdr")).first;
    }
    const auto raw = rimp::dds::encodeRaw(m);
    w.write(it->second, static_cast<std::uint32_t>(seq), static_cast<std::uint64_t>(std::llround(t * 1e9)), 0,
            raw.bytes.data(), raw.bytes.size());
  }
};

}  // namespace

int main() {
  namespace tp = rimp::dds::topics;
  const double seconds = std::getenv("RIMP_BENCH_SECONDS") ? std::atof(std::getenv("RIMP_BENCH_SECONDS")) : 6000.0;
  const fs::path run = fs::temp_directory_path() / ("rimp_bench_render_" + std::to_string(::getpid()));
  fs::remove_all(run);
  fs::create_directories(run);
  const std::string scenario = RIMP_SOURCE_DIR "/deploy/scenarios/rotation.yaml";
  fs::copy_file(scenario, run / "scenario.yaml");
  {
    Writer w((run / "recording.mcap").string());
    const auto steps = static_cast<std::uint64_t>(seconds / 0.05);
    rimp::msg::Polygon crate;
    crate.name("crate");
    for (int i = 0; i < 6; ++i) {
      rimp::msg::Point2 p;
      p.x(5.0 + std::cos(i));
      p.y(5.0 + std::sin(i));
      crate.vertices().push_back(p);
    }
    for (std::uint64_t k = 0; k < steps; ++k) {
      const double t = 0.05 * static_cast<double>(k);
      // A robot wandering over the room, so the path is as long as a real one.
      const double x = 5.0 + 4.0 * std::sin(0.01 * t), y = 5.0 + 4.0 * std::sin(0.013 * t);
      rimp::msg::RobotState s;
      s.step(k);
      s.pose().x(x);
      s.pose().y(y);
      s.pose().psi(0.02 * t);
      w.put(tp::kRobotState, s, t, k + 1);
      rimp::msg::LaserScan scan;
      scan.step(k);
      scan.pose(s.pose());
      scan.angle_increment(static_cast<float>(2 * M_PI / 101));
      scan.range_max(3.0f);
      scan.ranges(std::vector<float>(101, 3.0f));
      scan.ranges()[k % 101] = 1.0f + static_cast<float>(k % 7) * 0.2f;  // one return per scan
      w.put(tp::kScan, scan, t, k + 1);
      rimp::msg::ObjectMeasurements om;
      om.step(k);
      om.pose(s.pose());
      om.measurements().resize(2);
      w.put(tp::kObjects, om, t, k + 1);
      rimp::msg::ObstacleDetections od;
      od.step(k);
      od.polygons({crate});
      w.put(tp::kObstacles, od, t, k + 1);
      rimp::msg::SimClock c;
      c.step(k);
      c.time(t);
      c.dt(0.05);
      w.put(tp::kClock, c, t, k + 1);
      rimp::msg::VelocityCommand v;
      v.step(k);
      v.v(0.3);
      w.put(tp::kCmdVel, v, t, k + 1);
      if (k % 10 == 0) {
        for (int id = 1; id <= 3; ++id) {
          rimp::msg::ObjectBelief b;
          b.object_id(id);
          b.mean().x(2.0 * id);
          b.mean().y(3.0);
          b.covariance({0.01, 0.0, 0.0, 0.01});
          b.det_covariance(1e-4);
          w.put(tp::kBelief, b, t, k / 10 * 3 + id);
        }
      }
      if (k % 600 == 0) {
        rimp::msg::PlanRequest q;
        q.request_id(k / 600 + 1);
        q.object_id(1);
        q.reason(rimp::msg::PLAN_UNCERTAINTY);
        w.put(tp::kPlanRequest, q, t, k / 600 + 1);
        rimp::msg::WaypointBundle wb;
        wb.request_id(k / 600 + 1);
        wb.object_id(1);
        wb.outcome(rimp::msg::PLAN_FOUND);
        wb.waypoints().resize(12);
        w.put(tp::kWaypoints, wb, t + 0.01, k / 600 + 1);
      }
    }
    w.w.close();
  }
  const auto bytes = fs::file_size(run / "recording.mcap");

  const std::string exe = RIMP_CLI_EXE;
  std::vector<std::string> args{exe, "render", run.string(), "--out", (run / "pictures").string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "bench_render_memory: cannot run %s\n", exe.c_str());
    return 1;
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  const double peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in kB on Linux
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  std::printf("rimp render on a %.0f s CDR recording of %.1f MB: exit %d, peak RSS %.1f MB (target < 100 MB) %s\n",
              seconds, static_cast<double>(bytes) / 1e6, code, peak_mb, peak_mb < 100.0 && code == 0 ? "OK" : "MISSED");
  fs::remove_all(run);
  return code == 0 ? 0 : 1;
}
