// The chapter 4 amphibian in the simulation: its shape follows table 4.1's
// genes, the passive fin hinges lock on the power stroke and fold on the
// recovery stroke (in water and on land), the media and eq. 4.1, genomes
// that do not fit, a golden evaluation and a survey of random genomes.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sinew/common/robots/Amphibian.hpp"
#include "sinew/worker/Simulation.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::identical;
using test::scenario_from_yaml;

v1::ScenarioConfig amphibian(const std::string& medium, double duration) {
  return scenario_from_yaml("scenario:\n  duration: " + std::to_string(duration) +
                            "\n  control_period: 0.01\n  physics: {stepper: exact}\n"
                            "  medium: " +
                            medium +
                            "\n  water: {depth: 1}\n"
                            "  amphibious: {land_reference: 0.4, water_reference: 0.2}\n"
                            "  robot: {amphibian: {}}\n  controller: {sinusoid: {}}\n");
}

// Table 4.1's genes in order; limits in degrees.
v1::Genome genome(const std::vector<double>& genes) {
  v1::Genome g;
  for (double v : genes)
    g.add_genes(v);
  return g;
}

// A feasible genome drawn uniformly over the feasible region (rejection),
// from Rng(seed).
v1::Genome feasible_genome(std::uint64_t seed) {
  const GeneLayout layout = amphibian_gene_layout(v1::AmphibianConfig());
  Rng rng(seed);
  for (;;) {
    std::vector<double> genes;
    for (const GeneSpec& s : layout.genes)
      genes.push_back(rng.uniform(s.lo, s.hi));
    if (broken_constraint(layout, genes) == nullptr)
      return genome(genes);
  }
}

const v1::Body& body(const v1::RobotDescription& r, const std::string& name) {
  for (const auto& b : r.bodies()) {
    if (b.name() == name)
      return b;
  }
  ADD_FAILURE() << "no body " << name;
  return r.bodies(0);
}

TEST(Amphibian, GenesFollowTable41WithTheirConstraints) {
  const GeneLayout layout = amphibian_gene_layout(v1::AmphibianConfig());
  ASSERT_EQ(layout.genes.size(), 11u);
  ASSERT_EQ(layout.names.size(), 11u);
  const double lo[11] = {0.01, 0.01, 0.045, 0.01, 0.7, 0.25, -70, -70, 0.25, -70, -70};
  const double hi[11] = {0.05, 0.03, 0.075, 0.05, 1.0, 1.0, 70, 70, 1.0, 70, 70};
  for (int i = 0; i < 11; ++i) {
    EXPECT_EQ(layout.genes[static_cast<std::size_t>(i)].lo, lo[i]) << i;
    EXPECT_EQ(layout.genes[static_cast<std::size_t>(i)].hi, hi[i]) << i;
  }
  EXPECT_EQ(layout.names[kFinHeight], "fin_height");
  EXPECT_EQ(layout.names[kWaterLow], "water_low_deg");
  //            fin h  fin w  body   arm    fric  f    hi  lo  f    hi  lo
  std::vector<double> ok{0.03, 0.02, 0.06, 0.03, 0.8, 0.5, 30, -30, 0.5, 30, -30};
  EXPECT_EQ(broken_constraint(layout, ok), nullptr);
  auto breaks = [&](int gene, double value) {
    std::vector<double> g = ok;
    g[static_cast<std::size_t>(gene)] = value;
    const GeneConstraint* c = broken_constraint(layout, g);
    return c == nullptr ? std::string() : c->what;
  };
  EXPECT_EQ(breaks(kFinWidth, 0.0301), "fin width <= arm width");
  EXPECT_EQ(breaks(kFinWidth, 0.03), "");  // equal is allowed
  EXPECT_EQ(breaks(kArmWidth, 0.019), "fin width <= arm width");
  EXPECT_EQ(breaks(kArmWidth, 0.035).find("body width + 2 arm widths"), 0u);  // 0.13 > 0.12
  EXPECT_EQ(breaks(kLandLow, 30), "land low limit < land high limit");        // equal: not below
  EXPECT_EQ(breaks(kWaterHigh, -40), "water low limit < water high limit");
  EXPECT_EQ(breaks(kFinWidth, std::nan("")), "fin width <= arm width");
}

