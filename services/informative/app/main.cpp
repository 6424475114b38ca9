// rimp-informative: answers each PlanRequest with one WaypointBundle (paper §IV).
//
// Planning runs on a worker thread so the DDS loop stays responsive: a request that arrives
// while planning interrupts the old one (which is answered PLAN_INTERRUPTED), and SIGTERM
// interrupts too. No planning happens on Fast DDS threads.
#include "rimp/app/cli.hpp"
#include "convert.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/informative/informative_planner.hpp"
#include "rimp/scenario/scenario.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

namespace {

namespace rd = rimp::dds;
namespace msg = rimp::msg;

class PlannerWorker {
 public:
  PlannerWorker(const rimp::scenario::Knowledge& knowledge, std::shared_ptr<rd::Writer<msg::WaypointBundle>> writer,
                std::string export_dir)
      : knowledge_(knowledge), writer_(std::move(writer)), export_dir_(std::move(export_dir)), thread_([this] { run(); }) {}

  ~PlannerWorker() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing_ = true;
    }
    interrupt_.store(true);
    cv_.notify_all();
    thread_.join();
  }

  /// Answers a request that failed validation at the DDS edge without planning it.
  void refuse(const msg::PlanRequest& request, const std::string& reason) {
    rimp::informative::PlanResult result;
    result.outcome = rimp::informative::PlanOutcome::invalid_request;
    result.reason = reason;
    auto bundle = rimp::informative_app::toMsg(request.request_id(), request.object_id(), result);
    bundle.request_incarnation(request.header().incarnation());
    std::lock_guard<std::mutex> lock(publish_mutex_);
    writer_->publish(bundle);
  }

  /// A map update: the planner's kept collision map is brought up to date between requests, so
  /// the next request's set-up finds it built.
  void submitMap(const msg::MapUpdate& update) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_map_ = rimp::informative_app::fromMsg(update.world_map());
    }
    cv_.notify_all();
  }

  void submit(const msg::PlanRequest& request) {
    std::optional<msg::PlanRequest> dropped;
    {
      // Under the lock, so the flag can only hit the plan that was running before this one.
      std::lock_guard<std::mutex> lock(mutex_);
      if (pending_) dropped = pending_;
      pending_ = request;
      interrupt_.store(true);  // a newer request interrupts the one being planned
    }
    cv_.notify_all();
    if (dropped) {
      // Superseded before planning started: it still gets its one answer.
      rimp::informative::PlanResult result;
      result.outcome = rimp::informative::PlanOutcome::interrupted;
      result.reason = "superseded by request " + std::to_string(request.request_id()) + " before planning started";
      auto bundle = rimp::informative_app::toMsg(dropped->request_id(), dropped->object_id(), result);
      bundle.request_incarnation(dropped->header().incarnation());
      std::lock_guard<std::mutex> lock(publish_mutex_);
      writer_->publish(bundle);
    }
  }

 private:
  void run() {
    rimp::informative::InformativePlanner planner;
    for (;;) {
      msg::PlanRequest request;
      std::optional<rimp::informative::PlanningMap> map;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return closing_ || pending_.has_value() || pending_map_.has_value(); });
        if (closing_) return;
        if (!pending_) {
          map = std::move(pending_map_);
          pending_map_.reset();
        } else {
          request = *pending_;
          pending_.reset();
          interrupt_.store(false);
        }
      }
      if (map) {
        // Idle: bring the kept collision map up to date (its clearance tiles follow lazily).
        const auto start = std::chrono::steady_clock::now();
        if (!planner.updateMap(*map)) {
          spdlog::warn("rimp-informative: ignoring a map update with a malformed map (non-finite numbers, a polygon "
                       "of fewer than 3 vertices or a non-positive disk radius)");
          continue;
        }
        spdlog::debug("rimp-informative: map update ({} polygons, {} disks) in {:.2f} ms", map->polygons.size(),
                      map->disks.size(),
                      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        continue;
      }
      const auto converted = rimp::informative_app::fromMsg(request, knowledge_);
      spdlog::info("rimp-informative: request {} for object {} ({} objects, {} polygons, {} disks)",
                   request.request_id(), request.object_id(), converted.objects.size(),
                   converted.map.polygons.size(), converted.map.disks.size());
      const auto result = planner.plan(converted, &interrupt_);
      auto bundle =
          rimp::informative_app::toMsg(request.request_id(), request.object_id(), result, planner.lastSetupSeconds());
      bundle.request_incarnation(request.header().incarnation());  // the reply names its request
      spdlog::info("rimp-informative: request {}: {} ({} waypoints, cost {:.4g}, {} iterations, lattice step {:.3g} m, {:.1f} ms: "
                   "set-up {:.2f} ms, search {:.1f} ms){}{}",
                   request.request_id(), rimp::informative::toString(result.outcome), bundle.waypoints().size(),
                   result.stats.cost, result.stats.iterations, result.stats.lattice_step, 1e3 * result.stats.elapsed,
                   1e3 * planner.lastSetupSeconds(), 1e3 * planner.lastSearchSeconds(),
                   result.reason.empty() ? "" : ": ", result.reason);
      exportTree(planner, request.request_id());  // before the answer: it is complete when heard
      std::lock_guard<std::mutex> lock(publish_mutex_);
      writer_->publish(bundle);
    }
  }

  // --export-tree DIR: the information tree of each request, for people who want to see it.
  void exportTree(const rimp::informative::InformativePlanner& planner, std::uint64_t id) const {
    const auto tree = planner.lastTree();
    if (export_dir_.empty() || !tree) return;
    const std::string base = export_dir_ + "/tree_" + std::to_string(id);
    std::ofstream csv(base + ".csv"), json(base + ".json"), graphml(base + ".graphml");
    tree->exportCsv(csv);
    tree->exportJson(json);
    tree->exportGraphML(graphml);
    if (!csv || !json || !graphml) spdlog::error("rimp-informative: cannot write {}.*", base);
  }

  const rimp::scenario::Knowledge& knowledge_;
  std::shared_ptr<rd::Writer<msg::WaypointBundle>> writer_;
  std::string export_dir_;
  std::mutex mutex_;
  std::mutex publish_mutex_;
  std::condition_variable cv_;
  std::optional<msg::PlanRequest> pending_;
  std::optional<rimp::informative::PlanningMap> pending_map_;
  std::atomic<bool> interrupt_{false};
  bool closing_{false};
  std::thread thread_;
};

}  // namespace

