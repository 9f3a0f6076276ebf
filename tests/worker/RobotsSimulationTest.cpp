// The hexapod and the worm in the simulation: they stand without a
// controller, random DMM genomes move them without blowing up, and a robot
// without self-collision really has no robot-robot contacts.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/worker/Simulation.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::scenario_from_yaml;

// `count` genomes drawn one after another from one Rng(seed) over the
// scenario's gene layout, as a first generation draws them.
std::vector<v1::Genome> genomes(const v1::ScenarioConfig& scenario, std::uint64_t seed, int count) {
  Rng rng(seed);
  const auto layout = gene_layout(scenario);
  std::vector<v1::Genome> out(static_cast<std::size_t>(count));
  for (auto& g : out) {
    for (const GeneSpec& s : layout.genes)
      g.add_genes(s.has_initial ? s.initial : rng.uniform(s.lo, s.hi));
  }
  return out;
}

// With no controller (every target 0 rad) the torso stays at its height and
// level, and every touch sensor reads the ground once the 1 mm drop is over.
void expect_stands(const v1::ScenarioConfig& scenario) {
  const auto model = compile(scenario);
  EvaluationTrace trace;
  EvaluationOptions options;
  options.physics_only = true;
  options.trace = &trace;
  const v1::Result r = evaluate(*model, v1::Genome{}, 1, options);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  const double start = trace.torso_position.front()[2];
  for (std::size_t k = 0; k < trace.time.size(); ++k) {
    ASSERT_NEAR(trace.torso_position[k][2], start, 0.005) << "t " << trace.time[k];
    ASSERT_GT(trace.torso_up[k], 0.999) << "t " << trace.time[k];
  }
  EXPECT_LT(r.fitness(), 0.005);  // quickstep's creep only (docs/physics.md)
  const auto sensors = static_cast<std::size_t>(trace.touch_sensors);
  for (std::size_t k = 20; k < trace.time.size(); ++k) {
    for (std::size_t f = 0; f < sensors; ++f)
      ASSERT_EQ(trace.touch[k * sensors + f], 1) << "sensor " << f << " t " << trace.time[k];
  }
}

struct Survey {
  int unstable = 0;
  int other = 0;  // neither OK nor unstable
  int tipped = 0;
  int moved = 0;  // beyond the standing creep
};

Survey survey(const v1::ScenarioConfig& scenario, int count) {
  const auto model = compile(scenario);
  Survey s;
  std::uint64_t seed = 1;
  for (const auto& g : genomes(scenario, 7, count)) {
    EvaluationTrace trace;
    EvaluationOptions options;
    options.trace = &trace;
    const v1::Result r = evaluate(*model, g, seed++, options);
    if (r.outcome() == v1::OUTCOME_UNSTABLE) {
      ++s.unstable;
      ADD_FAILURE() << r.error();
      continue;
    }
    if (r.outcome() != v1::OUTCOME_OK) {
      ++s.other;
      ADD_FAILURE() << r.error();
      continue;
    }
    if (trace.torso_up.back() < 0.5)
      ++s.tipped;
    if (r.fitness() > 0.005)
      ++s.moved;
  }
  return s;
}

TEST(Hexapod, DescribesTwelveMuscleGroups) {
  const auto model = compile(scenario_from_yaml("scenario: {robot: {hexapod: {}}}"));
  const ModelInfo info = describe(*model);
  EXPECT_EQ(info.bodies, 13);
  EXPECT_EQ(info.joints, 12);
  EXPECT_EQ(info.motor_axes, 24);
  EXPECT_EQ(info.touch_sensors, 6);
  EXPECT_EQ(info.muscle_groups, 12);
  EXPECT_EQ(info.genes, 192);
}

TEST(Hexapod, StandsWithoutAController) {
  expect_stands(scenario_from_yaml("scenario: {robot: {hexapod: {}}}"));
}

TEST(Hexapod, RandomGenomesMoveItWithoutBlowingUpOrTippingOver) {
  // sinew_survey -n 500 at the defaults: 0 unstable, 0 tipped (docs/physics.md).
  const Survey s = survey(scenario_from_yaml("scenario: {robot: {hexapod: {}}}"), 50);
  EXPECT_EQ(s.unstable, 0);
  EXPECT_EQ(s.other, 0);
  EXPECT_EQ(s.tipped, 0);
  EXPECT_GE(s.moved, 45);
}

