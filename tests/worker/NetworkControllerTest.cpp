// Network controllers (ann, sc, ic): hand-built NEAT genomes give the motor
// targets computed here by hand, the inputs are the sensors in order with
// their scaling, the shapes match the dissertation's robots, and genomes
// that do not fit are invalid, not fatal.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/worker/Simulation.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::scenario_from_yaml;
using ::testing::HasSubstr;
using ::testing::Not;

using Act = v1::NeatNeuronGene;

// Every output o fed by the bias only (weight weights[o]), with transfer
// function activations[o]; every other link of the seed genome weighs 0.
v1::Genome bias_network(std::uint32_t inputs, const std::vector<double>& weights,
                        const std::vector<neat::Activation>& activations) {
  const auto outputs = static_cast<std::uint32_t>(weights.size());
  neat::Genome g = neat::seed_genome(inputs, outputs, Act::SIGMOID_STEEPENED);
  for (auto& l : g.links) {
    if (l.from == g.bias_id())
      l.weight = weights[l.to - g.first_output_id()];
  }
  for (std::uint32_t o = 0; o < outputs; ++o)
    g.neurons[g.first_output_id() + o].activation = activations[o];
  v1::Genome out;
  *out.mutable_neat() = neat::to_proto(g);
  return out;
}

v1::Genome with_network(const neat::Genome& g) {
  v1::Genome out;
  *out.mutable_neat() = neat::to_proto(g);
  return out;
}

// Hand-picked DMM genes, different for every node and group.
struct Node {
  double mu, sigma2, alpha, theta;
};
Node node(int group, int i) {
  return {-0.6 + 0.4 * i, 0.1 + 0.05 * i + 0.01 * group, 0.3 + 0.1 * i,
          0.4 + 1.5 * i + 0.1 * group};
}
void add_dmm_genes(v1::Genome& g, int groups) {
  for (int group = 0; group < groups; ++group) {
    for (int i = 0; i < 4; ++i) {
      const Node n = node(group, i);
      for (double v : {n.mu, n.sigma2, n.alpha, n.theta})
        g.add_genes(v);
    }
  }
}

// The DMM by hand: sum_i alpha_i exp(-(x_i - mu_i)^2 / (2 sigma2_i)) (cos, sin) theta_i.
std::array<double, 2> group_command(int group, const std::array<double, 4>& x) {
  std::array<double, 2> c{0.0, 0.0};
  for (int i = 0; i < 4; ++i) {
    const Node n = node(group, i);
    const double a = n.alpha * std::exp(-(x[i] - n.mu) * (x[i] - n.mu) / (2.0 * n.sigma2));
    c[0] += a * std::cos(n.theta);
    c[1] += a * std::sin(n.theta);
  }
  return c;
}

double target(double command, double lo, double hi) {
  const double c = std::clamp(command, -1.0, 1.0);
  return lo + (c + 1.0) / 2.0 * (hi - lo);
}

double steepened(double x) {
  return 1.0 / (1.0 + std::exp(-4.9 * x));
}

// Per motor axis: (lo, hi) of the compiled scenario's description.
std::vector<std::array<double, 2>> axis_limits(const v1::ScenarioConfig& s) {
  std::vector<std::array<double, 2>> out;
  for (const auto& j : s.robot().description().joints()) {
    out.push_back({j.lo1(), j.hi1()});
    if (j.type() == v1::Joint::UNIVERSAL)
      out.push_back({j.lo2(), j.hi2()});
  }
  return out;
}

struct Simulated {
  v1::Result result;
  EvaluationTrace trace;
};
Simulated simulate(const v1::ScenarioConfig& scenario, const v1::Genome& g,
                   std::uint64_t seed = 1) {
  Simulated r;
  EvaluationOptions options;
  options.trace = &r.trace;
  r.result = evaluate(*compile(scenario), g, seed, options);
  return r;
}

const char* const kQuadrupedAnn =
    "scenario: {duration: 0.2, controller: {network: {mapping: ann}}}";
