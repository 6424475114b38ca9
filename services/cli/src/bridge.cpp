// rimp bridge [--port 8765] [--address 127.0.0.1] [--scenario FILE]: a live view of a running
// deployment in Foxglove, over the Foxglove WebSocket protocol (subprotocol
// "foxglove.websocket.v1", https://github.com/foxglove/ws-protocol), served with websocketpp.
//
// It advertises every topic of the contract (encoding "cdr", schemaEncoding "omgidl", the same
// IDL text as recordings) and forwards each sample's serialized CDR, exactly as it arrived, to
// the clients subscribed to it; plus "rimp/scene" (encoding "json", schema foxglove.SceneUpdate)
// drawing the workspace, known and sensed obstacles, the regions, each object's 2-sigma ellipse,
// the robot with its path, the current waypoints and x*. Only with --scenario are the regions
// and known obstacles taken from the file, and its truth section drawn, as an entity labelled
// "simulation truth" (the robot never sees it).
//
// Message timestamps are sim time (the header stamp), as in recordings.
//
// Threads: the DDS node spins on the main thread (raw samples, the scene timer); websocketpp
// runs on one thread of its own, which owns every connection and subscription. The DDS side
// hands it work with asio post(), so no lock guards client state.
#include "bridge.hpp"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <thread>
#include <type_traits>
#include <vector>

#include <unistd.h>

#include "commands.hpp"
#include "rimp/dds/json.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/msg/idl_text.hpp"
#include "rimp/scenario/scenario.hpp"
#include "scene_schema.hpp"

namespace rimp::cli {
namespace {

using nlohmann::json;
using Server = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr const char* kSceneTopic = "rimp/scene";
// A client further behind than this loses messages (counted, told once) rather than letting
// the bridge's memory grow without bound.
constexpr std::size_t kMaxBuffered = 16u << 20;

std::uint64_t simNanoseconds(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0.0) return 0;
  return static_cast<std::uint64_t>(std::llround(seconds * 1e9));
}

struct ChannelInfo {
  std::uint32_t id{0};
  std::string topic, encoding, schema_name, schema, schema_encoding;
};

// ------------------------------------------------------------------------------------------
// The scene (foxglove.SceneUpdate as JSON)

json vec3(double x, double y, double z = 0.0) { return {{"x", x}, {"y", y}, {"z", z}}; }
json color(double r, double g, double b, double a = 1.0) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }
json pose(double x = 0.0, double y = 0.0, double yaw = 0.0) {
  return {{"position", vec3(x, y)},
          {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(yaw / 2)}, {"w", std::cos(yaw / 2)}}}};
}
json stamp(std::uint64_t ns) { return {{"sec", ns / 1'000'000'000u}, {"nsec", ns % 1'000'000'000u}}; }

enum LineType { kLineStrip = 0, kLineLoop = 1 };

json line(const std::vector<Eigen::Vector2d>& points, LineType type, const json& c, double thickness) {
  json pts = json::array();
  for (const auto& p : points) pts.push_back(vec3(p.x(), p.y()));
  return {{"type", type},       {"pose", pose()},         {"thickness", thickness}, {"scale_invariant", false},
          {"points", pts},      {"color", c},             {"colors", json::array()}, {"indices", json::array()}};
}
json text(double x, double y, const std::string& s, const json& c, double size = 14.0) {
  return {{"pose", pose(x, y)}, {"billboard", true}, {"font_size", size}, {"scale_invariant", true}, {"color", c}, {"text", s}};
}
json sphere(double x, double y, double d, const json& c) {
  return {{"pose", pose(x, y)}, {"size", vec3(d, d, d)}, {"color", c}};
}
std::vector<Eigen::Vector2d> circle(const Eigen::Vector2d& c, double r, int n = 36) {
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    out.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return out;
}
/// The 2-sigma ellipse of a 2x2 covariance (row-major), empty when it is not positive definite.
std::vector<Eigen::Vector2d> ellipse2Sigma(const Eigen::Vector2d& mean, const std::array<double, 4>& cov) {
  Eigen::Matrix2d s;
  s << cov[0], cov[1], cov[2], cov[3];
  s = 0.5 * (s + s.transpose());
  if (!s.allFinite()) return {};
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(s);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0)) return {};
  const Eigen::Matrix2d axes = eig.eigenvectors() * (2.0 * eig.eigenvalues().cwiseSqrt()).asDiagonal();
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < 48; ++i) {
    const double a = 2.0 * M_PI * i / 48;
    out.push_back(mean + axes * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}
std::vector<Eigen::Vector2d> points(const std::vector<msg::Point2>& v) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : v) out.emplace_back(p.x(), p.y());
  return out;
}

