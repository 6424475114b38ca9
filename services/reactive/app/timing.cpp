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

std::string StepTiming::json() const {
  nlohmann::json plans = nlohmann::json::array();
  for (const auto& p : plans_)
    plans.push_back({{"request_id", p.request_id},
                     {"object_id", p.object_id},
                     {"outcome", p.outcome},
                     {"setup_seconds", p.setup_s},
                     {"search_seconds", p.search_s},
                     {"planning_seconds", p.planning_s},
                     {"round_trip_seconds", p.round_trip_s},
                     {"iterations", p.iterations}});
  const double max = step_ms_.empty() ? 0.0 : *std::max_element(step_ms_.begin(), step_ms_.end());
  nlohmann::json j = {{"control_step",
                       {{"steps", step_ms_.size()},
                        {"held_steps", held_},
                        {"p50_ms", quantile(step_ms_, 0.50)},
                        {"p99_ms", quantile(step_ms_, 0.99)},
                        {"max_ms", max}}},
                      {"planner", plans}};
  return j.dump(2);
}

bool StepTiming::write(const std::string& path) const {
  std::ofstream out(path);
  out << json() << "\n";
  return static_cast<bool>(out);
}

}  // namespace rimp::reactive_app