TEST(Amphibian, ShapeFollowsTheGenesAndStandsOnTheGround) {
  const v1::AmphibianConfig cfg;
  AmphibianGenes g = amphibian_nominal();
  g.fin_height = 0.05;
  g.fin_width = 0.015;
  g.body_width = 0.05;
  g.arm_width = 0.02;
  g.fin_friction = 0.9;
  g.land = {0.8, 60, -50};
  std::vector<SineDrive> drives;
  const auto land = make_amphibian(cfg, g, AmphibianMedium::kLand, &drives);
  ASSERT_EQ(land.bodies_size(), 5);
  ASSERT_EQ(land.joints_size(), 4);
  EXPECT_EQ(land.torso(), "body");
  const auto& fin = body(land, "left_fin");
  EXPECT_DOUBLE_EQ(fin.size().y(), 0.015);
  EXPECT_DOUBLE_EQ(fin.size().z(), 0.05);
  EXPECT_DOUBLE_EQ(fin.friction(), 0.9);
  EXPECT_DOUBLE_EQ(body(land, "body").size().y(), 0.05);
  EXPECT_DOUBLE_EQ(body(land, "right_arm").size().y(), 0.02);
  EXPECT_DOUBLE_EQ(body(land, "right_arm").position().y(), -(0.025 + 0.01));
  // The tall fins reach below the body: their lower edges start 1 mm up.
  EXPECT_NEAR(fin.position().z() - fin.size().z() / 2, 0.001, 1e-15);
  EXPECT_GT(body(land, "body").position().z() - cfg.body_height() / 2, 0.02);
  // Arms: servos of the full +-70 degrees, swept over the land limits at the
  // land frequency; fins passive between vertical and folded back.
  const auto& arm = land.joints(0);
  EXPECT_EQ(arm.drive(), v1::Joint::POSITION);
  EXPECT_NEAR(arm.lo1(), -70 * M_PI / 180, 1e-15);
  EXPECT_NEAR(arm.hi1(), 70 * M_PI / 180, 1e-15);
  ASSERT_EQ(drives.size(), 4u);
  EXPECT_EQ(drives[0].frequency, 0.8);
  EXPECT_EQ(drives[1].frequency, 0.8);
  EXPECT_NEAR(drives[1].low, -50 * M_PI / 180, 1e-15);
  EXPECT_NEAR(drives[1].high, 60 * M_PI / 180, 1e-15);
  for (int j : {2, 3}) {
    EXPECT_EQ(land.joints(j).drive(), v1::Joint::PASSIVE);
    EXPECT_EQ(land.joints(j).lo1(), 0.0);
    EXPECT_NEAR(land.joints(j).hi1(), M_PI / 2, 1e-15);
    EXPECT_EQ(land.joints(j).max_force(), 0.0);
  }
  // In water: the water controller and the configured start height.
  g.water = {0.3, 20, -10};
  const auto water = make_amphibian(cfg, g, AmphibianMedium::kWater, &drives);
  EXPECT_DOUBLE_EQ(body(water, "body").position().z(), cfg.water_start_height());
  EXPECT_NEAR(drives[1].high, 20 * M_PI / 180, 1e-15);
  EXPECT_EQ(drives[0].frequency, 0.3);
  // Short fins do not reach the ground: the body rests on it.
  g.fin_height = 0.01;
  const auto low = make_amphibian(cfg, g, AmphibianMedium::kLand);
  EXPECT_NEAR(body(low, "body").position().z() - cfg.body_height() / 2, 0.001, 1e-15);
}

// Arm (axes 0, 1) and fin (axes 2, 3) angles over a trace: the fin's angle
// on the power stroke (arm turning its lower edge backwards, + speed) and on
// the recovery stroke (- speed), where the arm moves faster than 1 rad/s.
struct Strokes {
  double power_mean = 0, recovery_mean = 0;  // rad, fin angle
  double power_max = 0, recovery_max = 0;
  double lowest = 1e9, highest = -1e9;  // over the whole trace
  int power = 0, recovery = 0;          // samples
};