/// What the scene shows, fed by the DDS samples (spin thread only).
struct SceneState {
  std::optional<scenario::ScenarioWithTruth> scenario;
  std::optional<msg::MapSnapshot> map;
  std::vector<msg::Polygon> recognized;
  std::map<int, msg::ObjectBelief> beliefs;
  std::optional<msg::RobotState> robot;
  double robot_radius{0.25};
  std::vector<Eigen::Vector2d> path;
  std::optional<msg::WaypointBundle> plan;
  std::string action;
  std::string phase;
  double t{0.0};
  bool changed{true};

  void addPathPoint(const Eigen::Vector2d& p) {
    // Every 2 cm, and thinned by half past 20000 points, so a long run stays cheap to draw.
    if (!path.empty() && (path.back() - p).norm() < 0.02) return;
    path.push_back(p);
    if (path.size() > 20000) {
      std::vector<Eigen::Vector2d> half;
      for (std::size_t i = 0; i < path.size(); i += 2) half.push_back(path[i]);
      half.push_back(path.back());
      path.swap(half);
    }
  }
};

json entity(const std::string& id, std::uint64_t ns) {
  return {{"timestamp", stamp(ns)}, {"frame_id", "world"}, {"id", id}, {"lifetime", stamp(0)},
          {"frame_locked", false},   {"metadata", json::array()}, {"arrows", json::array()},
          {"cubes", json::array()},  {"spheres", json::array()},  {"cylinders", json::array()},
          {"lines", json::array()},  {"triangles", json::array()}, {"texts", json::array()},
          {"models", json::array()}};
}

