// The chapter 5 hopper in the simulation: the joint power model (a passive
// joint gives under the body's weight, power 1 holds), the builder's new
// body and joint options, the five treatments standing, reproducible and
// golden, and genomes that do not fit.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sinew/common/robots/Hopper.hpp"
#include "sinew/worker/Simulation.hpp"
#include "support/TestPaths.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::identical;
using test::random_genome;
using test::scenario_from_yaml;

v1::ScenarioConfig hopper(const std::string& treatment, double duration) {
  return scenario_from_yaml(
      "scenario:\n  duration: " + std::to_string(duration) +
      "\n  control_period: 0.01\n  physics: {stepper: exact, stop_fudge: 0.1}\n"
      "  robot: {hopper: {treatment: " +
      treatment + "}}\n  controller: {sinusoid: {}}\n");
}

// Frequency 0 and every phase 0: each servo holds the standing pose.
v1::Genome holding(int genes, const std::vector<double>& power) {
  v1::Genome g;
  for (int i = 0; i < genes; ++i)
    g.add_genes(0.0);
  for (int i = 0; i < 4; ++i)
    g.set_genes(kHipPower + i, power[static_cast<std::size_t>(i)]);
  return g;
}

// The largest |angle| the axis reaches over the trace.
double largest_angle(const EvaluationTrace& t, int axis) {
  double worst = 0.0;
  for (std::size_t k = 0; k < t.time.size(); ++k) {
    const double a =
        t.angle[k * static_cast<std::size_t>(t.motor_axes) + static_cast<std::size_t>(axis)];
    worst = std::max(worst, std::abs(a));
  }
  return worst;
}

// Section 5.2.2: power limits the joint's torque. Holding the standing pose
// under the body's weight (frequency 0, phases 0), hind legs at power 1 stay
// put; at power 0.1 the most loaded joint (the ankle) starts to give; at
// power 0 every hind joint is passive and folds (0.2-0.4 rad in 1 s, the
// torso sinking). Left and right alike. Axes 0-3: left hip, knee, ankle, toe.
TEST(Hopper, PassiveJointFlexesUnderLoadWhilePowerOneHolds) {
  const auto model = compile(hopper("no_tail", 1.0));
  const double powers[3] = {1.0, 0.1, 0.0};
  double bent[3] = {};
  double height[3] = {};
  for (int i = 0; i < 3; ++i) {
    EvaluationTrace trace;
    EvaluationOptions options;
    options.trace = &trace;
    const double p = powers[i];
    const auto r = evaluate(*model, holding(12, {p, p, p, p}), 1, options);
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
    for (int axis = 0; axis < 4; ++axis) {
      bent[i] = std::max(bent[i], largest_angle(trace, axis));
      EXPECT_NEAR(largest_angle(trace, axis), largest_angle(trace, axis + 4), 1e-6)
          << "left and right alike";
    }
    height[i] = metric(r, "final_torso_z");
  }
  EXPECT_LT(bent[0], 0.005) << "power 1 holds";
  EXPECT_GT(bent[1], 0.02) << "power 0.1 gives";
  EXPECT_LT(bent[1], 0.2);
  EXPECT_GT(bent[2], 0.3) << "power 0 is passive";
  EXPECT_GT(height[0] - height[2], 0.005) << "the torso sinks on passive legs";
}

TEST(Hopper, EveryTreatmentStandsWithoutAController) {
  for (const char* t : {"no_tail", "fixed_tail", "actuated_tail", "ghost_tail", "evolved_tail"}) {
    const auto model = compile(hopper(t, 2.0));
    EvaluationTrace trace;
    EvaluationOptions options;
    options.physics_only = true;
    options.trace = &trace;
    const auto r = evaluate(*model, v1::Genome{}, 1, options);
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << t << ": " << r.error();
    const double start = trace.torso_position.front()[2];
    for (std::size_t k = 0; k < trace.time.size(); ++k) {
      ASSERT_NEAR(trace.torso_position[k][2], start, 0.005) << t << " at " << trace.time[k];
      ASSERT_GT(trace.torso_up[k], 0.99) << t << " at " << trace.time[k];
    }
    EXPECT_LT(r.fitness(), 0.005) << t;
  }
}