Strokes strokes(const EvaluationTrace& t, int side) {
  Strokes s;
  const auto axes = static_cast<std::size_t>(t.motor_axes);
  const auto arm = static_cast<std::size_t>(side);
  const auto fin = static_cast<std::size_t>(2 + side);
  for (std::size_t k = 1; k < t.time.size(); ++k) {
    const double speed =
        (t.angle[k * axes + arm] - t.angle[(k - 1) * axes + arm]) / (t.time[k] - t.time[k - 1]);
    const double f = t.angle[k * axes + fin];
    s.lowest = std::min(s.lowest, f);
    s.highest = std::max(s.highest, f);
    if (t.time[k] < 1.0)
      continue;  // the first stroke starts from rest
    // The second half of each stroke: the fin has had time to swing.
    const double a = t.angle[k * axes + arm];
    if (speed > 1.0 && a > 0) {
      s.power_mean += f, ++s.power, s.power_max = std::max(s.power_max, f);
    } else if (speed < -1.0 && a < 0) {
      s.recovery_mean += f, ++s.recovery, s.recovery_max = std::max(s.recovery_max, f);
    }
  }
  s.power_mean /= std::max(1, s.power);
  s.recovery_mean /= std::max(1, s.recovery);
  return s;
}

// Tall, wide fins at 0.5 Hz over +-60 degrees, over the second half of each
// stroke: on the recovery stroke drag (in water) or the ground (on land)
// folds them back; on the power stroke they swing back to the vertical stop
// (in water they sit on it; on land, where the body's weight on a fin whose
// tip trails its hinge holds it folded, only part of the way: docs/physics.md);
// they never pass either stop.
void expect_fins_lock_and_fold(const std::string& medium, double power_at_most,
                               double fold_at_least) {
  const auto scenario = amphibian(medium, 6.0);
  const auto model = compile(scenario);
  EvaluationTrace trace;
  EvaluationOptions options;
  options.trace = &trace;
  const auto g = genome({0.05, 0.03, 0.05, 0.034, 1.0, 0.5, 60, -60, 0.5, 60, -60});
  const auto r = evaluate(*model, g, 1, options);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  for (int side : {0, 1}) {
    const Strokes s = strokes(trace, side);
    ASSERT_GT(s.power, 50) << medium;
    ASSERT_GT(s.recovery, 50) << medium;
    EXPECT_LT(s.power_mean, power_at_most) << medium << " side " << side;     // locked
    EXPECT_GT(s.recovery_mean, fold_at_least) << medium << " side " << side;  // folded
    EXPECT_GT(s.recovery_mean, s.power_mean + 0.5) << medium << " side " << side;
    EXPECT_GT(s.lowest, -0.05) << medium;             // the vertical stop holds
    EXPECT_LT(s.highest, M_PI / 2 + 0.05) << medium;  // so does the folded one
  }
  EXPECT_EQ(physics_warnings(), 0);
}

TEST(Amphibian, FinsLockOnThePowerStrokeAndFoldOnTheRecoveryInWater) {
  expect_fins_lock_and_fold("water", 0.1, 1.2);
}

TEST(Amphibian, FinsLockOnThePowerStrokeAndFoldOnTheRecoveryOnLand) {
  expect_fins_lock_and_fold("land", 1.0, 1.2);
}

// The passive fins make the symmetric sinusoid propel the robot forwards
// (+x) in water; welded fins (fold 1 degree: nearly rigid) do not.
TEST(Amphibian, PassiveFinsSwimForwardsWhereNearlyRigidOnesDoNot) {
  const auto g = genome({0.04, 0.03, 0.05, 0.034, 1.0, 0.5, 60, -60, 0.5, 60, -60});
  const auto passive = evaluate(*compile(amphibian("water", 6.0)), g, 1);
  ASSERT_EQ(passive.outcome(), v1::OUTCOME_OK) << passive.error();
  auto rigid_scenario = amphibian("water", 6.0);
  rigid_scenario.mutable_robot()->mutable_amphibian()->set_fin_fold_deg(1);
  const auto rigid = evaluate(*compile(rigid_scenario), g, 1);
  ASSERT_EQ(rigid.outcome(), v1::OUTCOME_OK) << rigid.error();
  EXPECT_GT(metric(passive, "final_torso_x"), 0.015);
  EXPECT_GT(metric(passive, "final_torso_x"), 2 * std::abs(metric(rigid, "final_torso_x")));
}

