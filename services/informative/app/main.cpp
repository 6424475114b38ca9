// rimp-informative: answers each PlanRequest with one WaypointBundle (paper §IV).
//
// Planning runs on a worker thread so the DDS loop stays responsive: a request that arrives
// while planning interrupts the old one (which is answered PLAN_INTERRUPTED), and SIGTERM
// interrupts too. No planning happens on Fast DDS threads.
#include "convert.hpp"
#include "rimp/dds/node.hpp"
#include "rimp/informative/informative_planner.hpp"
#include "rimp/scenario/scenario.hpp"

#include <spdlog/spdlog.h>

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
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return closing_ || pending_.has_value(); });
        if (closing_) return;
        request = *pending_;
        pending_.reset();
        interrupt_.store(false);
      }
      const auto converted = rimp::informative_app::fromMsg(request, knowledge_);
      spdlog::info("rimp-informative: request {} for object {} ({} objects, {} polygons, {} disks)",
                   request.request_id(), request.object_id(), converted.objects.size(),
                   converted.map.polygons.size(), converted.map.disks.size());
      const auto result = planner.plan(converted, &interrupt_);
      auto bundle = rimp::informative_app::toMsg(request.request_id(), request.object_id(), result);
      bundle.request_incarnation(request.header().incarnation());  // the reply names its request
      spdlog::info("rimp-informative: request {}: {} ({} waypoints, cost {:.4g}, {} iterations, {:.1f} ms){}{}",
                   request.request_id(), rimp::informative::toString(result.outcome), bundle.waypoints().size(),
                   result.stats.cost, result.stats.iterations, 1e3 * result.stats.elapsed,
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
  std::atomic<bool> interrupt_{false};
  bool closing_{false};
  std::thread thread_;
};

}  // namespace

int main(int argc, char** argv) {
  rd::SignalGuard signals;  // first: before any thread exists
  std::string scenario_path, export_dir;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << "usage: rimp-informative SCENARIO.yaml [--export-tree DIR]\n";
      return 0;
    } else if (a == "--export-tree" && i + 1 < argc) {
      export_dir = argv[++i];
    } else if (a.rfind("-", 0) != 0 && scenario_path.empty()) {
      scenario_path = a;
    } else {
      std::cerr << "rimp-informative: unexpected argument '" << a
                << "'\nusage: rimp-informative SCENARIO.yaml [--export-tree DIR]\n";
      return 2;
    }
  }
  if (scenario_path.empty()) {
    std::cerr << "usage: rimp-informative SCENARIO.yaml [--export-tree DIR]\n";
    return 2;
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
    node.subscribe(rd::topics::kPlanRequest, std::function<void(const msg::PlanRequest&)>(
                                                 [&](const msg::PlanRequest& request) {
      if (request.request_id() == 0) {
        spdlog::warn("rimp-informative: ignoring a PlanRequest with request_id 0 (invalid)");
        return;
      }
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
    }));
    const auto& p = knowledge.planner;
    spdlog::info("rimp-informative: parameters step={} p_v={} p_u={} group_cap={} allow_stay={} check_segments={} "
                 "time_budget={} max_iterations={} first_solution={} seed={} eps={}",
                 p.step, p.p_v, p.p_u, p.group_cap, p.allow_stay, p.check_segments, p.time_budget, p.max_iterations,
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
