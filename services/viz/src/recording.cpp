// RunRecord from a recording: each message, CDR (decoded with the generated types, then put
// in the JSON form of rimp::dds::toJson) or JSON, to the plain time series the renderer draws.
// The file is streamed: only what is drawn is kept, never the messages themselves.
#include "rimp/dds/json.hpp"
#include "rimp/dds/raw.hpp"
#include "rimp/mcap/mcap.hpp"
#include "rimp/viz/viz.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>

namespace rimp::viz {
namespace {

using nlohmann::json;

double num(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nan("");
  return it->get<double>();
}
Vec2 point(const json& j) { return {num(j, "x"), num(j, "y")}; }
double stamp(const json& j) { return num(j.at("header"), "stamp"); }
Eigen::Matrix2d matrix(const json& a) {
  Eigen::Matrix2d m;
  for (int i = 0; i < 4; ++i) m(i / 2, i % 2) = a.at(i).is_number() ? a.at(i).get<double>() : std::nan("");
  return m;
}

/// CDR of a topic of the contract -> its JSON form; nullopt when the bytes are not that type.
using CdrToJson = std::function<std::optional<json>(const std::string&)>;

const std::map<std::string, CdrToJson>& cdrDecoders() {
  static const std::map<std::string, CdrToJson> decoders = [] {
    std::map<std::string, CdrToJson> m;
    dds::forEachTopic([&m](const auto& t) {
      using T = typename std::decay_t<decltype(t)>::Message;
      m[t.name] = [](const std::string& data) -> std::optional<json> {
        T message;
        if (!dds::decodeRaw(reinterpret_cast<const unsigned char*>(data.data()), data.size(), message)) return std::nullopt;
        return dds::toJson(message);
      };
    });
    return m;
  }();
  return decoders;
}

}  // namespace

RunRecord readRecording(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    throw VizError(path + ": no such recording (record one with `rimp record --out FILE.mcap`, or run deploy/run.sh)");
  }
  RunRecord run;
  std::set<std::pair<long, long>> hit_cells;
  Activity activity = Activity::Idle;
  std::uint64_t current_action = 0;
  // One message of a topic of the contract, as JSON.
  auto handle = [&](const std::string& topic, const json& j) {
    const double t = j.contains("header") ? stamp(j) : 0.0;
    if (std::isfinite(t)) run.t_end = std::max(run.t_end, t);
    if (topic == "rt/rimp/robot/state") {
      PathPoint p;
      p.t = t;
      p.position = point(j.at("pose"));
      p.psi = num(j.at("pose"), "psi");
      p.activity = activity;
      p.held_object = j.value("held_object", 0);
      run.path.push_back(p);
    } else if (topic == "rt/rimp/task/action") {
      ActionSpan a;
      a.start = t;
      a.action_id = j.at("action_id").get<std::uint64_t>();
      const std::string kind = j.at("kind").get<std::string>();
      a.activity = kind == "ACTION_RELEASE_OBJECT" ? Activity::Release : Activity::Grasp;
      const int object = j.at("object_id").get<int>();
      a.object_id = object;
      a.label = a.activity == Activity::Grasp
                    ? "GraspObject(" + std::to_string(object) + ")"
                    : "ReleaseObject(" + std::to_string(object) + ", " + j.at("region").get<std::string>() + ")";
      // Transient-local actions arrive again on reconnect: one span per id.
      bool known = false;
      for (const auto& b : run.actions) known = known || b.action_id == a.action_id;
      if (!known) run.actions.push_back(a);
      activity = a.activity;
      current_action = a.action_id;
    } else if (topic == "rt/rimp/task/result") {
      const auto id = j.at("action_id").get<std::uint64_t>();
      for (auto& a : run.actions)
        if (a.action_id == id && a.end < 0) a.end = t;
      if (id == current_action) activity = Activity::Idle;
    } else if (topic == "rt/rimp/task/status") {
      run.final_phase = j.at("phase").get<std::string>();
      if (run.final_phase != "TASK_RUNNING" && run.final_phase != "TASK_STARTING") activity = Activity::Idle;
    } else if (topic == "rt/rimp/belief") {
      BeliefSample b;
      b.t = t;
      b.object_id = j.at("object_id").get<int>();
      b.mean = point(j.at("mean"));
      b.covariance = matrix(j.at("covariance"));
      b.det = num(j, "det_covariance");
      b.localized = j.value("localized", false);
      b.held = j.value("held", false);
      run.beliefs.push_back(b);
    } else if (topic == "rt/rimp/plan/waypoints") {
      Plan p;
      p.t = t;
      p.request_id = j.at("request_id").get<std::uint64_t>();
      p.object_id = j.at("object_id").get<int>();
      p.found = j.at("outcome").get<std::string>() == "PLAN_FOUND";
      for (const auto& w : j.at("waypoints")) {
        p.waypoints.push_back(point(w.at("position")));
        p.mu_offline.push_back(point(w.at("mu_offline")));
        p.det_sigma_offline.push_back(num(w, "det_sigma_offline"));
      }
      p.grasp_point = point(j.at("grasp_point"));
      bool known = false;
      for (const auto& q : run.plans) known = known || q.request_id == p.request_id;
      if (!known) run.plans.push_back(p);
    } else if (topic == "rt/rimp/plan/request") {
      PlanRequestEvent r;
      r.t = t;
      r.request_id = j.at("request_id").get<std::uint64_t>();
      r.object_id = j.at("object_id").get<int>();
      r.start = point(j.at("start"));
      r.reason = j.at("reason").get<std::string>();
      bool known = false;
      for (const auto& q : run.requests) known = known || q.request_id == r.request_id;
      if (!known) run.requests.push_back(r);
    } else if (topic == "rt/rimp/sensor/scan") {
      const Vec2 origin = point(j.at("pose"));
      const double psi = num(j.at("pose"), "psi");
      const double a0 = num(j, "angle_min");
      const double da = num(j, "angle_increment");
      const double range_max = num(j, "range_max");
      const auto& ranges = j.at("ranges");
      for (std::size_t i = 0; i < ranges.size(); ++i) {
        if (!ranges[i].is_number()) continue;
        const double r = ranges[i].get<double>();
        if (!(r < range_max - 1e-3)) continue;  // no return
        const double a = psi + a0 + static_cast<double>(i) * da;
        const Vec2 hit = origin + r * Vec2(std::cos(a), std::sin(a));
        const auto cell = std::make_pair(std::lround(hit.x() / 0.05), std::lround(hit.y() / 0.05));
        if (hit_cells.insert(cell).second) run.scan_hits.push_back({t, hit});
      }
    } else if (topic == "rt/rimp/sensor/obstacles") {
      for (const auto& poly : j.at("polygons")) {
        const std::string name = poly.value("name", "");
        if (name.empty()) continue;
        bool known = false;
        for (const auto& r : run.recognitions) known = known || r.name == name;
        if (!known) run.recognitions.push_back({t, name});
      }
    }
  };
  auto onMessage = [&](const mcap::Channel& channel, const mcap::Message& m) {
    const auto& topic = channel.topic;
    ++run.messages;
    json j;
    try {
      if (channel.message_encoding == "cdr") {
        const auto decoder = cdrDecoders().find(topic);
        if (decoder == cdrDecoders().end()) return;  // not a topic of the contract: not drawn
        auto decoded = decoder->second(m.data);
        if (!decoded) {
          throw VizError(path + ": a message on " + topic + " (sequence " + std::to_string(m.sequence) +
                         ") is not the CDR that topic carries");
        }
        j = std::move(*decoded);
      } else if (channel.message_encoding == "json") {
        j = json::parse(m.data);
      } else {
        throw VizError(path + ": channel " + topic + " has message encoding '" + channel.message_encoding +
                       "'; rimp render reads cdr and json");
      }
      if (topic == dds::topics::kSensorBundle.name) {
        // rimp-sim's step: each part as if it came on its own topic.
        handle(dds::topics::kClock.name, j.at("clock"));
        handle(dds::topics::kRobotState.name, j.at("state"));
        handle(dds::topics::kScan.name, j.at("scan"));
        handle(dds::topics::kObjects.name, j.at("objects"));
        handle(dds::topics::kObstacles.name, j.at("obstacles"));
      } else {
        handle(topic, j);
      }
    } catch (const json::exception& e) {
      throw VizError(path + ": a message on " + topic + " (sequence " + std::to_string(m.sequence) +
                     ") is not the " + (channel.message_encoding == "cdr" ? "message" : "JSON") +
                     " that topic carries: " + e.what());
    }
  };
  try {
    const auto info = mcap::readStream(path, onMessage, /*tolerate_truncation=*/true);
    run.truncated = info.truncated;
  } catch (const mcap::McapError& e) {
    throw VizError(e.what());
  }
  // A plan cannot be older than its request.
  for (auto& p : run.plans)
    for (const auto& r : run.requests)
      if (r.request_id == p.request_id && !(p.t >= r.t)) p.t = r.t;
  std::stable_sort(run.beliefs.begin(), run.beliefs.end(),
                   [](const BeliefSample& a, const BeliefSample& b) { return a.t < b.t; });
  std::stable_sort(run.path.begin(), run.path.end(),
                   [](const PathPoint& a, const PathPoint& b) { return a.t < b.t; });
  return run;
}

}  // namespace rimp::viz
