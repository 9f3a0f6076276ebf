// Which config a checkpoint belongs to (config_identity, belongs_to): only
// what differs from the defaults counts, so a config.yaml written before a
// key existed still belongs to its run's checkpoints.

#include <gtest/gtest.h>

#include "sinew/common/Config.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/v1/checkpoint.pb.h"

namespace sinew::master {
namespace {

v1::ExperimentConfig config(const std::string& yaml) {
  return parse_experiment(yaml, "t.yaml", {});
}

TEST(ConfigIdentity, AValueWrittenOutAtItsDefaultIsTheSameConfig) {
  // parse_experiment writes every default out; clearing one of them is what
  // a config.yaml saved before that key existed looks like once read back.
  const v1::ExperimentConfig full = config("ga: {population: 20}\n");
  ASSERT_TRUE(full.ga().has_tournament_size());
  v1::ExperimentConfig without = full;
  without.mutable_ga()->clear_tournament_size();
  EXPECT_EQ(config_identity(full), config_identity(without));
  EXPECT_NE(message_to_yaml(full), message_to_yaml(without));
}

TEST(ConfigIdentity, AnyValueOtherThanTheDefaultIsAnotherConfig) {
  const v1::ExperimentConfig a = config("ga: {population: 20}\n");
  v1::ExperimentConfig b = a;
  b.mutable_ga()->set_tournament_size(a.ga().tournament_size() + 1);
  EXPECT_NE(config_identity(a), config_identity(b));
  v1::ExperimentConfig c = a;
  c.set_seed(a.seed() + 1);
  EXPECT_NE(config_identity(a), config_identity(c));
  // -0.0 is not the default 0.0, though they compare equal.
  v1::ExperimentConfig d = a;
  v1::ExperimentConfig e = a;
  d.mutable_scenario()->mutable_water()->mutable_flow()->set_from_deg(0.0);
  e.mutable_scenario()->mutable_water()->mutable_flow()->set_from_deg(-0.0);
  EXPECT_NE(config_identity(d), config_identity(e));
}

TEST(ConfigIdentity, GenerationsDoNotCount) {
  const v1::ExperimentConfig a = config("generations: 5\nga: {population: 20}\n");
  v1::ExperimentConfig b = a;
  b.set_generations(50);
  EXPECT_EQ(config_identity(a), config_identity(b));
}

TEST(ConfigIdentity, WhichAlgorithmAndTaskAreSetStillCounts) {
  // A sub-message's presence chooses (the algorithm, its vocabulary, the
  // task): it stays in the identity even when all its values are defaults.
  const std::string xor_task = "scenario: {task: {kind: xor}}\n";
  const v1::ExperimentConfig multineat = config(xor_task + "neat: {multineat: {}}\n");
  const v1::ExperimentConfig stanley = config(xor_task + "neat: {stanley: {}}\n");
  EXPECT_NE(config_identity(multineat), config_identity(stanley));
  const v1::ExperimentConfig ga = config("ga: {}\n");
  const v1::ExperimentConfig task = config(xor_task);
  EXPECT_NE(config_identity(ga), config_identity(task));
}

TEST(ConfigIdentity, CheckpointsWrittenBeforeItStillBelong) {
  const v1::ExperimentConfig a = config("generations: 5\nga: {population: 20}\n");
  v1::RunCheckpoint cp;
  cp.set_config_hash(config_identity(a));
  EXPECT_TRUE(belongs_to(cp, a));
  v1::ExperimentConfig every_value = a;
  every_value.clear_generations();
  cp.set_config_hash(fnv1a(message_to_yaml(every_value)));  // the earlier hash
  EXPECT_TRUE(belongs_to(cp, a));
  cp.set_config_hash(cp.config_hash() + 1);
  EXPECT_FALSE(belongs_to(cp, a));
}

TEST(ClearDefaults, UndoesMaterializeDefaultsButKeepsTheChoices) {
  v1::ExperimentConfig a = config("scenario: {task: {kind: xor}}\nneat: {population: 30}\n");
  clear_defaults(a);
  EXPECT_TRUE(a.has_neat());
  EXPECT_TRUE(a.neat().has_population());  // 30 is not the default
  EXPECT_FALSE(a.has_seed());
  EXPECT_EQ(a.neat().vocabulary_case(), v1::NeatConfig::kMultineat);
}

}  // namespace
}  // namespace sinew::master