TEST(Hopper, GenomesThatDoNotFitAreInvalid) {
  const auto model = compile(hopper("evolved_tail", 0.1));
  EXPECT_EQ(describe(*model).genes, 16);
  v1::Genome short_genome = holding(12, {1, 1, 1, 1});
  auto r = evaluate(*model, short_genome, 1);
  EXPECT_EQ(r.outcome(), v1::OUTCOME_INVALID_GENOME);
  EXPECT_NE(r.error().find("needs 16"), std::string::npos) << r.error();
  v1::Genome heavy = holding(16, {1, 1, 1, 1});
  heavy.set_genes(kTailLength, 1.0);
  heavy.set_genes(kTailMass, 0.7);  // above 0.6 body masses
  r = evaluate(*model, heavy, 1);
  EXPECT_EQ(r.outcome(), v1::OUTCOME_INVALID_GENOME);
  EXPECT_NE(r.error().find("gene 15"), std::string::npos) << r.error();
}

// The model is rebuilt per genome: evaluating other shapes in between
// changes nothing, bit for bit.
TEST(Hopper, EvaluationsDependOnlyOnGenomeAndSeed) {
  const auto scenario = hopper("evolved_tail", 0.5);
  const auto model = compile(scenario);
  const auto a = random_genome(scenario, 3);
  const auto first = evaluate(*model, a, 3);
  ASSERT_EQ(first.outcome(), v1::OUTCOME_OK) << first.error();
  for (std::uint64_t s = 4; s < 7; ++s)
    evaluate(*model, random_genome(scenario, s), s);
  EXPECT_TRUE(identical(evaluate(*model, a, 3), first));
}

// Golden values: one fixed genome per treatment, 2 s. Any change to the
// hopper's shape, the builder, the controller or the physics changes them;
// update them only deliberately (Debian 12 x86-64, libode 0.16.2).
struct Golden {
  const char* treatment;
  double fitness;
  double final_x;
  double final_z;
};

TEST(Hopper, GoldenResultPerTreatment) {
  const Golden golden[] = {
      {"no_tail", 0.010004705649727856, 0.012745843204485375, 0.03252349591813293},
      {"fixed_tail", 0.022159890096946511, 0.00059065875726671785, 0.032423793935961918},
      {"actuated_tail", 0.046464486445626743, -0.023713937591413513, 0.03329122393412344},
      {"ghost_tail", 0.012042127998722355, 0.034792676852935585, 0.032145511313860897},
      {"evolved_tail", 0.053395650151506768, -0.030645101297293538, 0.030486918772577237},
  };
  for (const Golden& g : golden) {
    const auto scenario = hopper(g.treatment, 2.0);
    const auto model = compile(scenario);
    const auto r = evaluate(*model, random_genome(scenario, 42), 42);
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << g.treatment << ": " << r.error();
    EXPECT_EQ(r.fitness(), g.fitness) << g.treatment;
    EXPECT_EQ(metric(r, "final_torso_x"), g.final_x) << g.treatment;
    EXPECT_EQ(metric(r, "final_torso_z"), g.final_z) << g.treatment;
  }
}

// The shipped treatment 3 config, run for `duration` s with `stop_fudge`.
v1::ScenarioConfig shipped_actuated_tail(double duration, const std::string& stop_fudge) {
  const auto config =
      load_experiment(test::source_dir() / "configs/chapter5/hopper_actuated_tail.yaml",
                      {parse_override("scenario.duration=" + std::to_string(duration)),
                       parse_override("scenario.physics.stop_fudge=" + stop_fudge)});
  return compile_scenario(config.scenario());
}