const char* const kQuadrupedSc = "scenario: {duration: 0.2, controller: {network: {mapping: sc}}}";
const char* const kQuadrupedIc = "scenario: {duration: 0.2, controller: {network: {mapping: ic}}}";

TEST(NetworkController, AnnOutputsSetEachAxisTarget) {
  const auto scenario = scenario_from_yaml(kQuadrupedAnn);
  std::vector<double> w;
  std::vector<neat::Activation> f;
  for (int o = 0; o < 16; ++o) {
    w.push_back(-1.5 + 0.2 * o);
    f.push_back(o % 3 == 0 ? Act::LINEAR : o % 3 == 1 ? Act::SIGMOID_STEEPENED : Act::TANH);
  }
  const Simulated r = simulate(scenario, bias_network(21, w, f));
  ASSERT_EQ(r.result.outcome(), v1::OUTCOME_OK) << r.result.error();
  const auto limits = axis_limits(scenario);
  ASSERT_EQ(limits.size(), 16u);
  for (std::size_t k : {std::size_t{0}, r.trace.time.size() - 1}) {
    for (int a = 0; a < 16; ++a) {
      // Bias 1: the output is f(w). A sigmoid's (0, 1) maps to 2y - 1,
      // anything else is clamped into [-1, 1].
      const double c = a % 3 == 0   ? std::clamp(w[a], -1.0, 1.0)
                       : a % 3 == 1 ? 2.0 * steepened(w[a]) - 1.0
                                    : std::clamp(std::tanh(w[a]), -1.0, 1.0);
      EXPECT_NEAR(r.trace.target[k * 16 + a], target(c, limits[a][0], limits[a][1]), 1e-12)
          << "axis " << a << " step " << k;
    }
  }
}

TEST(NetworkController, ScOutputDrivesEveryNodeOfItsGroup) {
  const auto scenario = scenario_from_yaml(kQuadrupedSc);
  std::vector<double> c;
  for (int g = 0; g < 8; ++g)
    c.push_back(-0.9 + 0.25 * g);
  v1::Genome genome = bias_network(21, c, std::vector<neat::Activation>(8, Act::LINEAR));
  add_dmm_genes(genome, 8);
  const Simulated r = simulate(scenario, genome);
  ASSERT_EQ(r.result.outcome(), v1::OUTCOME_OK) << r.result.error();
  const auto limits = axis_limits(scenario);
  for (int g = 0; g < 8; ++g) {
    const auto cmd = group_command(g, {c[g], c[g], c[g], c[g]});
    for (int a = 0; a < 2; ++a) {
      const int axis = 2 * g + a;
      EXPECT_NEAR(r.trace.target[axis], target(cmd[a], limits[axis][0], limits[axis][1]), 1e-12)
          << "group " << g << " axis " << a;
    }
  }
}

TEST(NetworkController, IcOutputDrivesItsOwnNode) {
  const auto scenario = scenario_from_yaml(kQuadrupedIc);
  std::vector<double> x;
  for (int o = 0; o < 32; ++o)
    x.push_back(-0.8 + 0.05 * o);
  v1::Genome genome = bias_network(21, x, std::vector<neat::Activation>(32, Act::LINEAR));
  add_dmm_genes(genome, 8);
  const Simulated r = simulate(scenario, genome);
  ASSERT_EQ(r.result.outcome(), v1::OUTCOME_OK) << r.result.error();
  const auto limits = axis_limits(scenario);
  for (int g = 0; g < 8; ++g) {
    const auto cmd = group_command(g, {x[4 * g], x[4 * g + 1], x[4 * g + 2], x[4 * g + 3]});
    for (int a = 0; a < 2; ++a) {
      const int axis = 2 * g + a;
      EXPECT_NEAR(r.trace.target[axis], target(cmd[a], limits[axis][0], limits[axis][1]), 1e-12)
          << "group " << g << " axis " << a;
    }
  }
}

