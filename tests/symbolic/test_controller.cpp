// Controller logic: pruning, gripper product, d_F, next-state choice, fallback, save/restore,
// explain (paper Section III; symbolic.md, Section 3).
#include "rimp/symbolic/controller.hpp"
#include "rimp/symbolic/families.hpp"
#include "rimp/symbolic/translator.hpp"
#include "support.hpp"

#include <gtest/gtest.h>

#include <map>
#include <sstream>

using namespace rimp::symbolic;

namespace {
const std::string kFig1 = "F(grasp_1 && F release_1_r1)";
const std::string kRotation =
    "F(grasp_1 && F release_1_r2) && F(grasp_2 && F release_2_r3) && F(grasp_3 && F release_3_r1)";
const PredicateSet kThree{{1, 2, 3}, {"r1", "r2", "r3"}};

std::string name(const Decision& d) {
  if (d.kind == DecisionKind::Accomplished) return "accomplished";
  if (d.kind == DecisionKind::Infeasible) return "infeasible";
  return d.action.action ? d.action.action->toString() : d.action.predicate;
}

// Runs with every action succeeding unless `fails` says otherwise; returns the commands.
std::vector<std::string> run(SymbolicController& c, int steps, const ActionCost& cost = {},
                             std::function<bool(const Decision&)> fails = {}, std::string* end = nullptr) {
  std::vector<std::string> seq;
  for (int i = 0; i < steps; ++i) {
    Decision d = c.next(cost);
    if (d.kind != DecisionKind::Command) {
      if (end) *end = name(d) + (d.message.empty() ? "" : ": " + d.message);
      return seq;
    }
    seq.push_back(name(d));
    if (fails && fails(d)) {
      seq.back() += " failed";
      c.onFailure();
    } else {
      c.onSuccess();
    }
  }
  if (end) *end = "running";
  return seq;
}

// Physically valid: a grasp of i is always followed by a release of i, and releases need a grasp.
bool physicallyValid(const std::vector<std::string>& seq) {
  int holding = 0;
  for (const auto& s : seq) {
    if (s.find("failed") != std::string::npos) continue;
    if (s.rfind("GraspObject(", 0) == 0) {
      if (holding) return false;
      holding = std::stoi(s.substr(12));
    } else if (s.rfind("ReleaseObject(", 0) == 0) {
      if (holding != std::stoi(s.substr(14))) return false;
      holding = 0;
    }
  }
  return true;
}
}  // namespace

TEST(SymbolicController, Fig1TaskGraspsThenReleases) {
  auto c = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}});
  std::string end;
  auto seq = run(c, 10, {}, {}, &end);
  ASSERT_EQ(seq.size(), 2u);
  EXPECT_EQ(seq[0], "GraspObject(1)");
  EXPECT_EQ(seq[1], "ReleaseObject(1, r1)");
  EXPECT_EQ(end.rfind("accomplished", 0), 0u) << end;
  EXPECT_EQ(c.distance(), 0);
}

TEST(SymbolicController, RotationTaskGivesAPhysicallyValidOrder) {
  auto c = SymbolicController::fromTask(kRotation, kThree);
  std::string end;
  auto seq = run(c, 20, {}, {}, &end);
  EXPECT_EQ(seq.size(), 6u);
  EXPECT_TRUE(physicallyValid(seq));
  for (const char* a : {"ReleaseObject(1, r2)", "ReleaseObject(2, r3)", "ReleaseObject(3, r1)"})
    EXPECT_NE(std::find(seq.begin(), seq.end(), a), seq.end()) << a;
  EXPECT_EQ(end.rfind("accomplished", 0), 0u) << end;
}

TEST(SymbolicController, GeometricCostBreaksTiesBetweenEquallyCloseStates) {
  auto c = SymbolicController::fromTask(kRotation, kThree);
  std::map<int, double> distance_to_object{{1, 5.0}, {2, 3.0}, {3, 1.0}};
  ActionCost cost = [&](const CandidateAction& a) { return a.action ? distance_to_object[a.action->object] : 0.0; };
  auto seq = run(c, 20, cost);
  ASSERT_EQ(seq.size(), 6u);
  EXPECT_EQ(seq[0], "GraspObject(3)");
  EXPECT_EQ(seq[2], "GraspObject(2)");
  EXPECT_EQ(seq[4], "GraspObject(1)");
}

