// Study plans: every shipped plan loads with every treatment's config, and
// the plan's rules (sweeps, overrides, seeds, names) hold.

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "sinew/common/Error.hpp"
#include "sinew/master/Study.hpp"
#include "support/TestPaths.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

TEST(StudyPlan, EveryShippedPlanLoads) {
  int plans = 0;
  for (const auto& e : fs::recursive_directory_iterator(test::source_dir() / "configs")) {
    if (!e.path().string().ends_with(".plan.yaml"))
      continue;
    ++plans;
    v1::ExperimentPlan plan;
    std::vector<StudyRun> runs;
    ASSERT_NO_THROW(runs = plan_study(e.path(), {}, "out", &plan)) << e.path();
    EXPECT_EQ(runs.size() % static_cast<std::size_t>(plan.replicates()), 0u) << e.path();
    std::set<fs::path> dirs;
    for (const auto& r : runs)
      EXPECT_TRUE(dirs.insert(r.dir).second) << r.dir << " is used twice";
  }
  EXPECT_GE(plans, 5);
}

TEST(StudyPlan, TheWormSweepsTwelveJointCountsPerTreatment) {
  StudyOverrides o;
  o.replicates = 2;
  o.sets.push_back({"generations", "7"});
  const auto runs =
      plan_study(test::source_dir() / "configs" / "chapter8" / "worm.plan.yaml", o, "out", nullptr);
  ASSERT_EQ(runs.size(), 3u * 12 * 2);
  EXPECT_EQ(runs[0].treatment, "sc-j1");
  EXPECT_EQ(runs[0].config.scenario().robot().worm().joints(), 1);
  EXPECT_EQ(runs[0].config.seed(), 1u);
  EXPECT_EQ(runs[1].config.seed(), 2u);
  EXPECT_EQ(runs[1].dir, fs::path("out") / "sc-j1" / "seed_2");
  EXPECT_EQ(runs[23].treatment, "sc-j12");
  EXPECT_EQ(runs[23].config.scenario().robot().worm().joints(), 12);
  EXPECT_EQ(runs[24].treatment, "ic-j1");
  EXPECT_EQ(runs[24].config.scenario().controller().network().mapping(),
            v1::NetworkControllerConfig::IC);
  for (const auto& r : runs)
    EXPECT_EQ(r.config.generations(), 7);
}

TEST(StudyPlan, ErrorsNameThePlanAndTheTreatment) {
  const fs::path dir = test::scratch_dir("study-plan-errors");
  std::ofstream(dir / "a.yaml") << "generations: 3\n";
  std::ofstream(dir / "twice.plan.yaml")
      << "treatments:\n  - {name: x, config: a.yaml}\n  - {name: x, config: a.yaml}\n";
  EXPECT_THROW(plan_study(dir / "twice.plan.yaml", {}, "out", nullptr), ConfigError);
  std::ofstream(dir / "bad.plan.yaml")
      << "treatments:\n  - {name: y, config: a.yaml, set: [ga.nonsense=1]}\n";
  try {
    plan_study(dir / "bad.plan.yaml", {}, "out", nullptr);
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("treatment y"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nonsense"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "empty.plan.yaml") << "name: nothing\n";
  EXPECT_THROW(plan_study(dir / "empty.plan.yaml", {}, "out", nullptr), ConfigError);
  std::ofstream(dir / "slash.plan.yaml") << "treatments:\n  - {name: a/b, config: a.yaml}\n";
  EXPECT_THROW(plan_study(dir / "slash.plan.yaml", {}, "out", nullptr), ConfigError);
}

}  // namespace
}  // namespace sinew::master