// The arms start at their controller's first target, mid-stroke: an arm
// that starts at 0 and is sent to 69.5 degrees sweeps through one free
// power stroke, which carried the reduced study's water champions further
// than swimming did (docs/study-amphibian.md). With start_at_first_target
// off the robot starts at 0, as it did.
TEST(Amphibian, ArmsStartAtTheirFirstTargetSoAStrokeOfOneDegreeGoesNowhere) {
  //                 fin h  fin w  body   arm    fric  f    hi  lo  f     hi  lo
  const auto still = genome({0.05, 0.03, 0.045, 0.03, 1.0, 0.5, 70, 69, 0.44, 70, 69});
  auto scenario = amphibian("water", 10.0);
  EvaluationTrace trace;
  EvaluationOptions options;
  options.trace = &trace;
  const auto posed = evaluate(*compile(scenario), still, 1, options);
  ASSERT_EQ(posed.outcome(), v1::OUTCOME_OK) << posed.error();
  const auto axes = static_cast<std::size_t>(trace.motor_axes);
  for (std::size_t arm : {0u, 1u}) {
    EXPECT_NEAR(trace.angle[arm], 69.5 * M_PI / 180, 0.01) << "arm " << arm;  // after one step
    EXPECT_NEAR(trace.target[arm], 69.5 * M_PI / 180, 1e-12) << "arm " << arm;
  }
  EXPECT_NEAR(trace.angle[2], 0.0, 0.01);  // the fins hang as they did, from the turned arms
  EXPECT_LT(metric(posed, "distance"), 0.01);
  ASSERT_GT(axes, 3u);

  scenario.mutable_robot()->mutable_amphibian()->set_start_at_first_target(false);
  const auto from_zero = evaluate(*compile(scenario), still, 1);
  ASSERT_EQ(from_zero.outcome(), v1::OUTCOME_OK) << from_zero.error();
  EXPECT_GT(metric(from_zero, "distance"), 0.05);  // the free stroke

  // A real stroke still swims: the posed start takes nothing from it.
  const auto swims =
      evaluate(*compile(amphibian("water", 10.0)),
               genome({0.03, 0.02, 0.045, 0.03, 1.0, 0.5, 60, -60, 0.5, 60, -60}), 1);
  ASSERT_EQ(swims.outcome(), v1::OUTCOME_OK) << swims.error();
  EXPECT_GT(metric(swims, "distance"), 5 * metric(posed, "distance"));
  EXPECT_EQ(physics_warnings(), 0);
}

