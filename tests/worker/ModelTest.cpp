// compile(): robot descriptions written inline as config, and the mistakes
// it must reject before ODE could abort on them.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sinew/common/Error.hpp"
#include "sinew/worker/Simulation.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::scenario_from_yaml;
using ::testing::HasSubstr;

// A box on two legs: a capsule on a universal hip and a sphere on a hinge.
// Written the way a user adds a robot: config only, no C++.
const char* const kBiped = R"(
scenario:
  duration: 1
  robot:
    description:
      torso: body
      bodies:
        - {name: body, shape: box, size: {x: 0.2, y: 0.1, z: 0.05}, mass: 1, position: {z: 0.151}}
        - name: leg
          shape: capsule
          size: {x: 0.02, z: 0.09}
          mass: 0.2
          position: {x: 0.08, z: 0.0655}
          touch_sensor: true
        - {name: wheel, shape: sphere, size: {x: 0.03}, mass: 0.1, position: {x: -0.08, z: 0.031},
           touch_sensor: true}
      joints:
        - {name: hip, type: universal, parent: body, child: leg, anchor: {x: 0.08, z: 0.13},
           axis1: {y: 1}, axis2: {x: 1}, lo1: -0.5, hi1: 0.5, lo2: -0.3, hi2: 0.3,
           max_force: 2, max_speed: 5}
        - {name: axle, type: hinge, parent: body, child: wheel, anchor: {x: -0.08, z: 0.031},
           axis1: {y: 1}, max_force: 0}
)";

TEST(Builder, CompilesAndSimulatesADescriptionWrittenInConfig) {
  const auto scenario = scenario_from_yaml(kBiped);
  const auto compiled = compile(scenario);
  const ModelInfo info = describe(*compiled);
  EXPECT_EQ(info.bodies, 3);
  EXPECT_EQ(info.joints, 2);
  EXPECT_EQ(info.motor_axes, 3);  // 2 on the universal hip, 1 on the hinge
  EXPECT_EQ(info.touch_sensors, 2);
  EXPECT_EQ(info.muscle_groups, 1);  // universal joints only
  EXPECT_EQ(info.genes, 16);
  EXPECT_EQ(info.steps, 200);

  EvaluationTrace trace;
  EvaluationOptions options;
  options.trace = &trace;
  const v1::Result r = evaluate(*compiled, test::random_genome(scenario, 3), 3, options);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  EXPECT_EQ(metric(r, "simulated_time"), 1.0);
  EXPECT_GT(metric(r, "final_torso_z"), 0.0);
  // The passive hinge (max_force 0) holds no target: the wheel just rolls.
  ASSERT_EQ(trace.target.size(), 200u * 3u);
  EXPECT_EQ(trace.target[2], 0.0);  // a hinge without a muscle group: middle of its range
}

TEST(Builder, RejectsADescriptionThatIsNotCompiled) {
  auto s = scenario_from_yaml("");
  s.mutable_robot()->mutable_quadruped();  // the generator has not run
  try {
    compile(s);
    FAIL() << "compiled a scenario without a description";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenario.robot: needs an explicit description"));
  }
}

std::string compile_error(const v1::ScenarioConfig& s) {
  try {
    compile(s);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Builder, RejectsJointsOdeCannotBuild) {
  const auto base = scenario_from_yaml(kBiped);
  auto joint = [](v1::ScenarioConfig& s) {
    return s.mutable_robot()->mutable_description()->mutable_joints(0);
  };

  auto parallel = base;
  joint(parallel)->mutable_axis2()->set_x(0);
  joint(parallel)->mutable_axis2()->set_y(2);
  EXPECT_THAT(compile_error(parallel),
              HasSubstr("joints[0]: axis1 and axis2 must not be (nearly) parallel"));

  auto zero = base;
  joint(zero)->mutable_axis1()->set_y(0);
  EXPECT_THAT(compile_error(zero), HasSubstr("joints[0].axis1: an axis must be a finite non-zero"));

  auto wide = base;
  joint(wide)->set_lo2(-3.2);
  EXPECT_THAT(compile_error(wide),
              HasSubstr("joints[0].lo2/hi2: limits must lie strictly inside (-pi + 0.05"));

  auto nan = base;
  joint(nan)->set_max_force(std::nan(""));
  EXPECT_THAT(compile_error(nan), HasSubstr("joints[0].max_force: must be a finite number"));

  auto tiny = base;
  tiny.mutable_robot()->mutable_description()->mutable_bodies(2)->mutable_size()->set_x(1e-9);
  EXPECT_THAT(compile_error(tiny), HasSubstr("bodies[2].size: a sphere needs a radius"));
}

TEST(Builder, RejectsScenariosWithoutSomethingToDrive) {
  auto hinges_only = scenario_from_yaml(kBiped);
  hinges_only.mutable_robot()->mutable_description()->mutable_joints(0)->set_type(v1::Joint::HINGE);
  EXPECT_THAT(compile_error(hinges_only), HasSubstr("no 2-DOF joint"));

  auto no_controller = scenario_from_yaml(kBiped);
  no_controller.clear_controller();
  EXPECT_THAT(compile_error(no_controller), HasSubstr("scenario.controller"));
}

}  // namespace
}  // namespace sinew::worker