// A universal hip and a hinge axle (tests/worker/ModelTest.cpp's biped).
const char* const kBiped = R"(
scenario:
  duration: 0.1
  controller: {network: {mapping: sc}}
  robot:
    description:
      torso: body
      bodies:
        - {name: body, shape: box, size: {x: 0.2, y: 0.1, z: 0.05}, mass: 1, position: {z: 0.151}}
        - {name: leg, shape: capsule, size: {x: 0.02, z: 0.09}, mass: 0.2,
           position: {x: 0.08, z: 0.0655}, touch_sensor: true}
        - {name: wheel, shape: sphere, size: {x: 0.03}, mass: 0.1, position: {x: -0.08, z: 0.031},
           touch_sensor: true}
      joints:
        - {name: hip, type: universal, parent: body, child: leg, anchor: {x: 0.08, z: 0.13},
           axis1: {y: 1}, axis2: {x: 1}, lo1: -0.5, hi1: 0.5, lo2: -0.3, hi2: 0.3,
           max_force: 2, max_speed: 5}
        - {name: axle, type: hinge, parent: body, child: wheel, anchor: {x: -0.08, z: 0.031},
           axis1: {y: 1}, lo1: -0.2, hi1: 0.6, max_force: 1, max_speed: 5}
)";

TEST(NetworkController, HingesHoldTheMiddleUnderMuscleGroups) {
  for (const char* mapping : {"sc", "ic"}) {
    const auto scenario =
        scenario_from_yaml(kBiped, {std::string("scenario.controller.network.mapping=") + mapping});
    const ModelInfo info = describe(*compile(scenario));
    // 1 sinusoid, 2 touch, 3 axis angles; one group (of 4 nodes for ic).
    ASSERT_EQ(info.network_inputs, 6);
    ASSERT_EQ(info.network_outputs, std::string(mapping) == "sc" ? 1 : 4);
    const auto n = static_cast<std::size_t>(info.network_outputs);
    v1::Genome genome =
        bias_network(6, std::vector<double>(n, 0.7), std::vector<neat::Activation>(n, Act::LINEAR));
    add_dmm_genes(genome, 1);
    const Simulated r = simulate(scenario, genome);
    ASSERT_EQ(r.result.outcome(), v1::OUTCOME_OK) << r.result.error();
    const auto cmd = group_command(0, {0.7, 0.7, 0.7, 0.7});
    EXPECT_NEAR(r.trace.target[0], target(cmd[0], -0.5, 0.5), 1e-12) << mapping;
    EXPECT_NEAR(r.trace.target[1], target(cmd[1], -0.3, 0.3), 1e-12) << mapping;
    EXPECT_DOUBLE_EQ(r.trace.target[2], 0.2) << mapping;  // the axle: (-0.2 + 0.6) / 2
  }
}

// What the network reads at each update: sin(2 pi f t), the touch flags of
// the previous step in sensor order, each axis angle scaled over [lo, hi].
TEST(NetworkController, InputsAreSinusoidTouchAndScaledAnglesInOrder) {
  const auto scenario = scenario_from_yaml(
      "scenario: {duration: 1, controller: {network: {mapping: ann, signal_frequency: 1.5}}}");
  const ModelInfo info = describe(*compile(scenario));
  ASSERT_EQ(info.network_inputs, 21);
  const Simulated r = simulate(scenario, with_network(test::random_network(21, 16, 3, 10, 3.0, 5)));
  ASSERT_EQ(r.result.outcome(), v1::OUTCOME_OK) << r.result.error();
  const EvaluationTrace& t = r.trace;
  ASSERT_EQ(t.network_inputs, 21);
  ASSERT_EQ(t.inputs.size(), t.time.size() * 21);
  const auto limits = axis_limits(scenario);
  const auto per = static_cast<std::size_t>(info.steps_per_control);
  int touching = 0;
  double angle_spread = 0.0;
  for (std::size_t k = 0; k < t.time.size(); ++k) {
    const std::size_t u = k - k % per;  // the step of the update in force
    const double* in = &t.inputs[k * 21];
    EXPECT_DOUBLE_EQ(in[0], std::sin(2.0 * std::numbers::pi * 1.5 * (static_cast<int>(u) * 0.005)))
        << k;
    for (std::size_t s = 0; s < 4; ++s) {
      const double touch = u == 0 ? 0.0 : t.touch[(u - 1) * 4 + s];
      EXPECT_EQ(in[1 + s], touch) << "step " << k << " sensor " << s;
      touching += in[1 + s] == 1.0;
    }
    for (std::size_t a = 0; a < 16; ++a) {
      const double angle = t.angle[u * 16 + a];
      const double expected = 2.0 * (angle - limits[a][0]) / (limits[a][1] - limits[a][0]) - 1.0;
      EXPECT_DOUBLE_EQ(in[5 + a], expected) << "step " << k << " axis " << a;
      angle_spread = std::max(angle_spread, std::abs(in[5 + a]));
    }
  }
  EXPECT_GT(touching, 0);         // the feet reached the ground
  EXPECT_GT(angle_spread, 0.05);  // and the joints moved
}

