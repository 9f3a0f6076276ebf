#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "sinew/worker/Simulation.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::chapter6;
using test::identical;
using test::random_genome;
using ::testing::HasSubstr;

// See GoldenResult.
constexpr double kGoldenFitness = 0.09554021647745263;
constexpr double kGoldenX = -0.087738200998954977;
constexpr double kGoldenY = -0.037814561349108447;
constexpr double kGoldenZ = 0.1017475273015671;
constexpr double kGoldenHeight = 0.11987524399795767;

class Chapter6 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    init_physics();
    scenario_ = new v1::ScenarioConfig(chapter6());
    compiled_ = new std::shared_ptr<const CompiledScenario>(compile(*scenario_));
  }
  static void TearDownTestSuite() {
    delete compiled_;
    delete scenario_;
  }
  static const CompiledScenario& model() { return **compiled_; }
  static v1::Genome genome(std::uint64_t seed) { return random_genome(*scenario_, seed); }

  static v1::ScenarioConfig* scenario_;
  static std::shared_ptr<const CompiledScenario>* compiled_;
};
v1::ScenarioConfig* Chapter6::scenario_ = nullptr;
std::shared_ptr<const CompiledScenario>* Chapter6::compiled_ = nullptr;

TEST_F(Chapter6, DescribesTheQuadruped) {
  const ModelInfo info = describe(model());
  EXPECT_EQ(info.bodies, 9);
  EXPECT_EQ(info.joints, 8);
  EXPECT_EQ(info.motor_axes, 16);
  EXPECT_EQ(info.touch_sensors, 4);
  EXPECT_EQ(info.muscle_groups, 8);
  EXPECT_EQ(info.genes, 128);            // SPEC ch. 6: 8 groups x 4 nodes x 4 parameters
  EXPECT_EQ(info.steps, 1000);           // 5 s at 5 ms
  EXPECT_EQ(info.steps_per_control, 4);  // 20 ms
}

TEST_F(Chapter6, ReportsEveryMetricAndScoresTheDistance) {
  const v1::Result r = evaluate(model(), genome(1), 1);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  std::vector<std::string> names;
  for (const auto& m : r.metrics())
    names.push_back(m.name());
  EXPECT_THAT(names, ::testing::ElementsAre("distance", "mean_torso_height", "final_torso_x",
                                            "final_torso_y", "final_torso_z", "simulated_time"));
  EXPECT_EQ(r.fitness(), metric(r, "distance"));
  EXPECT_EQ(metric(r, "simulated_time"), 5.0);
  // Fitness is the horizontal distance of the torso from its start (0, 0).
  EXPECT_DOUBLE_EQ(r.fitness(), std::hypot(metric(r, "final_torso_x"), metric(r, "final_torso_y")));
  EXPECT_TRUE(std::isnan(metric(r, "no_such_metric")));
}

// Determinism: the same genome and seed give the same bits, whatever ran in
// between (other genomes, other seeds, a physics-only run).
TEST_F(Chapter6, SameGenomeAndSeedGiveIdenticalResultsWhateverRanBefore) {
  const v1::Result first = evaluate(model(), genome(5), 99);
  evaluate(model(), genome(6), 1);
  evaluate(model(), genome(7), 99);
  EvaluationOptions physics_only;
  physics_only.physics_only = true;
  evaluate(model(), genome(5), 3, physics_only);
  const v1::Result again = evaluate(model(), genome(5), 99);
  ASSERT_EQ(first.outcome(), v1::OUTCOME_OK);
  EXPECT_TRUE(identical(first, again)) << first.DebugString() << again.DebugString();
}

// Quickstep above 8 iterations draws from ODE's global RNG, which the seed
// sets: another seed is another (equally valid) trajectory.
TEST_F(Chapter6, TheSeedReachesOdesRandomSource) {
  const v1::Result a = evaluate(model(), genome(5), 1);
  const v1::Result b = evaluate(model(), genome(5), 2);
  EXPECT_NE(a.fitness(), b.fitness());
}

TEST(Simulation, TheExactStepperIgnoresTheSeed) {
  const auto scenario = chapter6({"scenario.physics.stepper=EXACT", "scenario.duration=1"});
  const auto compiled = compile(scenario);
  const auto g = random_genome(scenario, 5);
  EXPECT_TRUE(identical(evaluate(*compiled, g, 1), evaluate(*compiled, g, 2)));
}

// Golden values: a fixed genome and seed with the default chapter 6
// scenario. Any change to physics results (builder, world settings,
// defaults, step order, controller) changes these; update them only
// deliberately, saying why in the commit. Recorded on Debian 12 x86-64,
// libode 0.16.2 (glibc's libm may differ on other CPUs: docs/physics.md).
TEST_F(Chapter6, GoldenResult) {
  const v1::Result r = evaluate(model(), genome(42), 42);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK);
  EXPECT_EQ(r.fitness(), kGoldenFitness);
  EXPECT_EQ(metric(r, "final_torso_x"), kGoldenX);
  EXPECT_EQ(metric(r, "final_torso_y"), kGoldenY);
  EXPECT_EQ(metric(r, "final_torso_z"), kGoldenZ);
  EXPECT_EQ(metric(r, "mean_torso_height"), kGoldenHeight);
}

