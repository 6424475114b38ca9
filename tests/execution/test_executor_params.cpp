// ExecutorParams: the scenario's executor section, validation and the start-up description.
#include "world.hpp"

#include "rimp/reactive/executor_params.hpp"

#include <gtest/gtest.h>

namespace {

using rimp::reactive::ExecutorParams;

TEST(ExecutorParams, DefaultsAreValidAndEveryParameterIsDescribedWithItsUnit) {
  ExecutorParams p;
  EXPECT_NO_THROW(p.validate());
  const auto text = p.describe();
  for (const auto& q : rimp::scenario::executorParameters()) {
    EXPECT_NE(text.find(std::string(q.name) + " = "), std::string::npos) << q.name;
    EXPECT_GT(std::string(q.doc).size(), 5u) << q.name;
  }
  EXPECT_NE(text.find("approach_margin = 0.03 m"), std::string::npos);
}

TEST(ExecutorParams, ValuesOutOfRangeAreRejectedByName) {
  ExecutorParams p;
  p.stall_progress = -1.0;
  p.guide = "astar";
  try {
    p.validate();
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("stall_progress"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("guide"), std::string::npos);
  }
  ExecutorParams q;
  q.drop_ring_min = 5.0;
  EXPECT_THROW(q.validate(), std::invalid_argument);
}

}  // namespace

namespace {

const rimp::scenario::Diagnostic* find(const std::vector<rimp::scenario::Diagnostic>& ds, const std::string& key) {
  for (const auto& d : ds)
    if (d.key == key) return &d;
  return nullptr;
}

TEST(ExecutorSection, ValuesInTheScenarioReachTheParameters) {
  const auto k = rimp::test::world("executor: {approach_margin: 0.05, max_replans: 4, guide: none}\n");
  const auto p = ExecutorParams::fromScenario(k);
  EXPECT_DOUBLE_EQ(p.approach_margin, 0.05);
  EXPECT_EQ(p.max_replans, 4);
  EXPECT_EQ(p.guide, "none");
  EXPECT_DOUBLE_EQ(p.stall_progress, rimp::scenario::ExecutorSettings{}.stall_progress);
  EXPECT_TRUE(p.negative_information) << "negative information is on by default";
  const auto off = ExecutorParams::fromScenario(
      rimp::test::world("executor: {negative_information: false, miss_viewpoint_spacing: 0.8}\n"));
  EXPECT_FALSE(off.negative_information);
  EXPECT_DOUBLE_EQ(off.miss_viewpoint_spacing, 0.8);
  const auto ds = rimp::scenario::validateText(
      rimp::test::worldYaml("executor: {negative_information: maybe, miss_detection_probability: 1.5}\n"), "w.yaml");
  bool bad_switch = false, bad_probability = false;
  for (const auto& d : ds) {
    bad_switch = bad_switch || d.key == "executor.negative_information";
    bad_probability = bad_probability || d.key.find("miss_detection_probability") != std::string::npos ||
                      d.reason.find("miss_detection_probability") != std::string::npos;
  }
  EXPECT_TRUE(bad_switch);
  EXPECT_TRUE(bad_probability);
}

TEST(ExecutorSection, EveryMistakeIsReportedWithFileLineAndColumn) {
  const std::string yaml = rimp::test::worldYaml(
      "executor:\n"
      "  stall_progress: -0.1\n"
      "  max_replans: 2.5\n"
      "  guide: astar\n"
      "  drop_ring_min: 5.0\n"
      "  approach_margn: 0.1\n");
  const auto ds = rimp::scenario::validateText(yaml, "w.yaml");
  const auto* a = find(ds, "executor.stall_progress");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->file, "w.yaml");
  EXPECT_GT(a->line, 10);
  EXPECT_GT(a->column, 0);
  EXPECT_NE(a->reason.find("> 0 m"), std::string::npos) << a->format();
  ASSERT_NE(find(ds, "executor.max_replans"), nullptr);
  ASSERT_NE(find(ds, "executor.guide"), nullptr);
  EXPECT_NE(find(ds, "executor.guide")->reason.find("grid, none"), std::string::npos) << find(ds, "executor.guide")->format();
  ASSERT_NE(find(ds, "executor.drop_ring_min"), nullptr);
  EXPECT_NE(find(ds, "executor.drop_ring_min")->reason.find("drop_ring_max"), std::string::npos);
  bool suggested = false;
  for (const auto& d : ds) suggested = suggested || d.reason.find("approach_margin") != std::string::npos;
  EXPECT_TRUE(suggested) << "the misspelt key gets the nearest known one";
}

}  // namespace
