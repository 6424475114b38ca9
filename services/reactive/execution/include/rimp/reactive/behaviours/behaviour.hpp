// One step of an action (PlanSys2's action-performer shape): the executor starts a behaviour,
// steps it once per control step (several times when it asks to go on at once), and reads its
// result when it ends. Asynchronous answers (plans, gripper results) are forwarded to it.
#pragma once

#include "rimp/reactive/execution_context.hpp"

#include <string>
#include <vector>

namespace rimp::reactive {

enum class BehaviourState {
  Running,    ///< this step's command is in the output; step again next control step
  Again,      ///< an instant transition: step again within this control step
  Succeeded,
  Failed,     ///< result() says why
};

struct BehaviourResult {
  FailureReason reason{FailureReason::None};
  std::string message;
};

class Behaviour {
 public:
  virtual ~Behaviour() = default;
  virtual std::string name() const = 0;
  /// The object it works on (an unknown id fails the action).
  virtual int object() const = 0;
  /// Called once, before the first step.
  virtual void start(ExecutionContext& ctx, const StepInput& in) {}
  virtual BehaviourState step(ExecutionContext& ctx, const StepInput& in, StepOutput& out) = 0;
  const BehaviourResult& result() const { return result_; }

  virtual void onPlan(ExecutionContext& ctx, std::uint64_t request_id, const plan::PlanResult& plan) {}
  virtual void onGripper(std::uint64_t command_id, bool accepted, const std::string& reason) {}
  /// Nothing can happen until another process answers (a plan, a gripper result).
  virtual bool waitingForPeer() const { return false; }
  /// The plan being followed (empty when none).
  virtual const std::vector<plan::PlannedWaypoint>& waypoints() const {
    static const std::vector<plan::PlannedWaypoint> kNone;
    return kNone;
  }

  /// Steps, starting first if needed (what the executor and composite behaviours call).
  BehaviourState tick(ExecutionContext& ctx, const StepInput& in, StepOutput& out) {
    if (!started_) {
      started_ = true;
      start(ctx, in);
    }
    return step(ctx, in, out);
  }

 protected:
  BehaviourState fail(FailureReason reason, std::string message) {
    result_ = {reason, std::move(message)};
    return BehaviourState::Failed;
  }
  BehaviourResult result_;

 private:
  bool started_{false};
};

}  // namespace rimp::reactive