// In still water under quadratic drag, with the robot neutrally buoyant and
// touching nothing and the servos far from their limits, every force scales
// with the square of the speed, so the motion at frequency f is the motion at
// 1 Hz played f times as fast: two strokes go as far, and pitch the body as
// much, at 0.25 Hz as at 1 Hz. Then the distance in 10 s depends on the
// frequency only through how many strokes fit in it, and the pitch that every
// stroke of fins hanging below the centre adds (docs/study-amphibian.md).
// Linear drag (a force proportional to the speed) breaks the scaling.
TEST(Amphibian, InStillWaterTwoStrokesGoAsFarAtAnyFrequencyUnderQuadraticDrag) {
  const auto two_strokes = [](const std::string& law, double f) {
    auto scenario = amphibian("water", 2.0 / f);
    scenario.mutable_water()->set_drag_law(law == "linear" ? v1::WaterConfig::LINEAR
                                                           : v1::WaterConfig::QUADRATIC);
    EvaluationTrace trace;
    EvaluationOptions options;
    options.trace = &trace;
    //                       fin h  fin w  body   arm   fric  f    hi  lo   f  hi   lo
    const auto g = genome({0.05, 0.03, 0.045, 0.03, 0.85, 1.0, 70, -70, f, 70, -30});
    const auto r = evaluate(*compile(scenario), g, 1, options);
    EXPECT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
    return std::pair{metric(r, "final_torso_x"), trace.torso_up.back()};
  };
  const auto [slow_x, slow_up] = two_strokes("quadratic", 0.25);
  const auto [fast_x, fast_up] = two_strokes("quadratic", 1.0);
  EXPECT_GT(slow_x, 0.02);
  EXPECT_NEAR(fast_x / slow_x, 1.0, 0.08);
  EXPECT_LT(slow_up, 0.8) << "two strokes pitch the body by more than 35 degrees";
  EXPECT_NEAR(fast_up, slow_up, 0.06);
  const auto [linear_slow_x, linear_slow_up] = two_strokes("linear", 0.25);
  const auto [linear_fast_x, linear_fast_up] = two_strokes("linear", 1.0);
  EXPECT_GT(linear_slow_x / linear_fast_x, 1.5) << "linear drag: a slow stroke goes further";
  EXPECT_EQ(physics_warnings(), 0);
}

TEST(Amphibian, AmphibiousFitnessIsEquation41) {
  EXPECT_EQ(amphibious_fitness(0, 0), 0.0);
  EXPECT_EQ(amphibious_fitness(1, 1), 9.0);
  EXPECT_EQ(amphibious_fitness(1, 0), 4.0);
  EXPECT_EQ(amphibious_fitness(0, 1), 4.0);
  EXPECT_DOUBLE_EQ(amphibious_fitness(0.5, 0.5), (4 - 1.5 * 1.5) * (4 - 1.5 * 1.5));
  EXPECT_DOUBLE_EQ(amphibious_fitness(0.2, 0.7), std::pow(4 - 1.3 * 1.8, 2));
  EXPECT_EQ(amphibious_fitness(3, 1), 9.0);   // beyond a reference counts as it
  EXPECT_EQ(amphibious_fitness(-1, 0), 0.0);  // and below 0 as 0
  EXPECT_EQ(amphibious_fitness(std::nan(""), 1), 4.0);
  // Both halves matter: doing well in both beats excelling in one.
  EXPECT_GT(amphibious_fitness(0.6, 0.6), amphibious_fitness(1, 0));
}

// Medium both is the land and the water evaluation of the same genome and
// seed, scored by eq. 4.1 over the configured references.
TEST(Amphibian, BothMediaCombineTheSingleMediumRuns) {
  const auto g = feasible_genome(7);
  const auto land = evaluate(*compile(amphibian("land", 2.0)), g, 5);
  const auto water = evaluate(*compile(amphibian("water", 2.0)), g, 5);
  const auto both = evaluate(*compile(amphibian("both", 2.0)), g, 5);
  ASSERT_EQ(both.outcome(), v1::OUTCOME_OK) << both.error();
  EXPECT_EQ(metric(land, "land_distance"), metric(land, "distance"));
  EXPECT_EQ(metric(water, "water_distance"), metric(water, "distance"));
  EXPECT_EQ(metric(both, "land_distance"), land.fitness());
  EXPECT_EQ(metric(both, "water_distance"), water.fitness());
  EXPECT_EQ(metric(both, "terr"), land.fitness() / 0.4);
  EXPECT_EQ(metric(both, "aqua"), water.fitness() / 0.2);
  EXPECT_EQ(both.fitness(), amphibious_fitness(land.fitness() / 0.4, water.fitness() / 0.2));
  EXPECT_GT(land.fitness(), 0.0);
  EXPECT_GT(water.fitness(), 0.0);
  // The water run uses the water genes: changing a land gene leaves it.
  auto g2 = g;
  g2.set_genes(kLandFrequency, g.genes(kLandFrequency) == 0.3 ? 0.4 : 0.3);
  EXPECT_TRUE(identical(evaluate(*compile(amphibian("water", 2.0)), g2, 5), water));
  EXPECT_FALSE(identical(evaluate(*compile(amphibian("land", 2.0)), g2, 5), land));
}

