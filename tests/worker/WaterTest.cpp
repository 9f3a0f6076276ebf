// Water (worker/src/sim/Water.hpp and its use in evaluations): closed forms
// of drag and buoyancy, the flows, the stability of the implicit drag for
// every body of the fish, and the chapter 3 fitness.

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>

#include "sim/Model.hpp"
#include "sim/Water.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/worker/Simulation.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

using test::scenario_from_yaml;

constexpr double kPi = std::numbers::pi;

// See GoldenFishEvaluation.
constexpr double kGoldenFishFitness = 0.97039049876615824;
constexpr double kGoldenFishX = -0.035683754213272363;
constexpr double kGoldenFishY = -0.018919822950485145;
constexpr double kGoldenFishZ = 1.00125257429509;
constexpr double kGoldenFishStation = 0.0296095012338418;

// One box of `mass` kg and `size` m (x y z) released at rest 50 m deep
// in still water 100 m deep, under the given water settings.
std::string falling_box(double mass, const std::string& size, const std::string& water,
                        const std::string& z_axis = "{z: 1}", const std::string& depth = "100") {
  return R"(
scenario:
  duration: 4
  physics: {stepper: exact}
  medium: water
  water: {depth: )" +
         depth + ", " + water + R"(}
  controller: {network: {sensors: {sinusoid: true, touch: false, joint_angles: false}}}
  robot:
    description:
      torso: box
      bodies:
        - {name: box, shape: box, size: )" +
         size + ", mass: " + std::to_string(mass) + ", position: {z: 50}, z_axis: " + z_axis +
         R"(}
        - {name: tab, shape: sphere, size: {x: 0.0001}, mass: 0.000001, position: {x: 0.2, z: 50}}
      joints:
        - {name: j, type: hinge, parent: box, child: tab, anchor: {x: 0.2, z: 50}, axis1: {y: 1},
           max_force: 0}
)";
}

// Speed (m/s) of the torso over the trace's last 0.1 s.
double final_speed(const EvaluationTrace& t) {
  const std::size_t n = t.time.size();
  const auto& a = t.torso_position[n - 21];
  const auto& b = t.torso_position[n - 1];
  const double d = std::sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                             (b[2] - a[2]) * (b[2] - a[2]));
  return d / (t.time[n - 1] - t.time[n - 21]);
}

EvaluationTrace at_rest(const std::string& yaml, v1::Result* result = nullptr) {
  EvaluationTrace trace;
  EvaluationOptions options;
  options.physics_only = true;
  options.trace = &trace;
  const v1::Result r = evaluate(*compile(scenario_from_yaml(yaml)), v1::Genome{}, 1, options);
  EXPECT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  if (result != nullptr)
    *result = r;
  return trace;
}

// Drag and weight balance at v_t = sqrt(2 m g / (rho Cd A)) (quadratic) or
// m g / (k A) (linear). The step's splitting (drag of the step, then
// gravity) shifts the discrete balance to c v^2 m / (m + dt c v) = m g:
// both are checked, the continuous one within that bias.
TEST(Water, ABoxFallsAtItsTerminalVelocity) {
  const double m = 1.0, g = 9.81, area = 0.01, dt = 0.005;
  const double c = 0.5 * 1000 * 1.0 * area;  // kg/m
  const double exact = std::sqrt(m * g / c);
  // Discrete fixed point: c v^2 = m g (1 + dt c v / m), solved by iteration.
  double discrete = exact;
  for (int i = 0; i < 50; ++i)
    discrete = std::sqrt(m * g * (1 + dt * c * discrete / m) / c);
  const auto t = at_rest(falling_box(m, "{x: 0.1, y: 0.1, z: 0.1}", "buoyancy: false"));
  // Within 0.5% of the discrete balance (the tab on its joint shifts it a
  // little), 2.5% of the continuous one.
  EXPECT_NEAR(final_speed(t), discrete, 5e-3 * discrete);
  EXPECT_NEAR(final_speed(t), exact, 0.025 * exact);

  const double k = 10.0, light = 0.01;  // linear law: v_t = m g / (k A)
  const auto lt =
      at_rest(falling_box(light, "{x: 0.1, y: 0.1, z: 0.1}", "buoyancy: false, drag_law: linear"));
  const double linear = light * g / (k * area);
  const double linear_discrete = linear * (1 + dt * k * area / light);
  EXPECT_NEAR(final_speed(lt), linear_discrete, 5e-3 * linear);
  EXPECT_NEAR(final_speed(lt), linear, 0.06 * linear);
}

