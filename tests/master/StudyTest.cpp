// Study plans: every shipped plan loads with every treatment's config, and
// the plan's rules (sweeps, overrides, seeds, names) hold.

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "sinew/common/Error.hpp"
#include "sinew/master/study/Study.hpp"
#include "sinew/v1/checkpoint.pb.h"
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

// A finished run in `dir` whose every generation's best fitness is `best`.
StudyRun finished_run(const fs::path& dir, const std::string& treatment, const std::string& group,
                      int replicate, double best) {
  StudyRun run;
  run.treatment = treatment;
  run.group = group;
  run.replicate = replicate;
  run.config =
      parse_experiment("generations: 2\n", "t.yaml", {{"seed", std::to_string(replicate + 1)}});
  run.dir = dir / treatment / ("seed_" + std::to_string(replicate + 1));
  fs::create_directories(run.dir);
  std::ofstream(run.dir / "config.yaml") << message_to_yaml(run.config);
  v1::RunCheckpoint cp;
  cp.set_generation(1);
  cp.set_config_hash(1);
  std::ofstream(run.dir / "checkpoint.pb", std::ios::binary) << cp.SerializeAsString();
  std::ofstream csv(run.dir / "generations.csv");
  csv << "generation,best_fitness,mean_fitness,best_connections,best_hidden_nodes,"
         "best_mean_torso_height\n";
  for (int g = 0; g < 2; ++g)
    csv << g << "," << best << "," << best / 2 << ",0,0,0.1\n";
  return run;
}

TEST(StudySummary, OneReplicateHasNoIntervalAndNoTest) {
  const fs::path dir = test::scratch_dir("study-summary-one");
  const std::vector<StudyRun> runs = {finished_run(dir, "a", "", 0, 1.0),
                                      finished_run(dir, "b", "", 0, 2.0)};
  const std::string md = write_study_summary(dir, runs);
  EXPECT_NE(md.find("| a | 1 | 1 | n/a |"), std::string::npos) << md;
  EXPECT_EQ(md.find("+-0"), std::string::npos) << md;
  EXPECT_NE(md.find("| a vs b | 1 vs 1 | n/a | n/a | n/a | n/a |"), std::string::npos) << md;
}

TEST(StudySummary, TinySamplesSayTheSmallestPTheyCanReach) {
  const fs::path dir = test::scratch_dir("study-summary-tiny");
  std::vector<StudyRun> runs;
  for (int r = 0; r < 3; ++r) {
    runs.push_back(finished_run(dir, "a", "", r, 1.0 + r));
    runs.push_back(finished_run(dir, "b", "", r, 10.0 + r));
  }
  const std::string md = write_study_summary(dir, runs);
  // All of b above all of a: the most extreme split 3 runs each allow.
  EXPECT_NE(md.find("| a vs b | 3 vs 3 | 0.1 | 1 | 1 | 0.1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("Holm-adjusted over the 1 test"), std::string::npos) << md;
}

TEST(StudySummary, ASweepComparesWithinEachValueAndAdjustsByHolm) {
  const fs::path dir = test::scratch_dir("study-summary-sweep");
  std::vector<StudyRun> runs;
  for (const std::string j : {"j1", "j2"}) {
    for (int r = 0; r < 4; ++r) {
      runs.push_back(finished_run(dir, "sc-" + j, j, r, 1.0 + r));
      runs.push_back(finished_run(dir, "ic-" + j, j, r, 10.0 + r));
    }
  }
  const std::string md = write_study_summary(dir, runs);
  // Two tests (sc vs ic at each joint count), not sc-j1 vs ic-j2 and the rest.
  EXPECT_NE(md.find("between treatments of the same sweep value"), std::string::npos) << md;
  EXPECT_NE(md.find("Holm-adjusted over the 2 tests"), std::string::npos) << md;
  EXPECT_EQ(md.find("sc-j1 vs sc-j2"), std::string::npos) << md;
  EXPECT_EQ(md.find("sc-j1 vs ic-j2"), std::string::npos) << md;
  // R: wilcox.test(1:4, 10:13)$p.value = 0.02857143; p.adjust(c(p, p), "holm") = 0.05714286
  EXPECT_NE(md.find("| sc-j1 vs ic-j1 | 4 vs 4 | 0.0571 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| sc-j2 vs ic-j2 | 4 vs 4 | 0.0571 |"), std::string::npos) << md;
}

}  // namespace
}  // namespace sinew::master