// Chapter 7 and 8's counts: outputs SC one per 2-DOF joint, IC 4 per joint,
// ANN one per axis; inputs sinusoid + feet + 2 angles per joint (+ the bias
// neuron, not counted in network_inputs).
TEST(NetworkController, ShapesOfTheDissertationsRobots) {
  struct Case {
    const char* robot;
    int inputs_with_bias, sc, ic, ann;
  };
  for (const Case& c : {Case{"quadruped", 22, 8, 32, 16}, Case{"hexapod", 32, 12, 48, 24}}) {
    for (const auto& [mapping, outputs] :
         {std::pair{"ann", c.ann}, std::pair{"sc", c.sc}, std::pair{"ic", c.ic}}) {
      const auto scenario =
          scenario_from_yaml(std::string("scenario: {robot: {") + c.robot +
                             ": {}}, controller: {network: {mapping: " + mapping + "}}}");
      const ModelInfo info = describe(*compile(scenario));
      EXPECT_EQ(info.network_inputs + 1, c.inputs_with_bias) << c.robot << " " << mapping;
      EXPECT_EQ(info.network_outputs, outputs) << c.robot << " " << mapping;
      EXPECT_EQ(info.genes, std::string(mapping) == "ann" ? 0 : c.sc * 16) << c.robot;
    }
  }
  for (int joints = 1; joints <= 12; ++joints) {
    for (const auto& [mapping, outputs] :
         {std::pair{"ann", 2 * joints}, std::pair{"sc", joints}, std::pair{"ic", 4 * joints}}) {
      const auto scenario = scenario_from_yaml(
          "scenario: {robot: {worm: {joints: " + std::to_string(joints) +
          "}}, controller: {network: {mapping: " + mapping + ", sensors: {sinusoid: false}}}}");
      const ModelInfo info = describe(*compile(scenario));
      EXPECT_EQ(info.network_inputs, 2 * joints + joints + 1) << joints << " " << mapping;
      EXPECT_EQ(info.network_outputs, outputs) << joints << " " << mapping;
    }
  }
}