std::string sceneJson(const SceneState& s) {
  const std::uint64_t ns = simNanoseconds(s.t);
  json entities = json::array();
  const json grey = color(0.35, 0.35, 0.35), dark = color(0.1, 0.1, 0.1), orange = color(1.0, 0.55, 0.0);

  // Workspace and known obstacles: the scenario's when given, else the map's.
  json ws = entity("workspace", ns);
  if (s.scenario) {
    const auto& w = s.scenario->knowledge.workspace;
    ws["lines"].push_back(line(w.outline.empty() ? w.boundary : w.outline, kLineLoop, grey, 0.03));
    for (const auto& k : w.known)
      if (!k.notch) ws["lines"].push_back(line(k.vertices, kLineLoop, dark, 0.03));
  } else if (s.map) {
    ws["lines"].push_back(line(points(s.map->boundary().vertices()), kLineLoop, grey, 0.03));
  }
  entities.push_back(ws);

  // Sensed: the map's polygons and disks (known walls plus what the robot recognized or
  // approximated), and the simulator's recognized polygons.
  json sensed = entity("sensed_obstacles", ns);
  if (s.map) {
    for (const auto& p : s.map->polygons()) sensed["lines"].push_back(line(points(p.vertices()), kLineLoop, orange, 0.025));
    for (const auto& d : s.map->disks()) {
      sensed["lines"].push_back(line(circle({d.center().x(), d.center().y()}, d.radius()), kLineLoop, orange, 0.025));
    }
  }
  for (const auto& p : s.recognized) {
    sensed["lines"].push_back(line(points(p.vertices()), kLineLoop, orange, 0.025));
    if (!p.name().empty() && !p.vertices().empty()) {
      sensed["texts"].push_back(text(p.vertices()[0].x(), p.vertices()[0].y(), p.name(), orange, 11.0));
    }
  }
  entities.push_back(sensed);

  if (s.scenario) {
    json regions = entity("regions", ns);
    const json blue = color(0.2, 0.4, 1.0);
    for (const auto& r : s.scenario->knowledge.regions) {
      regions["lines"].push_back(line(r.polygon, kLineLoop, blue, 0.03));
      const auto c = r.centroid();
      regions["texts"].push_back(text(c.x(), c.y(), r.name, blue));
    }
    entities.push_back(regions);

    // Simulation truth: only the scenario file's truth section has it; the robot never does.
    json truth = entity("simulation_truth", ns);
    truth["metadata"].push_back({{"key", "source"}, {"value", "simulation truth (scenario truth section), not known to the robot"}});
    const json cyan = color(0.0, 0.8, 0.8, 0.8), pink = color(0.9, 0.4, 0.4, 0.6);
    for (const auto& [id, p] : s.scenario->truth.object_positions) {
      // The file gives the start; an object the robot has picked up or put down is elsewhere.
      const auto b = s.beliefs.find(id);
      if (b != s.beliefs.end() && (b->second.held() || b->second.placed())) continue;
      const auto* prior = s.scenario->knowledge.object(id);
      const double rho = prior != nullptr ? prior->radius : 0.1;
      truth["lines"].push_back(line(circle(p, rho), kLineLoop, cyan, 0.02));
      truth["texts"].push_back(text(p.x(), p.y() - rho - 0.15, "M" + std::to_string(id) + " (truth)", cyan, 11.0));
    }
    for (const auto& o : s.scenario->truth.unknown_obstacles) {
      truth["lines"].push_back(line(o.is_disk ? circle(o.disk.center, o.disk.radius) : o.polygon, kLineLoop, pink, 0.015));
    }
    for (const auto& o : s.scenario->truth.recognizable) truth["lines"].push_back(line(o.vertices, kLineLoop, pink, 0.015));
    const auto& bnd = s.scenario->knowledge.workspace.boundary;
    if (!bnd.empty()) truth["texts"].push_back(text(bnd[0].x(), bnd[0].y() - 0.3, "simulation truth: cyan/pink", cyan, 11.0));
    entities.push_back(truth);
  }

  json beliefs = entity("beliefs", ns);
  const json magenta = color(0.8, 0.1, 0.8);
  for (const auto& [id, b] : s.beliefs) {
    const Eigen::Vector2d mean(b.mean().x(), b.mean().y());
    const auto e = ellipse2Sigma(mean, b.covariance());
    if (!e.empty()) beliefs["lines"].push_back(line(e, kLineLoop, magenta, 0.02));
    beliefs["spheres"].push_back(sphere(mean.x(), mean.y(), 0.08, magenta));
    beliefs["texts"].push_back(text(mean.x(), mean.y() + 0.2,
                                    "M" + std::to_string(id) + (b.localized() ? " localized" : "") + (b.held() ? " held" : ""),
                                    magenta, 12.0));
  }
  entities.push_back(beliefs);

  json robot = entity("robot", ns);
  const json green = color(0.1, 0.6, 0.2);
  if (s.path.size() >= 2) robot["lines"].push_back(line(s.path, kLineStrip, green, 0.02));
  if (s.robot) {
    const auto& p = s.robot->pose();
    robot["lines"].push_back(line(circle({p.x(), p.y()}, s.robot_radius), kLineLoop, dark, 0.03));
    robot["arrows"].push_back({{"pose", pose(p.x(), p.y(), p.psi())}, {"shaft_length", s.robot_radius},
                               {"shaft_diameter", 0.03}, {"head_length", 0.1}, {"head_diameter", 0.08}, {"color", dark}});
  }
  entities.push_back(robot);

  json plan = entity("plan", ns);
  if (s.plan && s.plan->outcome() == msg::PLAN_FOUND) {
    const json wp = color(0.0, 0.7, 0.0), red = color(0.9, 0.0, 0.0);
    std::vector<Eigen::Vector2d> w;
    for (const auto& k : s.plan->waypoints()) w.emplace_back(k.position().x(), k.position().y());
    if (w.size() >= 2) plan["lines"].push_back(line(w, kLineStrip, wp, 0.015));
    for (const auto& p : w) plan["spheres"].push_back(sphere(p.x(), p.y(), 0.1, wp));
    const auto& g = s.plan->grasp_point();
    plan["spheres"].push_back(sphere(g.x(), g.y(), 0.14, red));
    plan["texts"].push_back(text(g.x(), g.y() + 0.2, "x*", red));
  }
  entities.push_back(plan);

  json status = entity("status", ns);
  std::string line_text = "t = " + std::to_string(static_cast<long>(std::floor(s.t))) + " s";
  if (!s.action.empty()) line_text += "  " + s.action;
  if (!s.phase.empty()) line_text += "  " + s.phase;
  double tx = 0.0, ty = 0.0;
  if (s.scenario && !s.scenario->knowledge.workspace.boundary.empty()) {
    for (const auto& v : s.scenario->knowledge.workspace.boundary) {
      tx = std::min(tx, v.x());
      ty = std::max(ty, v.y());
    }
    ty += 0.4;
  }
  status["texts"].push_back(text(tx, ty, line_text, dark, 14.0));
  entities.push_back(status);

  return json{{"deletions", json::array()}, {"entities", entities}}.dump();
}