// Buoyancy takes rho V g off the weight: a 2 kg litre box sinks as a 1 kg
// box without buoyancy does.
TEST(Water, BuoyancyTakesTheDisplacedWaterOffTheWeight) {
  const auto heavy = at_rest(falling_box(2.0, "{x: 0.1, y: 0.1, z: 0.1}", "buoyancy: true"));
  const auto light = at_rest(falling_box(1.0, "{x: 0.1, y: 0.1, z: 0.1}", "buoyancy: false"));
  EXPECT_GT(final_speed(heavy), 1.0);
  // Not equal: the 2 kg box's inertia halves its drag splitting bias.
  EXPECT_NEAR(final_speed(heavy), final_speed(light), 0.01 * final_speed(light));
  // A box lighter than the water it displaces rises and floats at the surface.
  const auto cork =
      at_rest(falling_box(0.5, "{x: 0.1, y: 0.1, z: 0.1}", "buoyancy: true", "{z: 1}", "50.2"));
  EXPECT_NEAR(cork.torso_position.back()[2], 50.2, 0.02);  // half out: its centre at the surface
}

TEST(Water, APlateEdgeOnFeelsLessDragThanFaceOn) {
  // 20 x 20 cm, 5 mm thick: face-on area 0.04 m^2, edge-on 0.001 m^2.
  const std::string plate = "{x: 0.2, y: 0.2, z: 0.005}";
  const auto face = at_rest(falling_box(0.5, plate, "buoyancy: false"));
  const auto edge = at_rest(falling_box(0.5, plate, "buoyancy: false", "{x: 1}"));
  const double ratio = final_speed(edge) / final_speed(face);
  EXPECT_GT(ratio, 5.0);                     // sqrt(0.04 / 0.001) = 6.3 for the terminal speeds
  EXPECT_NEAR(ratio, std::sqrt(40.0), 0.6);  // the edge-on plate is still accelerating a little
}

TEST(Water, ANeutrallyBuoyantBodyAtRestStaysAtRest) {
  v1::Result r;
  const auto t = at_rest(R"(
scenario:
  duration: 10
  medium: water
  robot: {fish: {}}
  controller: {network: {sensors: {sinusoid: true, touch: false, joint_angles: false}}}
)",
                         &r);
  for (const auto& p : t.torso_position) {
    ASSERT_NEAR(p[0], 0.0, 1e-9);
    ASSERT_NEAR(p[1], 0.0, 1e-9);
    ASSERT_NEAR(p[2], 1.0, 1e-9);
  }
  EXPECT_LT(r.fitness(), 1e-9);
}

// A neutrally buoyant fish at rest drifts with a constant flow, in its
// direction (from_deg says where it comes from), nearing its speed.
TEST(Water, ABodyAtRestDriftsWithTheFlow) {
  for (double from : {0.0, 90.0, 180.0, -45.0}) {
    SCOPED_TRACE("from_deg " + std::to_string(from));
    const auto t = at_rest(R"(
scenario:
  duration: 60
  medium: water
  water: {flow: {kind: constant, speed: 0.05, from_deg: )" +
                           std::to_string(from) + R"(}}
  robot: {fish: {}}
  controller: {network: {sensors: {sinusoid: true, touch: false, joint_angles: false}}}
)");
    const std::size_t n = t.time.size();
    const auto& a = t.torso_position[n - 201];
    const auto& b = t.torso_position[n - 1];
    const double vx = b[0] - a[0], vy = b[1] - a[1];  // m/s over the last second
    const double rad = from * kPi / 180.0;
    const double speed = std::hypot(vx, vy);
    EXPECT_GT(speed, 0.8 * 0.05);
    EXPECT_LT(speed, 0.05);
    // Parallel to the flow within 2 degrees (the drifting fish turns a little).
    EXPECT_NEAR(std::cos(rad) * vy - std::sin(rad) * vx, 0.0, 0.035 * speed);
    EXPECT_LT(std::cos(rad) * vx + std::sin(rad) * vy, 0.0);  // downstream
  }
}

v1::ScenarioConfig fish_scenario(const std::vector<std::string>& overrides = {}) {
  return scenario_from_yaml(R"(
scenario:
  medium: water
  robot: {fish: {}}
  controller:
    network:
      sensors: {sinusoid: false, touch: false, joint_angles: false, previous_outputs: true,
                position: true, station_offset: true}
)",
                            overrides);
}