int main(int argc, char** argv) {
  rd::SignalGuard signals;  // first: before any thread exists
  std::string scenario_path, export_dir;
  {
    CLI::App app("rimp-informative: the informative planner (answers PlanRequests with waypoints)", "rimp-informative");
    rimp::app::setup(app);
    app.add_option("SCENARIO", scenario_path, "scenario file (YAML)")->required()->option_text("SCENARIO.yaml");
    app.add_option("--export-tree", export_dir, "write each request's information tree into this folder")
        ->option_text("DIR");
    if (const int rc = rimp::app::parse(app, argc, argv); rc >= 0) return rc;
  }
  rimp::scenario::Knowledge knowledge;
  try {
    knowledge = rimp::scenario::loadKnowledge(scenario_path);  // no truth: the planner never sees it
  } catch (const rimp::scenario::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  try {
    rimp::informative::installOmplSpdlogHandler();
    rd::Node node("rimp-informative", rd::DdsSettings::fromEnvironment());
    signals.onSignal([&node](int) { node.requestStop(); });
    auto writer = node.createWriter(rd::topics::kWaypoints);
    PlannerWorker worker(knowledge, writer, export_dir);
    std::set<std::pair<std::uint64_t, std::uint64_t>> handled;  // (incarnation, request id)
    // Requests are validated at the DDS edge (rimp/dds/validate.hpp: request_id 0, NaN,
    // non-PSD covariances, unknown object ids, oversized maps); a rejected request with an id
    // is answered PLAN_INVALID_REQUEST with the reason, never planned.
    node.setValidation(rd::ValidationContext{static_cast<int>(knowledge.objects.size())});
    node.subscribe(
        rd::topics::kPlanRequest,
        std::function<void(const msg::PlanRequest&)>([&](const msg::PlanRequest& request) {
          // Transient-local history is replayed to a restarted planner: answer each request once.
          // A request is (incarnation, id): a restarted rimp-reactive numbers from 1 again.
          if (!handled.insert({request.header().incarnation(), request.request_id()}).second) {
            spdlog::info("rimp-informative: dropping PlanRequest {} of incarnation {:016x}: already answered "
                         "(a transient-local replay)",
                         request.request_id(), request.header().incarnation());
            return;
          }
          // The planner has no clock of its own: its answers carry the sim time of the request.
          node.setSimTime(request.header().stamp());
          worker.submit(request);
        }),
        std::function<void(const msg::PlanRequest&, const rd::Rejection&)>(
            [&](const msg::PlanRequest& request, const rd::Rejection& why) {
              if (request.request_id() == 0 || !handled.insert({request.header().incarnation(), request.request_id()}).second)
                return;
              if (std::isfinite(request.header().stamp())) node.setSimTime(request.header().stamp());
              worker.refuse(request, why.message);
            }));
    node.subscribe(rd::topics::kMap, std::function<void(const msg::MapUpdate&)>(
                                         [&](const msg::MapUpdate& update) { worker.submitMap(update); }));
    const auto& p = knowledge.planner;
    spdlog::info("rimp-informative: parameters step={} min_step={} feasible_mean_sigmas={} p_v={} p_u={} group_cap={} allow_stay={} check_segments={} "
                 "time_budget={} max_iterations={} first_solution={} seed={} eps={}",
                 p.step, p.min_step, p.feasible_mean_sigmas, p.p_v, p.p_u, p.group_cap, p.allow_stay, p.check_segments, p.time_budget, p.max_iterations,
                 p.first_solution, p.seed, knowledge.thresholds.eps);
    node.enableStatus();
    node.setState(msg::NODE_READY, "planner for scenario " + knowledge.name);
    node.spin();
  } catch (const rd::DdsError& e) {
    std::cerr << "rimp-informative: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