template <class T>
void updateScene(SceneState& s, const T& m) {
  if constexpr (std::is_same_v<T, msg::RobotState>) {
    s.robot = m;
    s.addPathPoint({m.pose().x(), m.pose().y()});
  } else if constexpr (std::is_same_v<T, msg::MapUpdate>) {
    s.map = m.world_map();
  } else if constexpr (std::is_same_v<T, msg::ObstacleDetections>) {
    if (m.polygons().size() == s.recognized.size()) return;  // the same set (it only grows)
    s.recognized = m.polygons();
  } else if constexpr (std::is_same_v<T, msg::ObjectBelief>) {
    s.beliefs[m.object_id()] = m;
  } else if constexpr (std::is_same_v<T, msg::WaypointBundle>) {
    s.plan = m;
  } else if constexpr (std::is_same_v<T, msg::PlanRequest>) {
    if (!s.scenario && m.robot_radius() > 0) s.robot_radius = m.robot_radius();
  } else if constexpr (std::is_same_v<T, msg::SymbolicAction>) {
    s.action = m.kind() == msg::ACTION_GRASP_OBJECT
                   ? "GraspObject(" + std::to_string(m.object_id()) + ")"
                   : "ReleaseObject(" + std::to_string(m.object_id()) + ", " + m.region() + ")";
  } else if constexpr (std::is_same_v<T, msg::TaskStatus>) {
    s.phase = dds::toString(m.phase());
  } else {
    return;
  }
  s.changed = true;
}

// ------------------------------------------------------------------------------------------
// The WebSocket side (asio thread only)

class Hub {
 public:
  Hub(Server& server, std::vector<ChannelInfo> channels, std::vector<std::atomic<int>>& subscribers)
      : server_(server), channels_(std::move(channels)), subscribers_(subscribers) {}

  bool validate(Hdl hdl) {
    auto con = server_.get_con_from_hdl(hdl);
    for (const auto& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    }
    con->set_status(websocketpp::http::status_code::bad_request);
    con->set_body(std::string("rimp bridge speaks the Foxglove WebSocket protocol: request subprotocol ") + kSubprotocol + "\n");
    return false;
  }

  void open(Hdl hdl) {
    clients_[hdl];
    sendText(hdl, json{{"op", "serverInfo"},
                       {"name", "rimp bridge"},
                       {"capabilities", json::array()},
                       {"supportedEncodings", json::array()},
                       {"metadata", {{"dds_domain", std::to_string(domain_)}}},
                       {"sessionId", session_}}
                      .dump());
    json list = json::array();
    for (const auto& c : channels_) {
      list.push_back({{"id", c.id}, {"topic", c.topic}, {"encoding", c.encoding}, {"schemaName", c.schema_name},
                      {"schema", c.schema}, {"schemaEncoding", c.schema_encoding}});
    }
    sendText(hdl, json{{"op", "advertise"}, {"channels", list}}.dump());
  }

  void close(Hdl hdl) {
    const auto it = clients_.find(hdl);
    if (it == clients_.end()) return;
    for (const auto& [sub, channel] : it->second.subscriptions) --subscribers_[channel];
    clients_.erase(it);
  }

