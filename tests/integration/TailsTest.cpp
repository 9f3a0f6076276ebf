// `sinew tails` (the dissertation's section 5.3.7) on real hopper runs:
// one row per individual of each run's final generation, read back against
// the runs' checkpoints, the top 10% marked, and what it refuses.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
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

// A 2-generation run of a chapter 5 treatment: population 20, 0.3 s.
Finished hopper_run(const std::string& treatment, const fs::path& out, int seed) {
  return run_program(
      {sinew(), "run",
       (source_dir() / "configs" / "chapter5" / ("hopper_" + treatment + ".yaml")).string(),
       "--generations", "2", "--seed", std::to_string(seed), "--set", "ga.population=20", "--set",
       "scenario.duration=0.3", "--workers", "1", "--out", out.string(), "--quiet"});
}

TEST(Tails, FinalGenerationsOfAStudyTreatmentReadBackAgainstTheirCheckpoints) {
  const fs::path dir = scratch_dir("tails");
  for (int seed : {1, 2}) {
    const auto r =
        hopper_run("evolved_tail", dir / "evolved-tail" / ("seed_" + std::to_string(seed)), seed);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto t = run_program({sinew(), "tails", (dir / "evolved-tail").string()});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_THAT(t.out, HasSubstr("| individuals | 4 | 36 |"));
  EXPECT_THAT(t.out, HasSubstr("Spearman"));
  const auto rows = read_csv_rows(dir / "evolved-tail" / "tails.csv");
  ASSERT_EQ(rows.size(), 40u);
  int top = 0;
  double lowest_top = 1e300, highest_rest = -1e300;
  for (const auto& row : rows) {
    const auto c = read_run_checkpoint(dir / "evolved-tail" / row.at("run"));
    const int i = std::stoi(row.at("individual"));
    const auto& genes = c.population(i).genes();
    EXPECT_EQ(std::stoi(row.at("generation")), 1);
    EXPECT_EQ(std::stod(row.at("fitness")), c.fitness(i));
    EXPECT_EQ(std::stod(row.at("leg_frequency_hz")), genes.Get(0));
    EXPECT_EQ(std::stod(row.at("tail_frequency_hz")), genes.Get(12));
    EXPECT_EQ(std::stod(row.at("tail_length_body_lengths")), genes.Get(14));
    const double m = genes.Get(15);
    EXPECT_DOUBLE_EQ(std::stod(row.at("tail_mass_share")), m / (1 + m));
    // Default body: 0.13 m, 0.1 kg, tail radius 4 mm.
    const double l = genes.Get(14) * 0.13;
    EXPECT_NEAR(std::stod(row.at("tail_inertia_kg_m2")), m * 0.1 * (0.004 * 0.004 / 4 + l * l / 3),
                1e-15);
    const double f = std::stod(row.at("fitness"));
    if (row.at("top") == "1") {
      ++top;
      lowest_top = std::min(lowest_top, f);
    } else {
      highest_rest = std::max(highest_rest, f);
    }
  }
  EXPECT_EQ(top, 4) << "10% of 40";
  EXPECT_GE(lowest_top, highest_rest);

  const auto half = run_program({sinew(), "tails", (dir / "evolved-tail").string(), "--top", "0.5",
                                 "-o", (dir / "half.csv").string()});
  ASSERT_EQ(half.exit_code, 0) << half.err;
  EXPECT_THAT(half.out, HasSubstr("| individuals | 20 | 20 |"));
}

TEST(Tails, RefusesRunsWithoutADrivenTailMixedTreatmentsAndBadInput) {
  const fs::path dir = scratch_dir("tails-refused");
  ASSERT_EQ(hopper_run("no_tail", dir / "no-tail", 1).exit_code, 0);
  ASSERT_EQ(hopper_run("actuated_tail", dir / "mixed" / "a", 1).exit_code, 0);
  ASSERT_EQ(hopper_run("evolved_tail", dir / "mixed" / "b", 1).exit_code, 0);
  const auto expect_refused = [](const std::vector<std::string>& args, const std::string& says) {
    const auto r = run_program(args);
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_THAT(r.err, HasSubstr(says));
  };
  expect_refused({sinew(), "tails", (dir / "no-tail").string()}, "has no driven tail");
  expect_refused({sinew(), "tails", (dir / "mixed").string()}, "two treatments");
  fs::create_directories(dir / "empty");
  expect_refused({sinew(), "tails", (dir / "empty").string()}, "no run directory");
  expect_refused({sinew(), "tails", (dir / "nowhere").string()}, "not a directory");
  expect_refused({sinew(), "tails", (dir / "mixed" / "a").string(), "--top", "0"}, "--top");
  expect_refused({sinew(), "tails", (dir / "mixed" / "a").string(), "--top", "1.5"}, "--top");
  EXPECT_FALSE(fs::exists(dir / "no-tail" / "tails.csv")) << "nothing written when refused";
}

}  // namespace
}  // namespace sinew::test
