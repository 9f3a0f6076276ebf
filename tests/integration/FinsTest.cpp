// `sinew fins` (the dissertation's section 4.3) on real amphibian runs of
// the three treatments: one row per individual of each run's final
// generation, read back against the runs' checkpoints, one champion per run,
// the summary's findings, and what it refuses.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "support/Process.hpp"
#include "support/RunFiles.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A 2-generation run of a chapter 4 treatment: population 10, 0.5 s.
Finished amphibian_run(const std::string& treatment, const fs::path& out, int seed) {
  return run_program(
      {sinew(), "run", (source_dir() / "configs" / "chapter4" / (treatment + ".yaml")).string(),
       "--generations", "2", "--seed", std::to_string(seed), "--set", "ga.population=10", "--set",
       "scenario.duration=0.5", "--workers", "1", "--out", out.string(), "--quiet"});
}

TEST(Fins, AStudysFinalGenerationsReadBackAgainstTheirCheckpoints) {
  const fs::path dir = scratch_dir("fins");
  for (const char* treatment : {"land", "water", "both"}) {
    for (int seed : {1, 2}) {
      const auto r =
          amphibian_run(treatment, dir / treatment / ("seed_" + std::to_string(seed)), seed);
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }
  const auto f = run_program({sinew(), "fins", dir.string()});
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_THAT(f.out, HasSubstr("| runs | 2 | 2 | 2 |"));
  EXPECT_THAT(f.out, HasSubstr("| water fins' height, share of land fins' | 29% | "));
  EXPECT_THAT(f.out, HasSubstr("paired t(1) = "));
  EXPECT_THAT(f.out, HasSubstr("treatment 3's amphibious runs (terr and aqua at least 0.50)"));
  const auto none = run_program(
      {sinew(), "fins", dir.string(), "--amphibious", "1", "-o", (dir / "x.csv").string()});
  ASSERT_EQ(none.exit_code, 0) << none.err;
  EXPECT_THAT(none.out, HasSubstr("at least 1.00)"));
  EXPECT_THAT(f.out, HasSubstr("wrote " + (dir / "fins.csv").string() + " (60 individuals)"));

  const auto rows = read_csv_rows(dir / "fins.csv");
  ASSERT_EQ(rows.size(), 60u);
  std::map<std::string, int> champions;
  std::map<std::string, double> best;
  for (const auto& row : rows) {
    const fs::path run = dir / row.at("run");
    const auto c = read_run_checkpoint(run);
    const int i = std::stoi(row.at("individual"));
    const auto& genes = c.population(i).genes();
    EXPECT_EQ(row.at("medium"), run.parent_path().filename().string());
    EXPECT_EQ(std::stoi(row.at("generation")), 1);
    EXPECT_EQ(std::stod(row.at("fitness")), c.fitness(i));
    EXPECT_EQ(std::stod(row.at("fin_height_m")), genes.Get(0));
    EXPECT_EQ(std::stod(row.at("fin_width_m")), genes.Get(1));
    EXPECT_DOUBLE_EQ(std::stod(row.at("fin_area_m2")), genes.Get(0) * genes.Get(1));
    EXPECT_EQ(std::stod(row.at("body_width_m")), genes.Get(2));
    EXPECT_EQ(std::stod(row.at("land_frequency_hz")), genes.Get(5));
    EXPECT_EQ(std::stod(row.at("water_frequency_hz")), genes.Get(8));
    EXPECT_EQ(std::stod(row.at("water_low_deg")), genes.Get(10));
    if (row.at("champion") == "1") {
      ++champions[row.at("run")];
      EXPECT_EQ(c.fitness(i), *std::max_element(c.fitness().begin(), c.fitness().end()));
    }
    if (row.at("champion") == "1" && row.at("medium") == "both") {
      // Elitism keeps the run's best: its record's terr and aqua are this genome's.
      const auto metric = [&](const char* name) {
        for (const auto& m : c.best().metrics()) {
          if (m.name() == name)
            return m.value();
        }
        ADD_FAILURE() << "no " << name << " in the best record of " << run;
        return -1.0;
      };
      EXPECT_EQ(std::stod(row.at("terr")), metric("terr"));
      EXPECT_EQ(std::stod(row.at("aqua")), metric("aqua"));
    } else {
      EXPECT_EQ(row.at("terr"), "") << row.at("run") << " " << i;
      EXPECT_EQ(row.at("aqua"), "");
    }
  }
  EXPECT_EQ(champions.size(), 6u);
  for (const auto& [run, n] : champions)
    EXPECT_EQ(n, 1) << run;

  // One treatment's directory, and a CSV elsewhere.
  const auto water =
      run_program({sinew(), "fins", (dir / "water").string(), "-o", (dir / "water.csv").string()});
  ASSERT_EQ(water.exit_code, 0) << water.err;
  EXPECT_THAT(water.out, HasSubstr("| runs | 0 | 2 | 0 |"));
  EXPECT_THAT(water.out, HasSubstr("needs at least 1 land runs"));
  EXPECT_EQ(read_csv_rows(dir / "water.csv").size(), 20u);
}

TEST(Fins, RefusesOtherRobotsRunsWithoutCheckpointsAndBadInput) {
  const fs::path dir = scratch_dir("fins-refused");
  const auto hopper = run_program(
      {sinew(), "run", (source_dir() / "configs" / "chapter5" / "hopper_no_tail.yaml").string(),
       "--generations", "1", "--set", "ga.population=4", "--set", "scenario.duration=0.2",
       "--workers", "1", "--out", (dir / "hopper").string(), "--quiet"});
  ASSERT_EQ(hopper.exit_code, 0) << hopper.err;
  const auto expect_refused = [](const std::vector<std::string>& args, int code,
                                 const std::string& says) {
    const auto r = run_program(args);
    EXPECT_EQ(r.exit_code, code) << r.out << r.err;
    EXPECT_THAT(r.err, HasSubstr(says));
  };
  expect_refused({sinew(), "fins", (dir / "hopper").string()}, 2, "not an amphibian run");

  ASSERT_EQ(amphibian_run("land", dir / "land", 1).exit_code, 0);
  fs::create_directories(dir / "unstarted");
  fs::copy_file(dir / "land" / "config.yaml", dir / "unstarted" / "config.yaml");
  expect_refused({sinew(), "fins", (dir / "unstarted").string()}, 1, "no checkpoint.pb yet");
  {
    std::ofstream damaged(dir / "unstarted" / "checkpoint.pb", std::ios::binary);
    damaged << "not a checkpoint";
  }
  expect_refused({sinew(), "fins", (dir / "unstarted").string()}, 1, "checkpoint.pb");
  fs::create_directories(dir / "empty");
  expect_refused({sinew(), "fins", (dir / "empty").string()}, 2, "no run directory");
  expect_refused({sinew(), "fins", (dir / "nowhere").string()}, 2, "not a directory");
  expect_refused(
      {sinew(), "fins", (dir / "land").string(), "-o", (dir / "nowhere" / "fins.csv").string()}, 2,
      "cannot write the CSV file");
  expect_refused({sinew(), "fins"}, 2, "dir is required");
  expect_refused({sinew(), "fins", (dir / "land").string(), "--amphibious", "2"}, 2,
                 "--amphibious");
}

}  // namespace
}  // namespace sinew::test
