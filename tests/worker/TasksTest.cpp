// Benchmark tasks as evaluations (scenario.task): the fitness and "solved"
// of sinew-neat-bench, from genome.neat, deterministic in (scenario,
// genome, seed).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/tasks/PoleBalancing.hpp"
#include "sinew/worker/Simulation.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::scenario_from_yaml;
using ::testing::HasSubstr;

v1::Genome with_network(const neat::Genome& g) {
  v1::Genome out;
  *out.mutable_neat() = neat::to_proto(g);
  return out;
}

// XOR by hand: h1 = a OR b, h2 = a AND b, out = h1 AND NOT h2 (steepened
// sigmoids saturated by weights of 10).
neat::Genome xor_solver() {
  neat::Genome g = neat::seed_genome(2, 1, v1::NeatNeuronGene::SIGMOID_STEEPENED);
  g.links.clear();  // inputs 0, 1; bias 2; output 3; hidden 4 and 5
  g.neurons.push_back({4, v1::NeatNeuronGene::HIDDEN, v1::NeatNeuronGene::SIGMOID_STEEPENED});
  g.neurons.push_back({5, v1::NeatNeuronGene::HIDDEN, v1::NeatNeuronGene::SIGMOID_STEEPENED});
  std::uint32_t innovation = 0;
  auto link = [&](std::uint32_t from, std::uint32_t to, double w) {
    g.links.push_back({innovation++, from, to, w});
  };
  link(0, 4, 10), link(1, 4, 10), link(2, 4, -5);
  link(0, 5, 10), link(1, 5, 10), link(2, 5, -15);
  link(4, 3, 10), link(5, 3, -20), link(2, 3, -5);
  return g;
}

v1::ScenarioConfig task(const std::string& body) {
  return scenario_from_yaml("scenario: {task: {" + body + "}}");
}

TEST(Tasks, DescribeGivesTheNetworkShape) {
  const ModelInfo xor_info = describe(*compile(task("kind: xor")));
  EXPECT_EQ(xor_info.network_inputs, 2);
  EXPECT_EQ(xor_info.network_outputs, 1);
  EXPECT_EQ(xor_info.steps, 0);
  const ModelInfo pole = describe(*compile(task("kind: single_pole")));
  EXPECT_EQ(pole.network_inputs, 4);
  EXPECT_EQ(pole.network_outputs, 2);
}

TEST(Tasks, XorSolverScoresNearSixteenInEitherMode) {
  for (const char* mode : {"feed_forward", "synchronous"}) {
    const auto model = compile(task(std::string("kind: xor, network: {mode: ") + mode + "}"));
    const v1::Result r = evaluate(*model, with_network(xor_solver()), 1);
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
    EXPECT_GT(r.fitness(), 15.99) << mode;
    EXPECT_LE(r.fitness(), 16.0) << mode;
    EXPECT_EQ(metric(r, "solved"), 1.0) << mode;
    EXPECT_LT(metric(r, "error"), 0.003) << mode;
  }
}

TEST(Tasks, XorActivationsAndSolveFitnessComeFromTheConfig) {
  // The solver is two links deep: one synchronous activation leaves its
  // hidden neurons at 0, so the output is sig(-5) for every pattern.
  const auto one = compile(task("kind: xor, network: {mode: synchronous}, activations: 1"));
  const v1::Result shallow = evaluate(*one, with_network(xor_solver()), 1);
  ASSERT_EQ(shallow.outcome(), v1::OUTCOME_OK) << shallow.error();
  EXPECT_EQ(metric(shallow, "solved"), 0.0);
  EXPECT_LT(shallow.fitness(), 4.1);
  const auto two = compile(task("kind: xor, network: {mode: synchronous}, activations: 2"));
  EXPECT_EQ(metric(evaluate(*two, with_network(xor_solver()), 1), "solved"), 1.0);

  // solve_fitness replaces the right-side-of-0.5 rule: the solver's
  // fitness is above 15.99 but never above 16.
  const auto above15 = compile(task("kind: xor, solve_fitness: 15"));
  EXPECT_EQ(metric(evaluate(*above15, with_network(xor_solver()), 1), "solved"), 1.0);
  const auto above16 = compile(task("kind: xor, solve_fitness: 16"));
  const v1::Result strict = evaluate(*above16, with_network(xor_solver()), 1);
  EXPECT_GT(strict.fitness(), 15.99);
  EXPECT_EQ(metric(strict, "solved"), 0.0);
}

TEST(Tasks, XorOnlyKeysOnAnotherTaskAreConfigErrors) {
  EXPECT_THAT([] { compile(task("kind: double_pole, activations: 2")); },
              ::testing::ThrowsMessage<ConfigError>(
                  HasSubstr("scenario.task.activations: only the xor task uses it")));
  EXPECT_THAT([] { compile(task("kind: single_pole, solve_fitness: 15")); },
              ::testing::ThrowsMessage<ConfigError>(
                  HasSubstr("scenario.task.solve_fitness: only the xor task uses it")));
}

TEST(Tasks, XorZeroNetworkIsUnsolved) {
  // Every weight 0: the output is 0.5 for each pattern, error 2, fitness 4;
  // 0.5 counts as 1, so the (0, 0) and (1, 1) patterns are wrong.
  const auto model = compile(task("kind: xor"));
  const v1::Result r =
      evaluate(*model, with_network(neat::seed_genome(2, 1, v1::NeatNeuronGene::SIGMOID)), 1);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  EXPECT_DOUBLE_EQ(r.fitness(), 4.0);
  EXPECT_EQ(metric(r, "solved"), 0.0);
}

