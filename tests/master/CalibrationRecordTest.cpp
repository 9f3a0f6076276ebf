// The calibration task of a run and its record in calibration.json
// (master/Calibration.hpp; the rules are the Ledger's, the exchange the
// Dispatcher's).
#include <gtest/gtest.h>

#include <fstream>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/dispatch/Ledger.hpp"
#include "sinew/master/run/Calibration.hpp"
#include "support/TestPaths.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

v1::ExperimentConfig quickstart(std::uint64_t seed) {
  v1::ExperimentConfig c = load_experiment(test::quickstart());
  c.set_seed(seed);
  return c;
}

TEST(CalibrationRecord, TheTaskDependsOnTheSeedAndScenarioNotOnGenerations) {
  const v1::Task a = calibration_task(quickstart(1));
  v1::ExperimentConfig longer = quickstart(1);
  longer.set_generations(1000);
  EXPECT_EQ(calibration_task_hash(a), calibration_task_hash(calibration_task(longer)));
  EXPECT_NE(calibration_task_hash(a), calibration_task_hash(calibration_task(quickstart(2))));
  EXPECT_GT(a.genome().genes_size(), 0);
  EXPECT_FALSE(a.has_id()) << "the dispatcher names it per session";
  EXPECT_EQ(calibration_task(quickstart(1), 77).scenario_hash(), 77u);
}

TEST(CalibrationRecord, ReferencesRoundTripBitForBitAndStaleOnesAreIgnored) {
  const fs::path dir = test::scratch_dir("calibration-record");
  const fs::path file = dir / "calibration.json";
  const std::vector<v1::Task> tasks = {calibration_task(quickstart(1))};
  auto none = read_calibration(file, tasks);
  ASSERT_EQ(none.size(), 1u);
  EXPECT_FALSE(none[0].has_result());
  EXPECT_EQ(none[0].task_hash(), calibration_task_hash(tasks[0]));

  v1::CalibrationReference r = none[0];
  v1::Result* result = r.mutable_result();
  result->set_outcome(v1::OUTCOME_OK);
  result->set_fitness(0.1 + 0.2);  // not a short decimal
  auto* m = result->add_metrics();
  m->set_name("distance");
  m->set_value(-1.0 / 3.0);
  r.set_worker_id("w");
  write_calibration(file, {r});
  const auto back = read_calibration(file, tasks);
  ASSERT_TRUE(back[0].has_result());
  EXPECT_TRUE(Ledger::same_result(back[0].result(), r.result()));
  EXPECT_EQ(back[0].worker_id(), "w");
  // Another config's task: the record is not its reference.
  const auto other = read_calibration(file, {calibration_task(quickstart(5))});
  EXPECT_FALSE(other[0].has_result());

  std::ofstream(file) << "{ not json";
  EXPECT_THROW(read_calibration(file, tasks), Error);
}

}  // namespace
}  // namespace sinew::master