TEST(NetworkController, GenomesThatDoNotFitAreInvalidWithOneLine) {
  const auto sc = scenario_from_yaml(kQuadrupedSc);
  const auto model = compile(sc);
  auto invalid = [&](const CompiledScenario& m, const v1::Genome& g) {
    const v1::Result r = evaluate(m, g, 1);
    EXPECT_EQ(r.outcome(), v1::OUTCOME_INVALID_GENOME) << r.error();
    EXPECT_EQ(r.fitness(), 0.0);
    EXPECT_THAT(r.error(), Not(HasSubstr("\n")));
    return r.error();
  };
  v1::Genome good = with_network(test::random_network(21, 8, 2, 4, 1.0, 3));
  add_dmm_genes(good, 8);
  ASSERT_EQ(evaluate(*model, good, 1).outcome(), v1::OUTCOME_OK);

  v1::Genome no_network = good;
  no_network.clear_neat();
  EXPECT_THAT(invalid(*model, no_network), HasSubstr("no NEAT network (genome.neat)"));

  v1::Genome wrong_shape = with_network(test::random_network(20, 9, 0, 0, 1.0, 3));
  add_dmm_genes(wrong_shape, 8);
  const std::string shape = invalid(*model, wrong_shape);
  EXPECT_THAT(shape, HasSubstr("has 20 inputs and 9 outputs"));
  EXPECT_THAT(shape, HasSubstr("the sc controller needs 21 inputs (1 sinusoid, 4 touch, "
                               "16 joint angles) and 8 outputs"));

  v1::Genome into_input = good;
  into_input.mutable_neat()->mutable_links(0)->set_to(0);  // a link into an input
  EXPECT_THAT(invalid(*model, into_input), HasSubstr("the NEAT genome is not valid"));

  v1::Genome short_dmm = good;
  short_dmm.mutable_genes()->RemoveLast();
  EXPECT_THAT(invalid(*model, short_dmm), HasSubstr("127 genes; the scenario needs 128"));

  v1::Genome bad_sigma = good;
  bad_sigma.set_genes(5, 0.0);  // sigma2 of node 1 of group 0
  EXPECT_THAT(invalid(*model, bad_sigma), HasSubstr("gene 5 (sigma2 of node 1 of muscle group 0)"));

  const auto ann = compile(scenario_from_yaml(kQuadrupedAnn));
  v1::Genome ann_genes = with_network(test::random_network(21, 16, 0, 0, 1.0, 3));
  ann_genes.add_genes(0.5);
  EXPECT_THAT(invalid(*ann, ann_genes), HasSubstr("the ann controller takes none"));
}

// docs/controllers.md, "Servo outputs": under servo_output amplitude or
// swing a position servo's output sets an oscillation at servo_frequency;
// a velocity-driven joint (the fish's flippers) keeps its speed. The fish's
// three outputs, fed by the bias only: flippers at commands 0.3 and -0.7,
// the caudal fin at `caudal`.
TEST(NetworkController, ServoOutputsSetTheAmplitudeOrSwingOfAnOscillation) {
  const double limit = 30 * std::numbers::pi / 180;  // the caudal fin's +-30 degrees
  for (const char* mapping : {"target", "amplitude", "swing"}) {
    for (double caudal : {-1.0, -0.5, 0.2, 1.0}) {
      SCOPED_TRACE(std::string(mapping) + " " + std::to_string(caudal));
      const auto scenario = scenario_from_yaml(std::string(R"(
scenario:
  duration: 1
  timestep: 0.005
  control_period: 0.005
  medium: water
  robot: {fish: {}}
  controller:
    network:
      servo_output: )") + mapping +
                                               R"(
      servo_frequency: 1.5
      sensors: {sinusoid: false, touch: false, joint_angles: false, previous_outputs: true,
                position: true, station_offset: true}
)");
      const Simulated r = simulate(
          scenario, bias_network(9, {0.3, -0.7, caudal}, {Act::LINEAR, Act::LINEAR, Act::LINEAR}));
      ASSERT_EQ(r.result.outcome(), v1::OUTCOME_OK) << r.result.error();
      const double dt = 0.005;
      double widest = 0.0;
      for (std::size_t k = 0; k < r.trace.time.size(); ++k) {
        // The targets of trace step k were set by the update at k dt.
        const double phase = 2 * std::numbers::pi * 1.5 * (static_cast<double>(k) * dt);
        const double* t = &r.trace.target[k * 3];
        ASSERT_NEAR(t[0], 0.3 * 6, 1e-12);  // rad/s
        ASSERT_NEAR(t[1], -0.7 * 6, 1e-12);
        const double expected = std::string(mapping) == "target" ? caudal * limit
                                : std::string(mapping) == "amplitude"
                                    ? (caudal + 1) / 2 * limit * std::sin(phase)
                                    : caudal * limit * (1 - std::cos(phase)) / 2;
        ASSERT_NEAR(t[2], expected, 1e-12) << "step " << k;
        widest = std::max(widest, std::abs(r.trace.angle[k * 3 + 2]));
      }
      // The fin follows: its angle reaches most of the oscillation's reach
      // (the servo at 8 rad/s keeps up with a 30 degree, 1.5 Hz sine).
      const double reach =
          std::string(mapping) == "amplitude" ? (caudal + 1) / 2 * limit : std::abs(caudal) * limit;
      EXPECT_NEAR(widest, reach, 0.1 * limit);
    }
  }
}