TEST_F(Chapter6, StandsWithoutAController) {
  EvaluationTrace trace;
  EvaluationOptions options;
  options.physics_only = true;
  options.trace = &trace;
  const v1::Result r = evaluate(model(), v1::Genome{}, 1, options);  // genome ignored
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  ASSERT_EQ(trace.time.size(), 1000u);
  const double start = trace.torso_position.front()[2];
  for (std::size_t k = 0; k < trace.time.size(); ++k) {
    ASSERT_NEAR(trace.torso_position[k][2], start, 0.005) << "t " << trace.time[k];
    ASSERT_GT(trace.torso_up[k], 0.999) << "t " << trace.time[k];
  }
  // Quickstep's inexact friction lets a standing robot creep (2.5 mm in 5 s
  // at 15 iterations; 0 with the exact stepper): docs/physics.md.
  EXPECT_LT(r.fitness(), 0.005);
  // All four feet on the ground after the 1 mm drop at the start.
  for (std::size_t k = 20; k < trace.time.size(); ++k) {
    for (int f = 0; f < 4; ++f)
      ASSERT_EQ(trace.touch[k * 4 + f], 1) << "foot " << f;
  }
  for (double t : trace.target)
    ASSERT_EQ(t, 0.0);
}

TEST_F(Chapter6, RandomGenomesMoveAndStayUpright) {
  // A sample of what sinew_survey measures over 500 genomes (docs/physics.md).
  double farthest = 0.0;
  for (std::uint64_t s = 1; s <= 12; ++s) {
    EvaluationTrace trace;
    EvaluationOptions options;
    options.trace = &trace;
    const v1::Result r = evaluate(model(), genome(s), s, options);
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
    EXPECT_GT(r.fitness(), 0.005) << "genome " << s;  // beyond the standing creep
    EXPECT_LT(r.fitness(), 2.0) << "genome " << s;
    EXPECT_GT(trace.torso_up.back(), 0.5) << "genome " << s << " tipped over";
    EXPECT_GT(metric(r, "mean_torso_height"), 0.05) << "genome " << s;
    farthest = std::max(farthest, r.fitness());
  }
  EXPECT_GT(farthest, 0.2);
}

// dmm.activation reaches every node: the servo targets follow the chosen
// function of the shared sinusoid (a step's node is all or nothing, so its
// group's targets take only a few values), and the Gaussian is the default.
TEST(Simulation, TheDmmActivationShapesTheTargets) {
  init_physics();
  const auto targets = [](const std::string& activation) {
    const v1::ScenarioConfig s = chapter6({"scenario.controller.dmm.activation=" + activation});
    EvaluationTrace trace;
    EvaluationOptions options;
    options.trace = &trace;
    const v1::Result r = evaluate(*compile(s), random_genome(s, 5), 5, options);
    EXPECT_EQ(r.outcome(), v1::OUTCOME_OK) << activation << ": " << r.error();
    return trace.target;
  };
  const auto gaussian = targets("gaussian");
  EXPECT_EQ(gaussian, [&] {
    const v1::ScenarioConfig s = chapter6();
    EvaluationTrace trace;
    EvaluationOptions options;
    options.trace = &trace;
    evaluate(*compile(s), random_genome(s, 5), 5, options);
    return trace.target;
  }());
  for (const char* f : {"square", "sigmoid", "step"})
    EXPECT_NE(targets(f), gaussian) << f;
  // Under STEP and SQUARE each node is 0 or alpha, so each axis has at most
  // 2^4 targets; the Gaussian's vary smoothly.
  const auto distinct = [](const std::vector<double>& t, std::size_t axis) {
    std::vector<double> v;
    for (std::size_t k = axis; k < t.size(); k += 16)
      v.push_back(t[k]);
    std::sort(v.begin(), v.end());
    return static_cast<std::size_t>(std::unique(v.begin(), v.end()) - v.begin());
  };
  for (const char* f : {"square", "step"}) {
    const auto t = targets(f);
    for (std::size_t axis = 0; axis < 16; ++axis)
      EXPECT_LE(distinct(t, axis), 16u) << f << " axis " << axis;
  }
  EXPECT_GT(distinct(gaussian, 0), 16u);
}