TEST(SymbolicController, WithoutTheGripperProductThePlanIsNotPhysical) {
  // grasps look cheap: without the gripper automaton two grasps in a row are planned
  ActionCost cost = [](const CandidateAction& a) {
    return a.action && a.action->kind == ActionPredicate::Kind::Grasp ? 0.0 : 10.0;
  };
  ControllerOptions no_gripper;
  no_gripper.gripper = false;
  auto loose = SymbolicController::fromTask(kRotation, kThree, no_gripper);
  EXPECT_FALSE(physicallyValid(run(loose, 20, cost)));
  auto c = SymbolicController::fromTask(kRotation, kThree);
  EXPECT_TRUE(physicallyValid(run(c, 20, cost)));
}

TEST(SymbolicController, InjectedGraspFailureTakesAnotherObjectFirst) {
  auto c = SymbolicController::fromTask(kRotation, kThree);
  Decision first = c.next();
  ASSERT_EQ(first.kind, DecisionKind::Command);
  ASSERT_EQ(first.action.action->kind, ActionPredicate::Kind::Grasp);
  int failed_object = first.action.action->object;
  c.onFailure();
  ASSERT_EQ(c.blocks().size(), 1u);
  Decision second = c.next();
  ASSERT_EQ(second.kind, DecisionKind::Command);
  EXPECT_EQ(second.action.action->kind, ActionPredicate::Kind::Grasp);
  EXPECT_NE(second.action.action->object, failed_object);
  EXPECT_EQ(second.fallback_level, 2);
  EXPECT_EQ(second.distance, first.distance);  // another next state just as close
  c.onSuccess();
  EXPECT_TRUE(c.blocks().empty());  // progress clears the temporary block
  std::string end;
  auto seq = run(c, 20, {}, {}, &end);
  seq.insert(seq.begin(), name(second));
  EXPECT_TRUE(physicallyValid(seq));
  EXPECT_EQ(seq.size(), 6u);
  EXPECT_EQ(end.rfind("accomplished", 0), 0u) << end;
  EXPECT_NE(std::find(seq.begin(), seq.end(), "GraspObject(" + std::to_string(failed_object) + ")"), seq.end());
}

TEST(SymbolicController, AlwaysFailingReleaseEndsInCannotBeAccomplishedNamingIt) {
  auto c = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}});
  std::string end;
  auto seq = run(c, 10, {}, [](const Decision& d) { return d.action.predicate == "release_1_r1"; }, &end);
  ASSERT_EQ(seq.size(), 2u);
  EXPECT_EQ(seq[1], "ReleaseObject(1, r1) failed");
  EXPECT_EQ(end.rfind("infeasible", 0), 0u) << end;
  EXPECT_NE(end.find("cannot be accomplished"), std::string::npos) << end;
  EXPECT_NE(end.find("ReleaseObject(1, r1)"), std::string::npos) << end;
  // the world changed: the block goes, the release is tried again
  c.clearBlocks();
  Decision again = c.next();
  ASSERT_EQ(again.kind, DecisionKind::Command);
  EXPECT_EQ(again.action.predicate, "release_1_r1");
}

TEST(SymbolicController, RotationWithAnImpossibleReleaseNamesIt) {
  auto c = SymbolicController::fromTask(kRotation, kThree);
  std::string end;
  auto seq = run(c, 40, {}, [](const Decision& d) { return d.action.predicate == "release_2_r3"; }, &end);
  EXPECT_EQ(end.rfind("infeasible", 0), 0u) << end;
  EXPECT_NE(end.find("ReleaseObject(2, r3)"), std::string::npos) << end;
  EXPECT_TRUE(physicallyValid(seq));
}

TEST(SymbolicController, OtherPredicateOfTheSameEdgeComesFirst) {
  auto c = SymbolicController::fromTask("F((grasp_1 || grasp_2) && F release_1_r1) || F(grasp_2 && F release_2_r1)",
                                        PredicateSet{{1, 2}, {"r1"}});
  ActionCost prefer1 = [](const CandidateAction& a) { return a.action && a.action->object == 1 ? 0.0 : 1.0; };
  auto simple = SymbolicController::fromTask("F(grasp_1 || grasp_2)", PredicateSet{{1, 2}, {"r1"}});
  Decision d = simple.next(prefer1);
  ASSERT_EQ(d.kind, DecisionKind::Command);
  EXPECT_EQ(d.action.predicate, "grasp_1");
  simple.onFailure();
  Decision e = simple.next(prefer1);
  ASSERT_EQ(e.kind, DecisionKind::Command);
  EXPECT_EQ(e.action.predicate, "grasp_2");
  EXPECT_EQ(e.fallback_level, 1);
  EXPECT_EQ(e.automaton_to, d.automaton_to);
  simple.onSuccess();
  EXPECT_EQ(simple.next().kind, DecisionKind::Accomplished);
  EXPECT_TRUE(physicallyValid(run(c, 10, prefer1)));
}

