// An individual's trials combine into one result: means, and the first
// trial that went wrong.

#include <gtest/gtest.h>

#include <vector>

#include "sinew/common/Results.hpp"

namespace sinew {
namespace {

v1::Result trial(double fitness, double height, v1::Outcome outcome = v1::OUTCOME_OK,
                 const std::string& error = "") {
  v1::Result r;
  r.mutable_id()->set_individual(4);
  r.set_fitness(fitness);
  r.set_outcome(outcome);
  r.set_error(error);
  auto* m = r.add_metrics();
  m->set_name("mean_torso_height");
  m->set_value(height);
  return r;
}

TEST(Trials, FitnessAndMetricsAreMeansInTrialOrder) {
  const std::vector<v1::Result> t{trial(0.1, 0.2), trial(0.2, 0.4), trial(0.6, 0.3)};
  const v1::Result r = combine_trials(t);
  EXPECT_EQ(r.fitness(), (0.1 + 0.2 + 0.6) / 3);
  ASSERT_EQ(r.metrics_size(), 1);
  EXPECT_EQ(r.metrics(0).name(), "mean_torso_height");
  EXPECT_EQ(r.metrics(0).value(), (0.2 + 0.4 + 0.3) / 3);
  EXPECT_EQ(r.outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(r.id().individual(), 4u);
}

TEST(Trials, TheFirstTrialThatWentWrongGivesTheOutcome) {
  const std::vector<v1::Result> t{trial(0.5, 0.1), trial(0.0, 0.1, v1::OUTCOME_UNSTABLE, "blew up"),
                                  trial(0.0, 0.1, v1::OUTCOME_FAILED, "gave up")};
  const v1::Result r = combine_trials(t);
  EXPECT_EQ(r.outcome(), v1::OUTCOME_UNSTABLE);
  EXPECT_EQ(r.error(), "blew up");
  EXPECT_EQ(r.fitness(), 0.5 / 3);
}

TEST(Trials, OneTrialIsItselfAndNoneIsEmpty) {
  const std::vector<v1::Result> one{trial(0.7, 0.2)};
  EXPECT_EQ(combine_trials(one).SerializeAsString(), one[0].SerializeAsString());
  EXPECT_EQ(combine_trials({}).ByteSizeLong(), 0u);
}

}  // namespace
}  // namespace sinew