TEST(Water, TheSweepingFlowSwingsUpTo63Point4Degrees) {
  const auto model =
      compile(fish_scenario({"scenario.water.flow.kind=sweeping", "scenario.water.flow.speed=0.1",
                             "scenario.water.flow.sweep_period=120"}));
  const WaterModel& w = model->water;
  const Vec3 start = flow_velocity(w, 0);
  EXPECT_NEAR(start[0], -0.1, 1e-15);  // from the front
  EXPECT_NEAR(start[1], 0.0, 1e-15);
  double widest = 0.0;
  for (double t = 0; t <= 120; t += 0.25) {
    const Vec3 f = flow_velocity(w, t);
    ASSERT_NEAR(f[0], -0.1, 1e-15);  // the x component stays
    widest = std::max(widest, std::abs(std::atan2(f[1], -f[0])) * 180 / kPi);
  }
  EXPECT_NEAR(widest, 63.4, 1e-9);
  EXPECT_NEAR(flow_velocity(w, 30)[1], 0.1 * std::tan(63.4 * kPi / 180), 1e-12);
  EXPECT_NEAR(flow_velocity(w, 90)[1], -0.1 * std::tan(63.4 * kPi / 180), 1e-12);
}

// x-force (N s) the fish's caudal fin gives over `cycles` strokes with its
// hinge held still: the fin turns about its front edge by theta(t).
template <typename Stroke>
std::array<double, 2> fin_impulse(const CompiledScenario& model, Stroke theta, double period) {
  const int fin = 3;  // caudal
  const BodyWater& body = model.water.bodies[fin];
  const double half = model.bodies[fin].size[0] / 2;
  const double h = 1e-5;
  double net = 0.0, total = 0.0;
  for (double t = 0; t < period; t += h) {
    const double a = theta(t);
    const double rate = (theta(t + h / 2) - theta(t - h / 2)) / h;
    Vec6 u;  // body frame: the centre moves on a circle of radius `half`
    u << 0, -rate * half, 0, 0, 0, rate;
    Vec6 f = Vec6::Zero();
    drag_wrench(model.water, body, u, 0.0, nullptr, 0.0, f);  // dt 0: the law itself
    const double fx = std::cos(a) * f[0] - std::sin(a) * f[1];
    net += fx * h;
    total += std::abs(fx) * h;
  }
  return {net, total};
}

TEST(Water, ASymmetricStrokeGivesNoThrustAnAsymmetricOneDoes) {
  const double amplitude = 0.5, period = 1.0;
  auto symmetric = [&](double t) { return amplitude * std::sin(2 * kPi * t / period); };
  // Out to +amplitude in 80% of the period, back in 20%: a fast return.
  auto asymmetric = [&](double t) {
    const double s = std::fmod(t + period, period) / period;
    return s < 0.8 ? amplitude * s / 0.8 : amplitude * (1 - s) / 0.2;
  };
  const auto model = compile(fish_scenario());
  const auto sym = fin_impulse(*model, symmetric, period);
  EXPECT_GT(sym[1], 1e-4);
  EXPECT_LT(std::abs(sym[0]), 1e-6 * sym[1]);
  const auto asym = fin_impulse(*model, asymmetric, period);
  EXPECT_GT(asym[0], 0.3 * asym[1]);  // forward (+x): the fin points back

  // Under the linear law a stroke's net force is zero whatever its timing
  // (docs/physics.md, "Limits").
  const auto linear = compile(fish_scenario({"scenario.water.drag_law=linear"}));
  const auto lin = fin_impulse(*linear, asymmetric, period);
  EXPECT_GT(lin[1], 1e-5);
  EXPECT_LT(std::abs(lin[0]), 1e-3 * lin[1]);
}