TEST(Amphibian, GenomesThatBreakTable41OrItsConstraintsAreInvalid) {
  const auto model = compile(amphibian("both", 0.2));
  std::vector<double> ok{0.03, 0.02, 0.06, 0.03, 0.8, 0.5, 30, -30, 0.5, 30, -30};
  ASSERT_EQ(evaluate(*model, genome(ok), 1).outcome(), v1::OUTCOME_OK);
  struct Bad {
    int gene;
    double value;
    const char* says;
  };
  const Bad bad[] = {{kFinHeight, 0.06, "gene 0 (fin_height)"},
                     {kFinFriction, std::nan(""), "gene 4 (fin_friction)"},
                     {kArmWidth, 0.015, "fin width <= arm width"},
                     {kArmWidth, 0.0301, "body width + 2 arm widths"},
                     {kWaterLow, 31, "water low limit < water high limit"}};
  for (const Bad& b : bad) {
    auto g = ok;
    g[static_cast<std::size_t>(b.gene)] = b.value;
    const auto r = evaluate(*model, genome(g), 1);
    EXPECT_EQ(r.outcome(), v1::OUTCOME_INVALID_GENOME) << b.says;
    EXPECT_NE(r.error().find(b.says), std::string::npos) << r.error();
  }
  ok.pop_back();
  EXPECT_EQ(evaluate(*model, genome(ok), 1).outcome(), v1::OUTCOME_INVALID_GENOME);
}

// See GoldenResultInBothMedia.
constexpr double kGoldenFitness = 3.4568468009164848e-05;
constexpr double kGoldenLand = 0.00074969436520649804;
constexpr double kGoldenWater = 0.00021330226251442257;

// Golden values: one random feasible genome, 2 s in both media. Any change
// to the amphibian's shape, its fins, the builder, the water or the physics
// changes them; update them only deliberately (Debian 12 x86-64, libode
// 0.16.2).
TEST(Amphibian, GoldenResultInBothMedia) {
  const auto model = compile(amphibian("both", 2.0));
  const auto r = evaluate(*model, feasible_genome(42), 42);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  EXPECT_EQ(r.fitness(), kGoldenFitness);
  EXPECT_EQ(metric(r, "land_distance"), kGoldenLand);
  EXPECT_EQ(metric(r, "water_distance"), kGoldenWater);
}

// 500 random feasible genomes, 1 s in each medium: none blows up. That is
// 6 s in the release suite; the sanitizer build, some 30 times slower, runs
// the first 25 of them for memory errors (as the fish's survey does).
constexpr std::uint64_t kSurveyedAmphibians = test::kSanitizerBuild ? 25 : 500;

TEST(Amphibian, SurveyOf500RandomGenomesHasNoBlowUp) {
  const auto model = compile(amphibian("both", 1.0));
  int unstable = 0, moved = 0;
  for (std::uint64_t s = 0; s < kSurveyedAmphibians; ++s) {
    const auto r = evaluate(*model, feasible_genome(1000 + s), s);
    unstable += r.outcome() == v1::OUTCOME_UNSTABLE;
    ASSERT_NE(r.outcome(), v1::OUTCOME_INVALID_GENOME) << r.error();
    ASSERT_NE(r.outcome(), v1::OUTCOME_INTERNAL_ERROR) << r.error();
    moved += metric(r, "land_distance") > 0.001 && metric(r, "water_distance") > 0.001;
  }
  EXPECT_EQ(unstable, 0);
  std::printf("survey: %d of %d moved over 1 mm in both media\n", moved,
              static_cast<int>(kSurveyedAmphibians));
  // Starting mid-stroke, a slow genome has not finished its first stroke in
  // 1 s; a tenth still moves in both media (a fifth did when every arm's
  // first move was a free stroke from 0).
  EXPECT_GT(moved, static_cast<int>(kSurveyedAmphibians) / 10);
  EXPECT_EQ(physics_warnings(), 0);
}

}  // namespace
}  // namespace sinew::worker
