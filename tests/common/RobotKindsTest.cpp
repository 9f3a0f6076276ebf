// The robot table (common/robots/Robot.hpp): one row per member of the
// robot oneof, and what compile_scenario, check_scenario and gene_layout
// make of the rows.

#include <gmock/gmock.h>
#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/robots/Amphibian.hpp"
#include "sinew/common/robots/Quadruped.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew {
namespace {

using ::testing::HasSubstr;

std::string config_error(const std::string& yaml) {
  try {
    parse_experiment(yaml, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RobotKinds, OneRowPerMemberOfTheRobotOneofInFieldOrder) {
  const auto* oneof = v1::RobotConfig::descriptor()->FindOneofByName("kind");
  ASSERT_NE(oneof, nullptr);
  ASSERT_EQ(robot_kinds().size(), static_cast<std::size_t>(oneof->field_count()));
  std::set<int> kinds;
  for (int i = 0; i < oneof->field_count(); ++i) {
    const RobotKind& row = *robot_kinds()[static_cast<std::size_t>(i)];
    EXPECT_EQ(static_cast<int>(row.kind), oneof->field(i)->number());
    EXPECT_EQ(row.key, oneof->field(i)->name());
    EXPECT_TRUE(kinds.insert(row.kind).second) << row.key;
    // A robot is made from parameters, shaped by its genome, or described.
    const int ways = (row.describe != nullptr) + (row.genome_shape != nullptr) +
                     (row.kind == v1::RobotConfig::kDescription);
    EXPECT_EQ(ways, 1) << row.key;
    // A genome-shaped robot has a genome of its own.
    EXPECT_EQ(row.genome_shape != nullptr, row.gene_layout != nullptr) << row.key;
  }
}

TEST(RobotKinds, FindsTheRowOfTheSetMember) {
  v1::RobotConfig robot;
  EXPECT_EQ(find_robot_kind(robot), nullptr);
  robot.mutable_worm();
  ASSERT_NE(find_robot_kind(robot), nullptr);
  EXPECT_STREQ(find_robot_kind(robot)->key, "worm");
  robot.mutable_amphibian();
  EXPECT_EQ(find_robot_kind(robot)->kind, v1::RobotConfig::kAmphibian);
}

TEST(RobotKinds, CompileScenarioWritesTheRowsDescription) {
  v1::ScenarioConfig s;
  s.mutable_robot()->mutable_quadruped();
  const v1::ScenarioConfig out = compile_scenario(s);
  ASSERT_TRUE(out.robot().has_description());
  EXPECT_EQ(out.robot().description().SerializeAsString(),
            make_quadruped(s.robot().quadruped()).SerializeAsString());
  // A robot shaped by its genome stays as configured.
  s.mutable_robot()->mutable_amphibian();
  EXPECT_TRUE(compile_scenario(s).robot().has_amphibian());
}

TEST(RobotKinds, MessagesNameTheRowsThatFit) {
  EXPECT_EQ(robot_names([](const RobotKind& k) { return k.sinusoid; }, "and"),
            "the hopper and the amphibian");
  EXPECT_EQ(robot_keys([](const RobotKind& k) { return k.sinusoid; }),
            "scenario.robot.hopper, scenario.robot.amphibian");
  EXPECT_THAT(config_error("scenario: {robot: {hopper: {}}, controller: {dmm: {}}}"),
              HasSubstr("scenario.controller: the hopper and the amphibian are driven by the "
                        "sinusoid controller (scenario.controller.sinusoid)"));
  EXPECT_THAT(config_error("scenario: {robot: {worm: {}}, controller: {sinusoid: {}}}"),
              HasSubstr("scenario.controller.sinusoid: drives the hopper or the amphibian only "
                        "(scenario.robot.hopper, scenario.robot.amphibian)"));
  EXPECT_THAT(config_error("scenario: {medium: both}"),
              HasSubstr("scenario.medium: both needs the amphibian (scenario.robot.amphibian), "
                        "whose genome has a controller for each medium"));
}

TEST(RobotKinds, TheAmphibiansRowHoldsItsGenomeAndMetrics) {
  v1::ScenarioConfig s;
  s.mutable_robot()->mutable_amphibian();
  s.mutable_controller()->mutable_sinusoid();
  EXPECT_EQ(gene_layout(s).genes.size(), static_cast<std::size_t>(kAmphibianGenes));
  EXPECT_EQ(find_robot_kind(s.robot())->body_genes, kAmphibianBodyGenes);
  EXPECT_EQ(individual_metrics(s), (std::vector<std::string>{"land_distance", "water_distance"}));
  v1::ScenarioConfig quadruped;
  quadruped.mutable_robot()->mutable_quadruped();
  EXPECT_EQ(individual_metrics(quadruped), std::vector<std::string>{"distance"});
  EXPECT_EQ(individual_metrics(v1::ScenarioConfig{}), std::vector<std::string>{"distance"});
}

}  // namespace
}  // namespace sinew