TEST(SymbolicController, RecurrentTaskCycles) {
  auto c = SymbolicController::fromTask("G F (grasp_1 && F release_1_r1) && G F (grasp_2 && F release_2_r2)",
                                        PredicateSet{{1, 2}, {"r1", "r2"}});
  std::string end;
  auto seq = run(c, 24, {}, {}, &end);
  EXPECT_EQ(end, "running");
  EXPECT_EQ(seq.size(), 24u);
  EXPECT_TRUE(physicallyValid(seq));
  for (const char* a : {"GraspObject(1)", "GraspObject(2)", "ReleaseObject(1, r1)", "ReleaseObject(2, r2)"})
    EXPECT_GE(std::count(seq.begin(), seq.end(), a), 3) << a;
  // the cycle follows the task as written: grasp 1, release 1, grasp 2, release 2, again
  for (std::size_t i = 4; i < seq.size(); ++i) EXPECT_EQ(seq[i], seq[i - 4]) << i;
  EXPECT_EQ(seq[0], "GraspObject(1)");
  EXPECT_EQ(seq[2], "GraspObject(2)");
  auto x = c.explain();
  EXPECT_EQ(x.nominal.size(), 4u);
  EXPECT_TRUE(x.nominal_recurrent);
  EXPECT_FALSE(x.nominal_accomplishes);
}

TEST(SymbolicController, ReleaseWithoutGraspInTheFormulaGraspsFirst) {
  auto c = SymbolicController::fromTask("F release_1_r1", PredicateSet{{1}, {"r1"}});
  auto seq = run(c, 5);
  ASSERT_EQ(seq.size(), 2u);
  EXPECT_EQ(seq[0], "GraspObject(1)");
  EXPECT_EQ(seq[1], "ReleaseObject(1, r1)");
}

TEST(SymbolicController, PruningKeepsOneActionEdges) {
  SymbolicController c(translateLtl(families::sequencing(20)));
  auto x = c.explain();
  EXPECT_EQ(x.automaton_states, 21);
  EXPECT_EQ(x.automaton_edges, 231u);
  EXPECT_EQ(x.pruned_edges, 41u);
  EXPECT_EQ(x.initial_distance, 20);
  ASSERT_EQ(x.nominal.size(), 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(x.nominal[static_cast<std::size_t>(i)].predicate, "p" + std::to_string(i + 1));
  EXPECT_TRUE(x.nominal_accomplishes);
}

TEST(SymbolicController, ExplainReportsSizesDistanceAndNominalSequence) {
  auto c = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}});
  auto x = c.explain();
  EXPECT_EQ(x.automaton_states, 3);
  EXPECT_EQ(x.initial_distance, 2);
  ASSERT_EQ(x.nominal.size(), 2u);
  EXPECT_EQ(x.nominal[0].action->toString(), "GraspObject(1)");
  EXPECT_EQ(x.nominal[1].action->toString(), "ReleaseObject(1, r1)");
  EXPECT_TRUE(x.nominal_accomplishes);
  std::string s = x.toString();
  EXPECT_NE(s.find("GraspObject(1) ReleaseObject(1, r1) (task accomplished)"), std::string::npos) << s;
  EXPECT_FALSE(c.hasPending());  // explain does not touch the controller
  EXPECT_EQ(c.distance(), 2);
}

TEST(SymbolicController, UnsatisfiableByOneActionPerStepIsInfeasibleFromTheStart) {
  SymbolicController c(translateLtl("G(a && b)"));
  Decision d = c.next();
  EXPECT_EQ(d.kind, DecisionKind::Infeasible);
  EXPECT_NE(d.message.find("no sequence of single actions"), std::string::npos) << d.message;
}