// Can the fish beat the chapter 3 flow at all? With drag only, thrust comes
// from the fin's return strokes towards the axis being faster than its
// outward strokes. The best such stroke the servo allows (out at half its
// top speed, back at its top speed, to both sides) must push harder than
// the water pulls on the whole fish held still against the trial 1 flow;
// docs/physics.md, "Limits", quotes both numbers.
TEST(Water, TheCaudalFinCanOutpushTheChapter3Flow) {
  const v1::ScenarioConfig scenario = fish_scenario();
  const v1::FishConfig& fish = scenario.robot().fish();
  const auto model = compile(scenario);
  const double amplitude = fish.caudal_limit_deg() * kPi / 180;
  const double fast = fish.caudal_max_speed(), slow = fast / 2;
  const double out = amplitude / slow, back = amplitude / fast, half = out + back;
  // 0 -> +amplitude slowly, back to 0 fast, then the same to -amplitude.
  auto stroke = [&](double t) {
    double s = std::fmod(t + 2 * half, 2 * half);
    const double side = s < half ? 1.0 : -1.0;
    s = std::fmod(s, half);
    return side * (s < out ? slow * s : amplitude - fast * (s - out));
  };
  const double thrust = fin_impulse(*model, stroke, 2 * half)[0] / (2 * half);

  const double flow = scenario.water().flow().speed();  // the configs' 2 cm/s
  double drag = 0.0;
  for (const BodyWater& body : model->water.bodies) {
    Vec6 u;
    u << flow, 0, 0, 0, 0, 0;  // the fish still, the water coming from its front
    Vec6 f = Vec6::Zero();
    drag_wrench(model->water, body, u, 0.0, nullptr, 0.0, f);
    drag -= f[0];
  }
  EXPECT_NEAR(drag, 1.96e-3, 0.05e-3);  // N
  EXPECT_GT(thrust, 1.5 * drag) << "thrust " << thrust << " N";
}

// The implicit drag never adds kinetic energy, for every body of the fish
// at speeds far beyond any it reaches and the largest coefficients the
// schema allows; explicit drag would (dt c |v| / m >= 2).
TEST(Water, ImplicitDragNeverAddsEnergyToAnyBodyOfTheFish) {
  const auto model = compile(
      fish_scenario({"scenario.water.drag_coefficient=100", "scenario.water.face_divisions=8"}));
  Rng rng(3);
  int explicit_gains = 0;
  for (std::size_t b = 0; b < model->bodies.size(); ++b) {
    const BodyWater& body = model->water.bodies[b];
    for (int i = 0; i < 200; ++i) {
      Vec6 u;
      for (int c = 0; c < 3; ++c) {
        u[c] = rng.uniform(-20, 20);        // m/s
        u[3 + c] = rng.uniform(-500, 500);  // rad/s
      }
      Vec6 f = Vec6::Zero();
      ASSERT_TRUE(drag_wrench(model->water, body, u, 0.005, nullptr, 0.0, f));
      const Vec6 next = u + body.mass.inverse() * f * 0.005;
      const double before = u.dot(body.mass * u);
      EXPECT_LE(next.dot(body.mass * next), before) << model->bodies[b].name;
      Vec6 law = Vec6::Zero();
      drag_wrench(model->water, body, u, 0.0, nullptr, 0.0, law);
      const Vec6 explicit_next = u + body.mass.inverse() * law * 0.005;
      explicit_gains += explicit_next.dot(body.mass * explicit_next) > before;
    }
  }
  EXPECT_GT(explicit_gains, 100);
}

// The same extremes in a whole evaluation: the flippers spin at 300 rad/s
// in water with Cd 100 and the evaluation ends OK.
TEST(Water, TheFishStaysStableAtTheExtremesOfTheSchema) {
  const auto scenario = fish_scenario(
      {"scenario.water.drag_coefficient=100", "scenario.water.face_divisions=8",
       "scenario.robot.fish.flipper_max_speed=300", "scenario.robot.fish.caudal_max_speed=300",
       "scenario.robot.fish.max_force=1", "scenario.duration=2"});
  const auto model = compile(scenario);
  for (std::uint64_t s = 1; s <= 5; ++s) {
    const auto g = test::random_network(9, 3, 2, 6, 20.0, s);
    v1::Genome genome;
    *genome.mutable_neat() = neat::to_proto(g);
    const v1::Result r = evaluate(*model, genome, s);
    EXPECT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  }
}

