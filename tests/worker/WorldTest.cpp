// The per-evaluation world: body orientation, the servo law that turns DMM
// commands into joint motion, and touch sensors.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "sinew/worker/Simulation.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::scenario_from_yaml;

// Two capsules floating in zero gravity, joined end to end by a universal
// joint: nothing resists the motors but inertia.
const char* const kFloating = R"(
scenario:
  duration: 1
  physics: {gravity: 0}
  robot:
    description:
      torso: a
      bodies:
        - {name: a, shape: capsule, size: {x: 0.02, z: 0.1}, mass: 0.2, position: {z: 1}}
        - {name: b, shape: capsule, size: {x: 0.02, z: 0.1}, mass: 0.2, position: {z: 0.86}}
      joints:
        - {name: j, parent: a, child: b, anchor: {z: 0.93}, axis1: {y: 1}, axis2: {x: 1},
           lo1: -0.5, hi1: 0.8, lo2: -0.3, hi2: 0.4, max_force: 1, max_speed: 5}
)";

// One muscle group whose node 0 pulls with strength `alpha` at angle
// `theta` for every input (a very wide Gaussian); the other nodes are slack.
v1::Genome one_node(double alpha, double theta) {
  v1::Genome g;
  for (int node = 0; node < 4; ++node) {
    g.add_genes(0.0);                      // mu
    g.add_genes(100.0);                    // sigma2: flat over [-1, 1]
    g.add_genes(node == 0 ? alpha : 0.0);  // alpha
    g.add_genes(theta);
  }
  return g;
}

struct Outcome {
  v1::Result result;
  EvaluationTrace trace;
};

Outcome simulate(const char* yaml, const v1::Genome& g) {
  const auto scenario = scenario_from_yaml(yaml);
  Outcome r;
  EvaluationOptions options;
  options.trace = &r.trace;
  r.result = evaluate(*compile(scenario), g, 1, options);
  return r;
}

// Commands of +-1 and beyond reach the stops; 0 is the middle of the range.
TEST(Servo, SaturatedCommandsDriveEachAxisToItsStop) {
  const Outcome up = simulate(kFloating, one_node(2.0, 0.0));  // axis 1 command 2 -> +1
  ASSERT_EQ(up.result.outcome(), v1::OUTCOME_OK) << up.result.error();
  const auto& t = up.trace;
  EXPECT_EQ(t.target[0], 0.8);
  EXPECT_DOUBLE_EQ(t.target[1], 0.05);  // axis 2 command 0: (-0.3 + 0.4) / 2
  EXPECT_NEAR(t.angle[t.angle.size() - 2], 0.8, 0.01);
  EXPECT_NEAR(t.angle.back(), 0.05, 0.01);

  const Outcome down = simulate(kFloating, one_node(2.0, std::numbers::pi));  // axis 1 -> -1
  EXPECT_EQ(down.trace.target[0], -0.5);
  EXPECT_NEAR(down.trace.angle[down.trace.angle.size() - 2], -0.5, 0.01);

  const Outcome side = simulate(kFloating, one_node(2.0, std::numbers::pi / 2));  // axis 2 -> +1
  EXPECT_DOUBLE_EQ(side.trace.target[1], 0.4);
  EXPECT_NEAR(side.trace.angle.back(), 0.4, 0.01);
}

TEST(Servo, HalfACommandGoesHalfWayAndSpeedIsLimited) {
  const Outcome half = simulate(kFloating, one_node(0.5, 0.0));  // command 0.5 -> 3/4 of the range
  const double expected = -0.5 + 0.75 * 1.3;
  EXPECT_NEAR(half.trace.target[0], expected, 1e-3);  // the Gaussian is not quite flat
  EXPECT_NEAR(half.trace.angle[half.trace.angle.size() - 2], half.trace.target[0], 0.01);
  // From 0 to 0.8 rad at most 5 rad/s: not there after 0.1 s (20 steps).
  const Outcome up = simulate(kFloating, one_node(2.0, 0.0));
  const double after_tenth = up.trace.angle[20 * 2];
  EXPECT_LT(after_tenth, 0.5 + 1e-9);
  EXPECT_GT(after_tenth, 0.3);
}

// Any pair of non-parallel axes builds without ODE complaining (it does when
// one axis is set parallel to the other's current value) and servos both
// axes to their targets.
TEST(Builder, UniversalAxesInAnyOrientation) {
  const char* const axes[][2] = {{"{y: 1}", "{x: 1}"},  {"{x: 1}", "{y: 1}"},
                                 {"{x: 1}", "{y: -1}"}, {"{z: 1}", "{x: 1}"},
                                 {"{y: 1}", "{z: 1}"},  {"{x: 1, y: 1}", "{x: -1, y: 1, z: 0.5}"}};
  const long before = physics_warnings();
  for (const auto& pair : axes) {
    std::string yaml = kFloating;
    yaml.replace(yaml.find("axis1: {y: 1}") + 7, 6, pair[0]);
    yaml.replace(yaml.find("axis2: {x: 1}") + 7, 6, pair[1]);
    const Outcome r = simulate(yaml.c_str(), one_node(2.0, std::numbers::pi / 4));
    ASSERT_EQ(r.result.outcome(), v1::OUTCOME_OK) << pair[0] << " " << pair[1];
    EXPECT_NEAR(r.trace.angle[r.trace.angle.size() - 2], 0.8, 0.02) << pair[0] << " " << pair[1];
    EXPECT_NEAR(r.trace.angle.back(), 0.4, 0.02) << pair[0] << " " << pair[1];
  }
  EXPECT_EQ(physics_warnings(), before);
}

// z_axis turns a body: two capsules laid along x rest on their sides.
TEST(Builder, ZAxisLaysCapsulesDown) {
  const char* const kLog = R"(
scenario:
  duration: 1
  robot:
    description:
      torso: a
      bodies:
        - {name: a, shape: capsule, size: {x: 0.02, z: 0.1}, mass: 0.2, position: {x: 0, z: 0.03},
           z_axis: {x: 1}, touch_sensor: true}
        - {name: b, shape: capsule, size: {x: 0.02, z: 0.1}, mass: 0.2, position: {x: 0.15, z: 0.03},
           z_axis: {x: 1}, touch_sensor: true}
      joints:
        - {name: j, parent: a, child: b, anchor: {x: 0.075, z: 0.03}, axis1: {y: 1}, axis2: {z: 1}}
)";
  const Outcome r = simulate(kLog, one_node(0.0, 0.0));
  ASSERT_EQ(r.result.outcome(), v1::OUTCOME_OK) << r.result.error();
  // Lying down the centre rests one radius up (less the 1 mm surface layer);
  // standing up it would be 0.07 m up.
  EXPECT_NEAR(metric(r.result, "final_torso_z"), 0.02, 0.0015);
  EXPECT_NEAR(r.trace.torso_up.back(), 0.0, 1e-3);  // local z is horizontal
  EXPECT_EQ(physics_warnings(), 0);
  // Both touch the ground once they have dropped the 1 cm.
  EXPECT_EQ(r.trace.touch[0], 0);
  EXPECT_EQ(r.trace.touch[r.trace.touch.size() - 2], 1);
  EXPECT_EQ(r.trace.touch.back(), 1);
}

}  // namespace
}  // namespace sinew::worker