TEST(Worm, DescribesEveryJointCount) {
  for (int n = 1; n <= 12; ++n) {
    const auto model = compile(
        scenario_from_yaml("scenario: {robot: {worm: {joints: " + std::to_string(n) + "}}}"));
    const ModelInfo info = describe(*model);
    EXPECT_EQ(info.bodies, n + 1);
    EXPECT_EQ(info.joints, n);
    EXPECT_EQ(info.motor_axes, 2 * n);
    EXPECT_EQ(info.touch_sensors, n + 1);
    EXPECT_EQ(info.muscle_groups, n);
    EXPECT_EQ(info.genes, 16 * n);
  }
}

TEST(Worm, LiesStillWithoutAController) {
  for (int n : {1, 6, 12}) {
    SCOPED_TRACE("joints " + std::to_string(n));
    expect_stands(
        scenario_from_yaml("scenario: {robot: {worm: {joints: " + std::to_string(n) + "}}}"));
  }
}

TEST(Worm, RandomGenomesMoveItWithoutBlowingUp) {
  for (int n : {1, 6, 12}) {
    SCOPED_TRACE("joints " + std::to_string(n));
    const Survey s = survey(
        scenario_from_yaml("scenario: {robot: {worm: {joints: " + std::to_string(n) + "}}}"), 50);
    EXPECT_EQ(s.unstable, 0);
    EXPECT_EQ(s.other, 0);
    // A worm curled at +-90 degrees can roll onto its side or back: rare at
    // the defaults (docs/physics.md), so allow a few.
    EXPECT_LE(s.tipped, 5);
    EXPECT_GE(s.moved, 40);
  }
}

// A ball dropped onto a block that is part of the same robot but not joined
// to it: with self-collision it lands on the block, without it falls through
// to the ground. The block carries a passive 2-DOF arm so the DMM has a joint.
std::string drop(bool self_collision) {
  return std::string(R"(
scenario:
  duration: 1
  robot:
    description:
      torso: ball
      self_collision: )") +
         (self_collision ? "true" : "false") + R"(
      bodies:
        - {name: block, shape: box, size: {x: 0.4, y: 0.4, z: 0.1}, mass: 1, position: {z: 0.051}}
        - {name: arm, shape: sphere, size: {x: 0.02}, mass: 0.1, position: {x: 0.25, z: 0.021}}
        - {name: ball, shape: sphere, size: {x: 0.05}, mass: 0.5, position: {z: 0.3},
           touch_sensor: true}
      joints:
        - {name: shoulder, type: universal, parent: block, child: arm, anchor: {x: 0.25, z: 0.021},
           axis1: {y: 1}, axis2: {x: 1}, max_force: 0}
)";
}

TEST(SelfCollision, FalseDropsContactsBetweenRobotBodiesButKeepsTheGround) {
  EvaluationOptions options;
  options.physics_only = true;
  EvaluationTrace with_trace;
  options.trace = &with_trace;
  const v1::Result with =
      evaluate(*compile(scenario_from_yaml(drop(true))), v1::Genome{}, 1, options);
  EvaluationTrace without_trace;
  options.trace = &without_trace;
  const v1::Result without =
      evaluate(*compile(scenario_from_yaml(drop(false))), v1::Genome{}, 1, options);
  ASSERT_EQ(with.outcome(), v1::OUTCOME_OK) << with.error();
  ASSERT_EQ(without.outcome(), v1::OUTCOME_OK) << without.error();
  // On the block: block top 0.101 m + radius 0.05 m. Through it: on the ground.
  EXPECT_NEAR(metric(with, "final_torso_z"), 0.151, 0.003);
  EXPECT_NEAR(metric(without, "final_torso_z"), 0.05, 0.003);
  EXPECT_EQ(with_trace.touch.back(), 0);  // the ball's sensor: resting on the block
  EXPECT_EQ(without_trace.touch.back(), 1);
  // Both robots keep their ground contacts (block and arm).
  EXPECT_GT(with_trace.contacts.back(), 0);
  EXPECT_GT(without_trace.contacts.back(), 0);
}

}  // namespace
}  // namespace sinew::worker