// 500 random networks (up to 4 hidden neurons, recurrent links, weights
// up to +-20, so commands slam between the limits) drive the fish for 3 s
// in the trial 4 flow: none blows up, and most move it.
// The survey is 500 genomes in the release suite (3 s there); the sanitizer
// build, some 80 times slower, runs the first 25 of them for memory errors.
constexpr std::uint64_t kSurveyedFish = test::kSanitizerBuild ? 25 : 500;

TEST(Water, FiveHundredRandomFishGenomesNeverBlowUp) {
  const auto scenario = fish_scenario({"scenario.duration=3", "scenario.water.flow.kind=constant",
                                       "scenario.water.flow.from_deg=-45"});
  const auto model = compile(scenario);
  int moved = 0;
  for (std::uint64_t s = 1; s <= kSurveyedFish; ++s) {
    const auto g = test::random_network(9, 3, static_cast<int>(s % 5), static_cast<int>(s % 9),
                                        s % 2 ? 20.0 : 3.0, s);
    v1::Genome genome;
    *genome.mutable_neat() = neat::to_proto(g);
    const v1::Result r = evaluate(*model, genome, s);
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << "genome " << s << ": " << r.error();
    moved += metric(r, "distance") > 0.01;
  }
  EXPECT_GT(moved, static_cast<int>(kSurveyedFish / 2));
}

// Golden values: a fixed fish genome and seed in the trial 1 flow, 4 s with
// a 2 s transient. Any change to the water, the fish or the fitness changes
// them; update them only deliberately, saying why in the commit. Recorded
// on Debian 12 x86-64, libode 0.16.2.
TEST(Water, GoldenFishEvaluation) {
  const auto scenario =
      fish_scenario({"scenario.objective=station_keeping", "scenario.duration=4",
                     "scenario.station_keeping.transient=2", "scenario.water.flow.kind=constant",
                     "scenario.control_period=0.005"});
  v1::Genome genome;
  *genome.mutable_neat() = neat::to_proto(test::random_network(9, 3, 3, 8, 3.0, 11));
  const v1::Result r = evaluate(*compile(scenario), genome, 42);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  const auto exact = [](double v) {
    std::ostringstream s;
    s << std::setprecision(17) << v;
    return s.str();
  };
  EXPECT_EQ(r.fitness(), kGoldenFishFitness) << exact(r.fitness());
  EXPECT_EQ(metric(r, "final_torso_x"), kGoldenFishX) << exact(metric(r, "final_torso_x"));
  EXPECT_EQ(metric(r, "final_torso_y"), kGoldenFishY) << exact(metric(r, "final_torso_y"));
  EXPECT_EQ(metric(r, "final_torso_z"), kGoldenFishZ) << exact(metric(r, "final_torso_z"));
  EXPECT_EQ(metric(r, "mean_station_distance"), kGoldenFishStation)
      << exact(metric(r, "mean_station_distance"));
}

// Chapter 3's fitness: a fish at rest in still water earns 1 - d / R at
// every sample, so the station's distance d sets it exactly.
TEST(StationKeeping, TheFitnessIsTheMeanRewardOverTheSamples) {
  auto fitness = [](double x, double y, double z) {
    const auto scenario =
        fish_scenario({"scenario.objective=station_keeping", "scenario.duration=2",
                       "scenario.station_keeping.transient=1",
                       "scenario.station_keeping.station.x=" + std::to_string(x),
                       "scenario.station_keeping.station.y=" + std::to_string(y),
                       "scenario.station_keeping.station.z=" + std::to_string(z)});
    EvaluationOptions options;
    options.physics_only = true;
    const v1::Result r = evaluate(*compile(scenario), v1::Genome{}, 1, options);
    EXPECT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
    EXPECT_EQ(metric(r, "station_samples"), 4);  // at 1.25, 1.5, 1.75, 2 s
    return r.fitness();
  };
  EXPECT_NEAR(fitness(0, 0, 0), 1.0, 1e-9);
  EXPECT_NEAR(fitness(0.5, 0, 0), 0.5, 1e-9);
  EXPECT_NEAR(fitness(0, -0.3, 0.4), 0.5, 1e-9);
  EXPECT_EQ(fitness(2, 0, 0), 0.0);
}