TEST(NetworkController, AnOscillatingServoOutputNeedsTheAnnMapping) {
  auto scenario = scenario_from_yaml(kQuadrupedSc);
  scenario.mutable_controller()->mutable_network()->set_servo_output(
      v1::NetworkControllerConfig::AMPLITUDE);
  try {
    compile(scenario);
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("controller.network.servo_output"));
    EXPECT_THAT(e.what(), Not(HasSubstr("\n")));
  }
  auto ann = scenario_from_yaml(kQuadrupedAnn);
  ann.mutable_controller()->mutable_network()->set_servo_output(v1::NetworkControllerConfig::SWING);
  EXPECT_NO_THROW(compile(ann));
  ann.mutable_controller()->mutable_network()->set_servo_frequency(0.0);
  EXPECT_THROW(compile(ann), ConfigError);
  // Through the schema, a value out of range names its key.
  try {
    scenario_from_yaml(kQuadrupedAnn, {"scenario.controller.network.servo_frequency=0"});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("servo_frequency"));
  }
}

// An evolved-size network (30 hidden neurons, recurrent links) on the SC
// hybrid: the same seed gives the same bytes, whatever ran before.
TEST(NetworkController, SameGenomeAndSeedGiveIdenticalBytes) {
  const auto scenario =
      scenario_from_yaml("scenario: {duration: 2, controller: {network: {mapping: sc}}}");
  const auto model = compile(scenario);
  v1::Genome g = with_network(test::random_network(21, 8, 30, 150, 5.0, 7));
  add_dmm_genes(g, 8);
  v1::Genome other = with_network(test::random_network(21, 8, 10, 40, 5.0, 8));
  add_dmm_genes(other, 8);
  const v1::Result first = evaluate(*model, g, 5);
  ASSERT_EQ(first.outcome(), v1::OUTCOME_OK) << first.error();
  evaluate(*model, other, 6);
  evaluate(*model, g, 9);
  const v1::Result again = evaluate(*model, g, 5);
  EXPECT_EQ(first.SerializeAsString(), again.SerializeAsString());
  EXPECT_TRUE(test::identical(first, again));
  EXPECT_GT(first.fitness(), 0.0);
}

// Random networks with weights in +-20 slam the hexapod's joints from limit
// to limit; the simulation must stay stable under every mapping.
TEST(NetworkController, RandomNetworksKeepTheHexapodStable) {
  int evaluations = 0;
  for (const char* mapping : {"ann", "sc", "ic"}) {
    const auto scenario = scenario_from_yaml(
        std::string("scenario: {robot: {hexapod: {}}, controller: {network: {mapping: ") + mapping +
        "}}}");
    const auto model = compile(scenario);
    const ModelInfo info = describe(*model);
    const int count = std::string(mapping) == "ann" ? 30 : 10;
    for (int i = 0; i < count; ++i) {
      const auto seed = static_cast<std::uint64_t>(100 + i);
      v1::Genome g = with_network(test::random_network(
          static_cast<std::uint32_t>(info.network_inputs),
          static_cast<std::uint32_t>(info.network_outputs), 1 + i % 5, 5 + i % 20, 20.0, seed));
      g.mutable_genes()->CopyFrom(test::random_genome(scenario, seed).genes());
      const v1::Result r = evaluate(*model, g, seed);
      EXPECT_EQ(r.outcome(), v1::OUTCOME_OK) << mapping << " genome " << i << ": " << r.error();
      ++evaluations;
    }
  }
  EXPECT_EQ(evaluations, 50);
  EXPECT_EQ(physics_warnings(), 0);
}

}  // namespace
}  // namespace sinew::worker
