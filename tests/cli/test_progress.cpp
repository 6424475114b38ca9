// The progress line of `rimp monitor` (issue 13): only objects that exist, a carried object shown
// as held, one line per change.
#include "progress.hpp"

#include <gtest/gtest.h>

using rimp::cli::ChangedLines;
using rimp::cli::progressLine;
using rimp::cli::ProgressState;

TEST(ProgressLine, BeforeTheFirstActionNoObjectIsNamed) {
  ProgressState s;  // t = 0, no action, no belief yet
  const auto line = progressLine(s);
  EXPECT_EQ(line.find("Sigma_0"), std::string::npos) << line;
  EXPECT_EQ(line.find("Sigma"), std::string::npos) << line;
  s.target = 3;  // an action on object 3, but no belief of it has arrived
  EXPECT_EQ(progressLine(s).find("Sigma_3"), std::string::npos) << progressLine(s);
}

TEST(ProgressLine, TheCurrentObjectsDeterminantOrHeld) {
  ProgressState s;
  s.sim_time = 12.3;
  s.action = "GraspObject(1)";
  s.distance = 2;
  s.target = 1;
  s.beliefs[1] = {3.2e-3, false};
  s.beliefs[2] = {0.5, false};
  const auto line = progressLine(s);
  EXPECT_NE(line.find("det Sigma_1 0.0032"), std::string::npos) << line;
  EXPECT_EQ(line.find("Sigma_2"), std::string::npos) << line;
  EXPECT_NE(line.find("GraspObject(1)"), std::string::npos) << line;
  // Carried: the covariance is pinned (1e-12), not measured.
  s.action = "ReleaseObject(1, r1)";
  s.beliefs[1] = {1e-12, true};
  const auto held = progressLine(s);
  EXPECT_NE(held.find("Sigma_1 held"), std::string::npos) << held;
  EXPECT_EQ(held.find("1e-12"), std::string::npos) << held;
}

TEST(ProgressLine, OneLinePerChange) {
  ChangedLines lines;
  ProgressState s;
  EXPECT_TRUE(lines.changed(progressLine(s)));
  EXPECT_FALSE(lines.changed(progressLine(s)));  // t = 0 again: not repeated
  EXPECT_FALSE(lines.changed(progressLine(s)));
  s.sim_time = 0.1;
  EXPECT_TRUE(lines.changed(progressLine(s)));
  EXPECT_FALSE(lines.changed(progressLine(s)));
  s.replans = 1;
  EXPECT_TRUE(lines.changed(progressLine(s)));
}
