#include "timing.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace rimp::reactive_app {

void StepTiming::arrived(std::uint64_t step) {
  last_arrival_[step] = Clock::now();
  // Steps long answered are of no use (the map stays a few entries long).
  while (last_arrival_.size() > 64) last_arrival_.erase(last_arrival_.begin());
}

void StepTiming::stepDone(std::uint64_t step, bool held) {
  const auto it = last_arrival_.find(step);
  if (it == last_arrival_.end()) return;
  step_ms_.push_back(std::chrono::duration<double, std::milli>(Clock::now() - it->second).count());
  if (held) ++held_;
  last_arrival_.erase(last_arrival_.begin(), std::next(it));
}

void StepTiming::requested(std::uint64_t request_id) { requested_[request_id] = Clock::now(); }

void StepTiming::onPlan(const msg::WaypointBundle& b) {
  const auto& s = b.statistics();
  double round_trip = -1.0;
  if (const auto it = requested_.find(b.request_id()); it != requested_.end()) {
    round_trip = std::chrono::duration<double>(Clock::now() - it->second).count();
    requested_.erase(it);
  }
  plans_.push_back(Plan{b.request_id(), b.object_id(), static_cast<int>(b.outcome()), s.setup_time(),
                        std::max(0.0, s.planning_time() - s.setup_time()), s.planning_time(), round_trip,
                        s.iterations()});
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

namespace {

nlohmann::json controlStep(const std::vector<double>& ms, std::uint64_t held) {
  const double max = ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end());
  return {{"steps", ms.size()},
          {"held_steps", held},
          {"p50_ms", quantile(ms, 0.50)},
          {"p99_ms", quantile(ms, 0.99)},
          {"max_ms", max}};
}

std::string hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

std::string StepTiming::keepEarlier(const std::string& path, std::uint64_t incarnation) {
  incarnation_ = incarnation;
  earlier_.clear();
  std::ifstream in(path);
  if (!in) return "";  // the first incarnation
  try {
    const auto j = nlohmann::json::parse(in);
    for (const auto& e : j.at("incarnations")) {
      Earlier x;
      x.incarnation = e.at("incarnation").get<std::string>();
      if (x.incarnation == hex(incarnation)) continue;
      x.step_ms = e.at("step_ms").get<std::vector<double>>();
      x.held = e.at("control_step").at("held_steps").get<std::uint64_t>();
      for (const auto& p : e.at("planner")) x.plans.push_back(p.dump());
      earlier_.push_back(std::move(x));
    }
  } catch (const std::exception& e) {
    earlier_.clear();
    return e.what();
  }
  return "";
}

std::string StepTiming::json() const {
  const std::string me = hex(incarnation_);
  nlohmann::json plans = nlohmann::json::array();
  for (const auto& p : plans_)
    plans.push_back({{"request_id", p.request_id},
                     {"object_id", p.object_id},
                     {"outcome", p.outcome},
                     {"setup_seconds", p.setup_s},
                     {"search_seconds", p.search_s},
                     {"planning_seconds", p.planning_s},
                     {"round_trip_seconds", p.round_trip_s},
                     {"iterations", p.iterations},
                     {"incarnation", me}});
  // The step times to the microsecond: the file stays small enough to write while running.
  std::vector<double> rounded;
  rounded.reserve(step_ms_.size());
  for (const double ms : step_ms_) rounded.push_back(std::round(ms * 1000.0) / 1000.0);
  nlohmann::json incarnations = nlohmann::json::array();
  std::vector<double> all_ms;
  std::uint64_t all_held = 0;
  nlohmann::json all_plans = nlohmann::json::array();
  for (const auto& e : earlier_) {
    nlohmann::json ep = nlohmann::json::array();
    for (const auto& p : e.plans) ep.push_back(nlohmann::json::parse(p));
    for (const auto& p : ep) all_plans.push_back(p);
    incarnations.push_back({{"incarnation", e.incarnation},
                            {"control_step", controlStep(e.step_ms, e.held)},
                            {"planner", ep},
                            {"step_ms", e.step_ms}});
    all_ms.insert(all_ms.end(), e.step_ms.begin(), e.step_ms.end());
    all_held += e.held;
  }
  for (const auto& p : plans) all_plans.push_back(p);
  all_ms.insert(all_ms.end(), step_ms_.begin(), step_ms_.end());
  all_held += held_;
  incarnations.push_back(
      {{"incarnation", me}, {"control_step", controlStep(step_ms_, held_)}, {"planner", plans}, {"step_ms", rounded}});
  nlohmann::json j = {
      {"control_step", controlStep(all_ms, all_held)}, {"planner", all_plans}, {"incarnations", incarnations}};
  return j.dump();
}

bool StepTiming::write(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << json() << "\n";
    if (!out) return false;
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

}  // namespace rimp::reactive_app
