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