TEST(SymbolicController, StateSurvivesARestart) {
  auto a = SymbolicController::fromTask(kRotation, kThree);
  Decision d1 = a.next();
  a.onSuccess();  // grasp
  Decision d2 = a.next();
  a.onFailure();  // the release fails once
  std::string saved = a.state().serialize();
  auto b = SymbolicController::fromTask(kRotation, kThree);
  b.restore(ControllerState::parse(saved));
  EXPECT_EQ(b.state().serialize(), saved);
  EXPECT_EQ(b.blocks().size(), 1u);
  Decision na = a.next(), nb = b.next();
  EXPECT_EQ(name(na), name(nb));
  EXPECT_EQ(na.distance, nb.distance);
  EXPECT_EQ(b.state().holding, d1.action.action->object);
  (void)d2;
  ControllerState bad = a.state();
  bad.automaton_state = 10000;
  EXPECT_THROW(b.restore(bad), std::invalid_argument);
  bad = a.state();
  bad.holding = 9;
  EXPECT_THROW(b.restore(bad), std::invalid_argument);
  EXPECT_THROW(ControllerState::parse("state 1"), std::invalid_argument);
  EXPECT_THROW(ControllerState::parse("rimp-symbolic-state 1\nstate x\n"), std::invalid_argument);
}

// Issue 11: the action in flight survives a restart, so a result that arrives while the process
// is down can still be applied to the restored controller.
TEST(SymbolicController, ThePendingActionSurvivesARestart) {
  auto a = SymbolicController::fromTask(kRotation, kThree);
  Decision d1 = a.next();  // a grasp, in flight
  const std::string saved = a.state().serialize();
  EXPECT_NE(saved.find("pending "), std::string::npos) << saved;
  auto b = SymbolicController::fromTask(kRotation, kThree);
  b.restore(ControllerState::parse(saved));
  ASSERT_TRUE(b.hasPending());
  const auto again = b.pendingDecision();
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(name(*again), name(d1));
  b.onSuccess();  // the result that came while it was down
  a.onSuccess();
  EXPECT_EQ(a.state().serialize(), b.state().serialize());
  EXPECT_EQ(name(a.next()), name(b.next()));
  // Without an action in flight there is nothing pending after a restore.
  auto c = SymbolicController::fromTask(kRotation, kThree);
  c.restore(ControllerState::parse("rimp-symbolic-state 1\nstate 0\nholding 0\n"));
  EXPECT_FALSE(c.hasPending());
  EXPECT_FALSE(c.pendingDecision().has_value());
  EXPECT_THROW(ControllerState::parse("rimp-symbolic-state 1\nstate 0\npending 0 0\n"), std::invalid_argument);
  ControllerState bad = a.state();
  bad.pending = PendingAction{0, 0, 0, 0, 0, 0, "grasp_9"};
  EXPECT_THROW(c.restore(bad), std::invalid_argument);
}

TEST(SymbolicController, MisuseIsReportedNotIgnored) {
  auto c = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}});
  EXPECT_THROW(c.onSuccess(), std::logic_error);
  EXPECT_THROW(c.onFailure(), std::logic_error);
  EXPECT_THROW(SymbolicController::fromTask("F grasp_4", PredicateSet{{1}, {"r1"}}), LtlParseError);
  EXPECT_THROW(SymbolicController::fromTask("F X grasp_1", PredicateSet{{1}, {"r1"}}), LtlParseError);
}

TEST(SymbolicController, DotCarriesTheMetric) {
  auto c = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}});
  auto d = c.automatonDistances();
  std::ostringstream out;
  writeDot(c.automaton(), out, &d);
  EXPECT_NE(out.str().find("d=2"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("d=0"), std::string::npos) << out.str();
}

TEST(SymbolicController, AccomplishedRunsSatisfyTheTask) {
  // end to end: the word the controller produced (its idle steps, the successful actions, then
  // idle forever) satisfies the formula by the direct semantics
  const std::vector<std::string> atoms{"grasp_1", "grasp_2", "release_1_r1", "release_2_r1", "release_1_r2"};
  std::mt19937_64 rng(77);
  int accomplished = 0, recurrent = 0;
  for (int i = 0; i < 400; ++i) {
    LtlContext ctx;
    Formula f = test_support::randomFormula(ctx, rng, 3 + i % 10, atoms, true);
    SymbolicController c(translate(ctx, f));
    LassoWord word;
    word.cycle = {{}};
    bool done = false;
    for (int step = 0; step < 40 && !done; ++step) {
      Decision d = c.next();
      if (d.kind == DecisionKind::Accomplished) done = true;
      if (d.kind != DecisionKind::Command) break;
      if (rng() % 4 == 0) {
        c.onFailure();
        continue;
      }
      for (int k = 0; k < d.idle_before; ++k) word.prefix.push_back({});
      word.prefix.push_back({d.action.predicate});
      c.onSuccess();
    }
    if (!done) {
      // recurrent task: with every action succeeding the controller is memoryless, so its run
      // is a lasso; the word of that lasso must satisfy the formula too
      SymbolicController r(translate(ctx, f));
      std::vector<std::vector<std::string>> letters;
      std::map<std::string, std::size_t> seen_at;
      for (int step = 0; step < 80; ++step) {
        std::string key = r.state().serialize();
        auto it = seen_at.find(key);
        if (it != seen_at.end()) {
          LassoWord lasso;
          lasso.prefix.assign(letters.begin(), letters.begin() + static_cast<long>(it->second));
          lasso.cycle.assign(letters.begin() + static_cast<long>(it->second), letters.end());
          if (lasso.cycle.empty()) break;
          ++recurrent;
          test_support::LassoEvaluator ev(ctx, lasso);
          EXPECT_TRUE(ev.holds(f)) << "recurrent run: " << toString(ctx, f);
          break;
        }
        seen_at[key] = letters.size();
        Decision d = r.next();
        if (d.kind != DecisionKind::Command) break;
        for (int k = 0; k < d.idle_before; ++k) letters.push_back({});
        letters.push_back({d.action.predicate});
        r.onSuccess();
      }
      continue;
    }
    ++accomplished;
    test_support::LassoEvaluator ev(ctx, word);
    EXPECT_TRUE(ev.holds(f)) << toString(ctx, f);
  }
  EXPECT_GT(accomplished, 60);
  EXPECT_GT(recurrent, 10);  // the rest need two predicates at once (infeasible)
}