TEST_F(Chapter6, TraceFollowsTheControllerPeriod) {
  EvaluationTrace trace;
  EvaluationOptions options;
  options.trace = &trace;
  evaluate(model(), genome(3), 3, options);
  ASSERT_EQ(trace.target.size(), 1000u * 16u);
  ASSERT_EQ(trace.touch.size(), 1000u * 4u);
  ASSERT_EQ(trace.joint_error.size(), 1000u);
  EXPECT_DOUBLE_EQ(trace.time.back(), 5.0);
  // Targets change only at controller updates (every 4th step) and stay
  // within the joint limits (60 degrees).
  int changes = 0;
  for (std::size_t k = 1; k < 1000; ++k) {
    const bool changed = !std::equal(trace.target.begin() + static_cast<long>(k * 16),
                                     trace.target.begin() + static_cast<long>(k * 16 + 16),
                                     trace.target.begin() + static_cast<long>(k * 16 - 16));
    if (changed) {
      EXPECT_EQ(k % 4, 0u) << "step " << k;
      ++changes;
    }
  }
  EXPECT_GT(changes, 200);
  for (double t : trace.target)
    ASSERT_LE(std::abs(t), 60.0 * std::numbers::pi / 180.0 + 1e-12);
}

TEST_F(Chapter6, GenomesThatDoNotFitAreInvalidNotFatal) {
  auto expect_invalid = [&](const v1::Genome& g, const std::string& why) {
    const v1::Result r = evaluate(model(), g, 1);
    EXPECT_EQ(r.outcome(), v1::OUTCOME_INVALID_GENOME);
    EXPECT_EQ(r.fitness(), 0.0);
    EXPECT_THAT(r.error(), HasSubstr(why));
  };
  expect_invalid(v1::Genome{}, "has 0 genes; the scenario needs 128");
  v1::Genome g = genome(1);
  g.add_genes(0.5);
  expect_invalid(g, "129 genes");
  v1::Genome nan = genome(1);
  for (int i = 0; i < nan.genes_size(); ++i)
    nan.set_genes(i, std::nan(""));
  expect_invalid(nan, "gene 0 (mu of node 0 of muscle group 0)");
  v1::Genome sigma = genome(1);
  sigma.set_genes(16 + 4 + 1, 0.0);  // group 1, node 1, sigma2
  expect_invalid(sigma, "gene 21 (sigma2 of node 1 of muscle group 1)");
  v1::Genome alpha = genome(1);
  alpha.set_genes(2, -0.5);
  expect_invalid(alpha, "alpha");
}

// A real blow-up: huge motors driving near-massless legs under a heavy torso
// (mass ratio 1e6:1) make quickstep diverge. It must end as unstable with
// fitness 0 and finite metrics, and leave the process fit for more work.
TEST(Simulation, BlowUpEndsAsUnstable) {
  const auto scenario = chapter6(
      {"scenario.robot.quadruped.max_force=10000", "scenario.robot.quadruped.max_speed=1000",
       "scenario.robot.quadruped.upper_leg_mass=0.0001",
       "scenario.robot.quadruped.lower_leg_mass=0.0001", "scenario.robot.quadruped.torso_mass=100",
       "scenario.physics.quickstep_iterations=1"});
  const auto compiled = compile(scenario);
  int unstable = 0;
  for (std::uint64_t s = 1; s <= 4; ++s) {
    const v1::Result r = evaluate(*compiled, random_genome(scenario, s), s);
    EXPECT_NE(r.outcome(), v1::OUTCOME_INTERNAL_ERROR) << r.error();
    if (r.outcome() != v1::OUTCOME_UNSTABLE)
      continue;
    ++unstable;
    EXPECT_EQ(r.fitness(), 0.0);
    EXPECT_EQ(metric(r, "distance"), 0.0);
    EXPECT_LT(metric(r, "simulated_time"), 5.0);
    EXPECT_THAT(r.error(), HasSubstr("unstable simulation: body '"));
    for (const auto& m : r.metrics())
      EXPECT_TRUE(std::isfinite(m.value())) << m.name();
  }
  EXPECT_GT(unstable, 0);
  // The process is fine afterwards.
  const auto sane = chapter6();
  EXPECT_EQ(evaluate(*compile(sane), random_genome(sane, 1), 1).outcome(), v1::OUTCOME_OK);
}

// The blow-up limits themselves: a robot whose feet start 1 mm up falls
// faster than 1 mm/s at once.
TEST(Simulation, SpeedLimitEndsAsUnstable) {
  auto scenario = chapter6();
  scenario.mutable_physics()->set_blowup_speed(1e-3);  // below the schema's minimum
  const v1::Result r = evaluate(*compile(scenario), random_genome(scenario, 1), 1);
  EXPECT_EQ(r.outcome(), v1::OUTCOME_UNSTABLE);
  EXPECT_THAT(r.error(), HasSubstr("m/s at t = "));
  EXPECT_LT(metric(r, "simulated_time"), 0.1);
}

}  // namespace
}  // namespace sinew::worker