  void message(Hdl hdl, const std::string& payload, bool is_text) {
    auto& client = clients_[hdl];
    if (!is_text) return status(hdl, 1, "binary client messages are not supported by rimp bridge");
    json j;
    try {
      j = json::parse(payload);
    } catch (const json::exception& e) {
      return status(hdl, 2, std::string("not JSON: ") + e.what());
    }
    const std::string op = j.is_object() ? j.value("op", "") : "";
    try {
      if (op == "subscribe") {
        for (const auto& s : j.at("subscriptions")) {
          const auto id = s.at("id").get<std::uint32_t>();
          const auto channel = s.at("channelId").get<std::uint32_t>();
          if (channel == 0 || channel > channels_.size()) {
            status(hdl, 1, "no channel " + std::to_string(channel));
            continue;
          }
          if (client.subscriptions.count(id) != 0) {
            status(hdl, 1, "subscription id " + std::to_string(id) + " is already in use");
            continue;
          }
          client.subscriptions[id] = channel;
          ++subscribers_[channel];
          // The scene changes rarely: a new subscriber gets the current one at once.
          if (channels_[channel - 1].topic == kSceneTopic && last_scene_) sendMessage(hdl, client, id, *last_scene_, last_scene_time_);
        }
      } else if (op == "unsubscribe") {
        for (const auto& s : j.at("subscriptionIds")) {
          const auto it = client.subscriptions.find(s.get<std::uint32_t>());
          if (it == client.subscriptions.end()) continue;
          --subscribers_[it->second];
          client.subscriptions.erase(it);
        }
      } else {
        status(hdl, 1, "operation '" + op + "' is not supported by rimp bridge (only subscribe and unsubscribe)");
      }
    } catch (const json::exception& e) {
      status(hdl, 2, "malformed " + op + ": " + e.what());
    }
  }

  void forward(std::uint32_t channel, const std::shared_ptr<const std::string>& payload, std::uint64_t ns) {
    if (channels_[channel - 1].topic == kSceneTopic) {
      last_scene_ = payload;
      last_scene_time_ = ns;
    }
    for (auto& [hdl, client] : clients_) {
      for (const auto& [sub, ch] : client.subscriptions)
        if (ch == channel) sendMessage(hdl, client, sub, *payload, ns);
    }
  }

  void closeAll() {
    for (auto& [hdl, client] : clients_) {
      websocketpp::lib::error_code ec;
      server_.close(hdl, websocketpp::close::status::going_away, "rimp bridge stopping", ec);
    }
  }

  void setIdentity(int domain, std::string session) {
    domain_ = domain;
    session_ = std::move(session);
  }

 private:
  struct Client {
    std::map<std::uint32_t, std::uint32_t> subscriptions;  // subscription id -> channel id
    std::uint64_t dropped{0};
  };

  void sendText(Hdl hdl, const std::string& text) {
    websocketpp::lib::error_code ec;
    server_.send(hdl, text, websocketpp::frame::opcode::text, ec);
  }
  void status(Hdl hdl, int level, const std::string& text) {
    sendText(hdl, json{{"op", "status"}, {"level", level}, {"message", text}}.dump());
  }
  // Message Data: opcode 0x01, subscription id (u32 LE), timestamp (u64 LE, ns), payload.
  void sendMessage(Hdl hdl, Client& client, std::uint32_t sub, const std::string& payload, std::uint64_t ns) {
    websocketpp::lib::error_code ec;
    auto con = server_.get_con_from_hdl(hdl, ec);
    if (ec) return;
    if (con->get_buffered_amount() > kMaxBuffered) {
      if (client.dropped++ == 0) status(hdl, 1, "client too slow: rimp bridge is dropping messages for it");
      return;
    }
    std::string frame;
    frame.reserve(13 + payload.size());
    frame.push_back(0x01);
    for (int i = 0; i < 4; ++i) frame.push_back(static_cast<char>((sub >> (8 * i)) & 0xFF));
    for (int i = 0; i < 8; ++i) frame.push_back(static_cast<char>((ns >> (8 * i)) & 0xFF));
    frame += payload;
    server_.send(hdl, frame, websocketpp::frame::opcode::binary, ec);
  }