TEST(Tasks, GenomesThatDoNotFitAreInvalid) {
  const auto model = compile(task("kind: double_pole"));
  v1::Result r = evaluate(*model, with_network(xor_solver()), 1);
  EXPECT_EQ(r.outcome(), v1::OUTCOME_INVALID_GENOME);
  EXPECT_THAT(r.error(), HasSubstr("has 2 inputs and 1 outputs; the double_pole task needs 6"));
  r = evaluate(*model, v1::Genome{}, 1);
  EXPECT_EQ(r.outcome(), v1::OUTCOME_INVALID_GENOME);
  EXPECT_THAT(r.error(), HasSubstr("genome.neat"));
}

TEST(Tasks, DoublePoleScoresActionsSurvived) {
  const neat::Genome g = test::random_network(6, 1, 2, 3, 2.0, 11);
  neat::Network net(g, {v1::NeatNetworkConfig::SYNCHRONOUS, 1.0});
  const auto steps = tasks::balance_double_pole(net, tasks::DoublePole::standard_start(), 100000);
  ASSERT_LT(steps, 100000u);
  const v1::Result r = evaluate(*compile(task("kind: double_pole")), with_network(g), 1);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  EXPECT_EQ(r.fitness(), static_cast<double>(steps));
  EXPECT_EQ(metric(r, "steps"), static_cast<double>(steps));
  EXPECT_EQ(metric(r, "solved"), 0.0);

  // With max_steps within what it survives, surviving them is solving.
  ASSERT_GE(steps, 2u);
  const v1::Result short_run =
      evaluate(*compile(task("kind: double_pole, max_steps: " + std::to_string(steps / 2))),
               with_network(g), 1);
  EXPECT_EQ(short_run.fitness(), static_cast<double>(steps / 2));
  EXPECT_EQ(metric(short_run, "solved"), 1.0);
}

TEST(Tasks, SinglePoleStartsFromTheSeed) {
  const neat::Genome g = test::random_network(4, 2, 1, 2, 3.0, 21);
  const auto model =
      compile(task("kind: single_pole, max_steps: 5000, network: {mode: feed_forward}"));
  double first = -1.0;
  bool differ = false;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    neat::Network net(g, {v1::NeatNetworkConfig::FEED_FORWARD, 1.0});
    Rng rng(seed);
    const auto steps = tasks::balance_single_pole(net, tasks::random_single_pole(rng), 5000);
    const v1::Result r = evaluate(*model, with_network(g), seed);
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
    EXPECT_EQ(r.fitness(), static_cast<double>(steps)) << seed;
    EXPECT_EQ(metric(r, "solved"), steps == 5000 ? 1.0 : 0.0);
    EXPECT_TRUE(test::identical(r, evaluate(*model, with_network(g), seed)));
    if (seed == 1)
      first = r.fitness();
    differ = differ || r.fitness() != first;
  }
  EXPECT_TRUE(differ) << "every seed gave the same start";
}

TEST(Tasks, DoublePoleWithoutVelocitiesScoresGruausFitnessAndSolveTestsOnRequest) {
  const neat::Genome g = test::random_network(3, 1, 1, 2, 1.0, 31);
  neat::Network net(g, {v1::NeatNetworkConfig::SYNCHRONOUS, 0.5});
  const double gruau = tasks::gruau_fitness(net);
  net.reset();
  const auto run =
      tasks::balance_double_pole_no_velocities(net, tasks::DoublePole::standard_start(), 100000);
  const auto model = compile(task("kind: double_pole_no_velocities, network: {bias: 0.5}"));
  // A plain evaluation: Gruau's fitness only, never solved (the run
  // solve-tests one champion a generation).
  const v1::Result r = evaluate(*model, with_network(g), 3);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  EXPECT_EQ(r.fitness(), gruau);
  EXPECT_EQ(metric(r, "solved"), 0.0);
  EXPECT_EQ(metric(r, "steps", -1.0), -1.0);
  EXPECT_EQ(metric(r, "generalization", -1.0), -1.0);

  // The solve test (Task.solve_test): 100,000 steps from the standard start.
  EvaluationOptions test_it;
  test_it.solve_test = true;
  const v1::Result fell = evaluate(*model, with_network(g), 3, test_it);
  ASSERT_EQ(fell.outcome(), v1::OUTCOME_OK) << fell.error();
  EXPECT_EQ(fell.fitness(), gruau);
  EXPECT_EQ(metric(fell, "steps"), static_cast<double>(run.steps));
  EXPECT_EQ(metric(fell, "generalization"), 0.0);  // not run: it fell before 100,000
  EXPECT_EQ(metric(fell, "solved"), 0.0);

  // Surviving max_steps runs the 625 starts; solved needs 200 of them.
  ASSERT_GE(run.steps, 1u);
  const v1::Result tested = evaluate(
      *compile(task("kind: double_pole_no_velocities, max_steps: " + std::to_string(run.steps) +
                    ", network: {bias: 0.5}")),
      with_network(g), 3, test_it);
  const double score = tasks::generalization_score(net);
  EXPECT_EQ(metric(tested, "steps"), static_cast<double>(run.steps));
  EXPECT_EQ(metric(tested, "generalization"), score);
  EXPECT_EQ(metric(tested, "solved"), score >= 200 ? 1.0 : 0.0);
}

// Tasks solved per genome ignore the flag: the solve test is the score.
TEST(Tasks, SolveTestOfAPerGenomeTaskIsItsScore) {
  const neat::Genome g = test::random_network(6, 1, 1, 2, 1.0, 33);
  const auto model = compile(task("kind: double_pole, max_steps: 500"));
  EvaluationOptions test_it;
  test_it.solve_test = true;
  EXPECT_TRUE(test::identical(evaluate(*model, with_network(g), 1),
                              evaluate(*model, with_network(g), 1, test_it)));
}

}  // namespace
}  // namespace sinew::worker