TEST(StationKeeping, ADriftingFishLosesFitnessOverTheSamples) {
  const auto scenario =
      fish_scenario({"scenario.objective=station_keeping", "scenario.duration=40",
                     "scenario.station_keeping.transient=20", "scenario.water.flow.kind=constant",
                     "scenario.water.flow.speed=0.05", "scenario.station_keeping.reward_radius=5"});
  EvaluationOptions options;
  options.physics_only = true;
  const v1::Result r = evaluate(*compile(scenario), v1::Genome{}, 1, options);
  ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << r.error();
  const double mean = metric(r, "mean_station_distance");
  EXPECT_GT(mean, 0.5);
  EXPECT_GT(metric(r, "final_station_distance"), mean);
  EXPECT_NEAR(r.fitness(), 1.0 - mean / 5, 1e-9);  // never beyond the radius here
}

// docs/study-station.md, "Nine inputs are enough": the trial 1 clock
// champion with its clock input replaced by two hidden neurons that
// oscillate by themselves (self-loops 0.857, cross links -+0.031, about 1 Hz):
// a network of chapter 3's nine inputs. It holds station in the reduced
// study's trial 1; with the two cross links cut it no longer oscillates and
// drifts further than a motionless fish. So the nine inputs suffice, and
// what NEAT's nine-input runs lack is the oscillator.
TEST(StationKeeping, ANineInputNetworkWithATwoNeuronOscillatorHoldsStation) {
  const auto config =
      load_experiment(test::source_dir() / "configs/chapter3/trial1_front.yaml",
                      {parse_override("scenario.duration=30"),
                       parse_override("scenario.station_keeping.transient=15"),
                       parse_override("scenario.station_keeping.reward_radius=0.3")});
  const auto model = compile(compile_scenario(config.scenario()));
  v1::Genome genome;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(
                  test::read_file(test::source_dir() /
                                  "docs/results/station-clock/nine-input-oscillator.genome.json"),
                  &genome)
                  .ok());
  ASSERT_EQ(genome.neat().inputs(), 9u);

  const v1::Result holding = evaluate(*model, genome, 0);
  ASSERT_EQ(holding.outcome(), v1::OUTCOME_OK) << holding.error();
  EXPECT_GT(holding.fitness(), 0.95);
  EXPECT_LT(metric(holding, "mean_station_distance"), 0.015);  // m

  constexpr std::uint32_t kA = 100000;  // the oscillator's two neurons
  constexpr std::uint32_t kB = 100001;
  int cut = 0;
  for (v1::NeatLinkGene& l : *genome.mutable_neat()->mutable_links()) {
    if ((l.from() == kA && l.to() == kB) || (l.from() == kB && l.to() == kA)) {
      l.set_weight(0.0);
      ++cut;
    }
  }
  ASSERT_EQ(cut, 2);
  const v1::Result still = evaluate(*model, genome, 0);
  ASSERT_EQ(still.outcome(), v1::OUTCOME_OK) << still.error();
  EXPECT_LT(still.fitness(), 0.2);
  EXPECT_GT(metric(still, "mean_station_distance"), 0.2);
}

TEST(StationKeeping, ATransientThatLeavesNoSampleIsAConfigError) {
  // The master's check: a 60 s transient in a 5 s evaluation.
  try {
    fish_scenario({"scenario.objective=station_keeping"});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.station_keeping.transient"), std::string::npos)
        << e.what();
  }
  // The worker's, for a scenario that did not come through the master.
  auto scenario = fish_scenario();
  scenario.set_objective(v1::ScenarioConfig::STATION_KEEPING);
  EXPECT_THROW(compile(scenario), ConfigError);
  scenario.set_duration(60.25);
  EXPECT_NO_THROW(compile(scenario));  // one sample, at 60.25 s
}

}  // namespace
}  // namespace sinew::worker