// docs/physics.md, "Light limbs": random genome 23 of `sinew_survey` over
// treatment 3 lands with ankle and toe on their stops; as the servo leaves
// them, ODE's full-torque step (fudge factor 1) spins the 0.3 g toe past
// 1,000 rad/s at t = 1.63 s. At the configs' 0.1 it does not, and the toe
// still leaves the stop it was pressed onto: the motor is not held there.
TEST(Hopper, LightToesLeaveTheirStopsWithoutAJump) {
  const auto jumping = shipped_actuated_tail(2.0, "1");
  const auto r1 = evaluate(*compile(jumping), random_genome(jumping, 23), 23);
  EXPECT_EQ(r1.outcome(), v1::OUTCOME_UNSTABLE) << "the case this guards against";
  EXPECT_NE(r1.error().find("spins"), std::string::npos) << r1.error();

  const auto scenario = shipped_actuated_tail(4.0, "0.1");
  EvaluationTrace trace;
  EvaluationOptions options;
  options.trace = &trace;
  const auto r = evaluate(*compile(scenario), random_genome(scenario, 23), 23, options);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  // Axis 3 is the left toe (+-30 degrees); its stop is 0.05 rad beyond.
  const double lo = -30 * std::numbers::pi / 180;
  const auto axes = static_cast<std::size_t>(trace.motor_axes);
  std::size_t on_stop = 0, left_stop = 0;
  for (std::size_t k = 0; k < trace.time.size(); ++k) {
    const double a = trace.angle[k * axes + 3];
    if (on_stop == 0 && a < lo - 0.04)
      on_stop = k;
    if (on_stop > 0 && left_stop == 0 && a > lo + 0.1)
      left_stop = k;
  }
  ASSERT_GT(on_stop, 0u) << "the toe is pressed onto its stop";
  EXPECT_GT(left_stop, on_stop) << "and leaves it again, at t = " << trace.time[on_stop];
}

// Two boxes joined by a universal joint, 10 cm up, falling for 0.5 s: with
// ground_contact false they pass through the ground; mass_offset puts the
// body's centre of mass (what the torso's position reports) off the box's
// centre, in the body frame.
std::string falling(const char* ground_contact, const char* offset) {
  return std::string(R"(
scenario:
  duration: 0.5
  robot:
    description:
      torso: a
      bodies:
        - {name: a, size: {x: 0.1, y: 0.1, z: 0.05}, mass: 1, position: {z: 0.1},
           ground_contact: )") +
         ground_contact + ", mass_offset: " + offset + R"(}
        - {name: b, size: {x: 0.1, y: 0.1, z: 0.05}, mass: 1, position: {x: 0.1, z: 0.1},
           ground_contact: )" +
         ground_contact + R"(}
      joints:
        - {name: j, parent: a, child: b, anchor: {x: 0.05, z: 0.1}, axis1: {y: 1}, axis2: {z: 1}}
  controller: {network: {}}
)";
}

TEST(Hopper, BodiesWithoutGroundContactFallThroughAndMassOffsetMovesTheCentre) {
  EvaluationOptions options;
  options.physics_only = true;
  EvaluationTrace trace;
  options.trace = &trace;
  const auto solid = evaluate(*compile(scenario_from_yaml(falling("true", "{}"))), {}, 1, options);
  ASSERT_EQ(solid.outcome(), v1::OUTCOME_OK) << solid.error();
  EXPECT_NEAR(metric(solid, "final_torso_z"), 0.025, 0.003);  // resting on the ground
  const auto ghost = evaluate(*compile(scenario_from_yaml(falling("false", "{}"))), {}, 1, options);
  ASSERT_EQ(ghost.outcome(), v1::OUTCOME_OK) << ghost.error();
  EXPECT_LT(metric(ghost, "final_torso_z"), -1.0);  // 0.1 - g (0.5 s)^2 / 2 = -1.13
  const auto shifted = evaluate(
      *compile(scenario_from_yaml(falling("false", "{x: -0.03, y: 0.01}"))), {}, 1, options);
  ASSERT_EQ(shifted.outcome(), v1::OUTCOME_OK) << shifted.error();
  EXPECT_NEAR(trace.torso_position.front()[0], -0.03, 1e-9);
  EXPECT_NEAR(trace.torso_position.front()[1], 0.01, 1e-9);
}

}  // namespace
}  // namespace sinew::worker