  Server& server_;
  std::vector<ChannelInfo> channels_;
  std::vector<std::atomic<int>>& subscribers_;  // per channel id, read by the DDS thread
  std::map<Hdl, Client, std::owner_less<Hdl>> clients_;
  std::shared_ptr<const std::string> last_scene_;
  std::uint64_t last_scene_time_{0};
  int domain_{0};
  std::string session_;
};

}  // namespace

int runBridge(const BridgeOptions& options) {
  if (options.port < 0 || options.port > 65535) {
    std::cerr << "rimp bridge: --port must be 0..65535 (0: any free port), not " << options.port << "\n";
    return 2;
  }
  websocketpp::lib::asio::error_code aec;
  const auto address = websocketpp::lib::asio::ip::make_address(options.address, aec);
  if (aec) {
    std::cerr << "rimp bridge: --address '" << options.address << "' is not an IP address (" << aec.message() << ")\n";
    return 2;
  }
  SceneState scene;
  if (!options.scenario.empty()) {
    try {
      scene.scenario = scenario::loadScenarioWithTruth(options.scenario);
      scene.robot_radius = scene.scenario->knowledge.robot.radius;
    } catch (const scenario::ScenarioError& e) {
      std::cerr << "rimp bridge: " << e.what() << "\n";
      return 2;
    }
  }

  // Channel ids 1..N: the topics of the contract in table order, then the scene.
  std::vector<ChannelInfo> channels;
  dds::forEachTopic([&](const auto& t) {
    using T = typename std::decay_t<decltype(t)>::Message;
    const char* idl = msg::idlText(dds::MessageTraits<T>::kName);
    channels.push_back({static_cast<std::uint32_t>(channels.size() + 1), t.name, "cdr",
                        std::string("rimp::msg::") + dds::MessageTraits<T>::kName, idl != nullptr ? idl : "",
                        "omgidl"});
  });
  channels.push_back({static_cast<std::uint32_t>(channels.size() + 1), kSceneTopic, "json", "foxglove.SceneUpdate",
                      kSceneUpdateSchema, "jsonschema"});
  const auto scene_channel = channels.back().id;
  std::vector<std::atomic<int>> subscribers(channels.size() + 1);
  for (auto& s : subscribers) s = 0;

  auto settings = dds::DdsSettings::fromEnvironment();
  settings.monitor = true;
  dds::Node node("rimp-bridge", settings);
  const auto stop_hook = onStopSignal([&node] { node.requestStop(); });

  Server server;
  Hub hub(server, channels, subscribers);
  hub.setIdentity(settings.domain_id, "rimp-" + std::to_string(::getpid()) + "-" +
                                          std::to_string(std::chrono::system_clock::now().time_since_epoch().count()));
  server.clear_access_channels(websocketpp::log::alevel::all);
  server.clear_error_channels(websocketpp::log::elevel::all);
  server.set_error_channels(websocketpp::log::elevel::fatal);
  try {
    server.init_asio();
    server.set_reuse_addr(true);
    server.set_validate_handler([&hub](Hdl h) { return hub.validate(h); });
    server.set_open_handler([&hub](Hdl h) { hub.open(h); });
    server.set_close_handler([&hub](Hdl h) { hub.close(h); });
    server.set_fail_handler([&hub](Hdl h) { hub.close(h); });
    server.set_message_handler([&hub](Hdl h, Server::message_ptr m) {
      hub.message(h, m->get_payload(), m->get_opcode() == websocketpp::frame::opcode::text);
    });
    server.listen(websocketpp::lib::asio::ip::tcp::endpoint(address, static_cast<unsigned short>(options.port)));
    server.start_accept();
  } catch (const websocketpp::exception& e) {
    std::cerr << "rimp bridge: cannot listen on " << options.address << ":" << options.port << ": " << e.what() << "\n";
    return 1;
  }
  websocketpp::lib::asio::error_code ec;
  const auto endpoint = server.get_local_endpoint(ec);
  const int port = ec ? options.port : endpoint.port();
  auto post = [&server, &hub](std::uint32_t channel, std::shared_ptr<const std::string> payload, std::uint64_t ns) {
    websocketpp::lib::asio::post(server.get_io_service(),
                                 [&hub, channel, payload = std::move(payload), ns]() { hub.forward(channel, payload, ns); });
  };

  std::uint32_t next_channel = 1;
  dds::forEachTopic([&](const auto& t) {
    using T = typename std::decay_t<decltype(t)>::Message;
    const std::uint32_t channel = next_channel++;
    node.subscribeRaw(t, [&, channel](const dds::RawSample& m, const dds::fdds::SampleInfo&) {
      dds::RawHeader header;
      dds::peekHeader(m, header);
      if (header.stamp > scene.t && std::isfinite(header.stamp)) scene.t = header.stamp;
      if (subscribers[channel] > 0) {
        post(channel, std::make_shared<const std::string>(m.bytes.begin(), m.bytes.end()), simNanoseconds(header.stamp));
      }
      constexpr bool drawn = std::is_same_v<T, msg::RobotState> || std::is_same_v<T, msg::MapUpdate> ||
                             std::is_same_v<T, msg::ObstacleDetections> || std::is_same_v<T, msg::ObjectBelief> ||
                             std::is_same_v<T, msg::WaypointBundle> || std::is_same_v<T, msg::PlanRequest> ||
                             std::is_same_v<T, msg::SymbolicAction> || std::is_same_v<T, msg::TaskStatus>;
      if constexpr (drawn) {
        T typed;
        if (dds::decodeRaw(m.bytes.data(), m.bytes.size(), typed)) updateScene(scene, typed);
      }
    }, std::chrono::milliseconds(20));  // batched: one wake-up per 20 ms, not one per sample
  });
  // The scene at most 10 times a second, only when something in it changed.
  node.addTimer(std::chrono::milliseconds(100), [&]() {
    if (!scene.changed) return;
    scene.changed = false;
    post(scene_channel, std::make_shared<const std::string>(sceneJson(scene)), simNanoseconds(scene.t));
  });

  std::thread ws_thread([&server]() {
    try {
      server.run();
    } catch (const std::exception& e) {
      std::cerr << "rimp bridge: WebSocket server failed: " << e.what() << "\n";
    }
  });
  node.enableStatus();
  const std::string url = "ws://" + options.address + ":" + std::to_string(port);
  node.setState(msg::NODE_READY, "Foxglove WebSocket on " + url);
  std::cout << "rimp bridge: listening on " << url << " (" << channels.size() << " channels; "
            << (scene.scenario ? "scenario " + options.scenario + ", simulation truth shown"
                               : "no --scenario: no regions, no truth")
            << ")\n"
            << std::flush;
  if (!kSceneUpdateSchemaIsFoxglove) {
    std::cerr << "rimp bridge: warning: built without @foxglove/schemas (deploy/setup.sh installs it): "
                 "rimp/scene is advertised with a minimal JSON schema\n";
  }
  while (node.spinOnce(std::chrono::milliseconds(100))) {
  }
  // Stop: no new connections, close the open ones, let asio finish, then leave.
  websocketpp::lib::asio::post(server.get_io_service(), [&server, &hub]() {
    websocketpp::lib::error_code e;
    server.stop_listening(e);
    hub.closeAll();
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!server.stopped() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  server.stop();
  ws_thread.join();
  std::cerr << "rimp bridge: stopped\n";
  return 0;
}

void addBridge(CLI::App& rimp, int& exit_code) {
  auto* sub = rimp.add_subcommand(
      "bridge", "live view for Foxglove (Foxglove WebSocket protocol): every topic as CDR, plus the rimp/scene channel");
  auto a = std::make_shared<BridgeOptions>();
  sub->add_option("--port", a->port, "TCP port (0: any free one, printed at start; default 8765)")
      ->transform(app::integer<int>(0, 65535))
      ->option_text("PORT");
  sub->add_option("--address", a->address, "IP address to listen on (default 127.0.0.1, loopback only)")
      ->option_text("IP");
  sub->add_option("--scenario", a->scenario,
                  "scenario file: regions, known obstacles and its truth section, drawn as simulation truth")
      ->option_text("FILE");
  sub->callback([a, &exit_code] { exit_code = runBridge(*a); });
}

}  // namespace rimp::cli
