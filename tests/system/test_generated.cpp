// Generated worlds (rimp::worldgen) through the whole task in one process: the symbolic
// controller, the action executor and the informative planner on the simulator, as the bar
// (deploy/bench_worlds.sh) runs them through the processes. Each world is drawn from its seed
// alone, so a failure here is reproduced with `rimp generate FAMILY [--hard] --seed N`.
//   RIMP_GENERATED="rooms-hard:12 rooms:68" runs those worlds instead of the fixed list;
//   RIMP_LOG=debug shows the executor's decisions.
#include "task_runner.hpp"

#include "rimp/worldgen/generate.hpp"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct WorldSpec {
  std::string family;
  bool hard{false};
  std::uint64_t seed{1};
};

std::string nameOf(const WorldSpec& w) {
  return w.family + (w.hard ? "_hard_" : "_") + std::to_string(w.seed);
}

void runWorld(const WorldSpec& spec) {
  rimp::worldgen::Options o;
  o.family = *rimp::worldgen::parseFamily(spec.family);
  o.hard = spec.hard;
  o.seed = spec.seed;
  const auto world = rimp::worldgen::generate(o);
  for (const auto& note : world.notes) std::cout << "  # " << note << "\n";
  rimp::test::SystemHarness h(world.scenario, spec.seed);
  const auto run = rimp::test::runTask(h, world.scenario.knowledge, world.scenario.knowledge.sim.time_limit);
  EXPECT_EQ(run.end, rimp::symbolic::DecisionKind::Accomplished) << nameOf(spec) << ": " << run.message;
  EXPECT_EQ(h.sim().collisionCount(), 0u) << nameOf(spec);
  EXPECT_EQ(h.sim().robotState().held_object, 0) << nameOf(spec);
  // The task's order of steps puts each object last where its last step says.
  std::map<int, std::string> last;
  for (const auto& st : world.steps) last[st.object] = st.region;
  for (const auto& [object, region] : last) {
    const auto p = h.sim().objectTruePosition(object);
    EXPECT_TRUE(rimp::geometry::contains(world.scenario.knowledge.region(region)->polygon, p))
        << nameOf(spec) << ": object " << object << " at " << p.transpose() << " is not in " << region;
  }
}

std::vector<WorldSpec> fromEnvironment() {
  std::vector<WorldSpec> out;
  const char* text = std::getenv("RIMP_GENERATED");
  if (text == nullptr) return out;
  std::istringstream in(text);
  std::string item;
  while (in >> item) {
    const auto colon = item.find(':');
    WorldSpec w;
    w.family = item.substr(0, colon);
    if (w.family.size() > 5 && w.family.substr(w.family.size() - 5) == "-hard") {
      w.hard = true;
      w.family.resize(w.family.size() - 5);
    }
    w.seed = std::stoull(item.substr(colon + 1));
    out.push_back(w);
  }
  return out;
}

class LogLevelFromEnvironmentGenerated : public ::testing::Environment {
 public:
  void SetUp() override {
    spdlog::set_level(spdlog::level::warn);
    if (const char* level = std::getenv("RIMP_LOG")) spdlog::set_level(spdlog::level::from_str(level));
  }
};
const auto* const kLogEnvironmentGenerated = ::testing::AddGlobalTestEnvironment(new LogLevelFromEnvironmentGenerated);

}  // namespace

TEST(GeneratedWorlds, FromTheEnvironment) {
  const auto worlds = fromEnvironment();
  if (worlds.empty()) GTEST_SKIP() << "set RIMP_GENERATED=\"rooms-hard:12 rooms:68\" to run chosen worlds";
  for (const auto& w : worlds) {
    std::cout << nameOf(w) << "\n";
    runWorld(w);
  }
}