namespace {

// Issue 10, problem 5: one failed release made the task impossible at once. A blocked action is
// retried when the map changed after its failed attempt began, at most max_retries times.
TEST(SymbolicController, ABlockedReleaseIsRetriedAfterTheMapChangedBoundedTimes) {
  ControllerOptions options;
  options.max_retries = 2;
  auto c = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}}, options);
  ASSERT_EQ(name(c.next()), "GraspObject(1)");
  c.onSuccess();
  int attempts = 0;
  Decision d = c.next();
  while (d.kind == DecisionKind::Command) {
    ASSERT_EQ(name(d), "ReleaseObject(1, r1)");
    if (attempts > 0) {
      EXPECT_NE(d.retried.find("ReleaseObject(1, r1) (retry " + std::to_string(attempts) + " of 2"), std::string::npos)
          << d.retried;
    }
    ++attempts;
    c.onWorldChange();  // rimp-reactive's map changed during the attempt
    c.onFailure();
    d = c.next();
    ASSERT_LT(attempts, 10) << "retried without bound";
  }
  EXPECT_EQ(attempts, 3) << "the first attempt and two retries";
  EXPECT_EQ(d.kind, DecisionKind::Infeasible);
  EXPECT_NE(d.message.find("ReleaseObject(1, r1) (failed 3 times)"), std::string::npos) << d.message;
  // Out of retries it stays blocked, even when the world changes again or blocks are cleared.
  c.onWorldChange();
  c.clearBlocks();
  EXPECT_EQ(c.next().kind, DecisionKind::Infeasible);
}

TEST(SymbolicController, WithoutAMapChangeSinceTheAttemptBeganAFailureIsNotRetried) {
  auto c = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}});
  c.next();
  c.onSuccess();
  c.onWorldChange();  // before the release was sent: its attempt saw this map
  ASSERT_EQ(name(c.next()), "ReleaseObject(1, r1)");
  c.onFailure();
  const Decision d = c.next();
  EXPECT_EQ(d.kind, DecisionKind::Infeasible) << d.retried;
}

TEST(SymbolicController, RetryCountersSurviveARestart) {
  ControllerOptions options;
  options.max_retries = 1;
  auto a = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}}, options);
  a.next();
  a.onSuccess();
  a.next();
  a.onWorldChange();
  a.onFailure();
  ASSERT_EQ(name(a.next()), "ReleaseObject(1, r1)");  // retry 1 of 1
  const std::string saved = a.state().serialize();
  EXPECT_NE(saved.find("\nfailed "), std::string::npos) << saved;
  auto b = SymbolicController::fromTask(kFig1, PredicateSet{{1}, {"r1"}}, options);
  b.restore(ControllerState::parse(saved));
  EXPECT_EQ(b.state().serialize(), saved);
  b.onWorldChange();
  b.onFailure();  // the retried release fails again: no retry left after the restart either
  EXPECT_EQ(b.next().kind, DecisionKind::Infeasible);
  EXPECT_THROW(ControllerState::parse("rimp-symbolic-state 1\nstate 0\nfailed 0 0 1 0 grasp_1 x 0\n"),
               std::invalid_argument);
}

}  // namespace
