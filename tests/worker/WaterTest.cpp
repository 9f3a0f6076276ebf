// Water (worker/src/sim/Water.hpp and its use in evaluations): closed forms
// of drag and buoyancy, the flows, the stability of the implicit drag for
// every body of the fish, and the chapter 3 fitness.

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "sim/Model.hpp"
#include "sim/Water.hpp"
#include "sim/World.hpp"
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

// The water's velocity `world` (m/s, world frame) in a body's own frame, at
// the body's starting orientation (World turns a `rotated` body with
// dRFromZAxis, and leaves the others in the world's axes).
Vec3 in_body_frame(const BodyModel& body, const Vec3& world) {
  if (!body.rotated)
    return world;
  dMatrix3 r;  // row-major 3 x 4: the body's axes are its columns
  dRFromZAxis(r, body.z_axis[0], body.z_axis[1], body.z_axis[2]);
  Vec3 local{};
  for (int c = 0; c < 3; ++c)
    local[c] = r[0 * 4 + c] * world[0] + r[1 * 4 + c] * world[1] + r[2 * 4 + c] * world[2];
  return local;
}

// Drag (N, against the motion) on the whole fish held still at its start
// pose, the water coming at `speed` from `from` (a unit vector, world frame).
double still_fish_drag(const CompiledScenario& model, const Vec3& from, double speed) {
  double drag = 0.0;
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    // The fish moves into the water: its velocity relative to the water is
    // `from` x speed.
    const Vec3 v =
        in_body_frame(model.bodies[b], {from[0] * speed, from[1] * speed, from[2] * speed});
    Vec6 u;
    u << v[0], v[1], v[2], 0, 0, 0;
    Vec6 f = Vec6::Zero();
    drag_wrench(model.water, model.water.bodies[b], u, 0.0, nullptr, 0.0, f);
    drag -= (f[0] * v[0] + f[1] * v[1] + f[2] * v[2]) / speed;
  }
  return drag;
}

// Can the fish beat the chapter 3 flow at all, with its hinge held still?
// With drag only and the hinge fixed, thrust comes from the fin's return
// strokes towards the axis being faster than its outward strokes. The best
// such stroke the servo allows (out at half its top speed, back at its top
// speed, to both sides) must push harder than the water pulls on the whole
// fish held still against the trial 1 flow, nose-on: the capsule's long
// axis is the world's x (its own z, common/src/robots/Fish.cpp), so the
// flow from the front meets its round end and the fins' edges. Side-on it
// would meet the capsule's side. docs/physics.md, "Limits", quotes the
// numbers; the free fish (FreeFish below) swims on other terms.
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
  const double nose_on = still_fish_drag(*model, {1, 0, 0}, flow);
  const double side_on = still_fish_drag(*model, {0, 1, 0}, flow);
  // Nose-on every patch meets the flow head-on, so the quadratic law's
  // closed form holds: rho Cd v^2 / 2 x the frontal area, the capsule's end
  // (pi r^2), the caudal fin's edge (height x thickness) and the two
  // flippers' leading edges (span x thickness).
  const double r = model->bodies[0].size[0];
  const auto& caudal = model->bodies[3].size;
  const auto& flipper = model->bodies[1].size;
  const double frontal = kPi * r * r + caudal[1] * caudal[2] + 2 * flipper[1] * flipper[2];
  EXPECT_NEAR(nose_on,
              0.5 * scenario.water().density() * scenario.water().drag_coefficient() * flow * flow *
                  frontal,
              1e-12);
  EXPECT_NEAR(nose_on, 1.15e-3, 0.01e-3);  // N, as docs/physics.md says
  EXPECT_NEAR(side_on, 2.16e-3, 0.01e-3);  // the capsule's side (2 r L more) and the fins' faces
  EXPECT_GT(thrust, 3.5 * nose_on) << "thrust " << thrust << " N";
}

// The free fish: recoil included. The 3-D fish of trial 1 (2 cm/s from the
// front) with its caudal fin's servo driven by a prescribed stroke of time
// (rad), its flippers held at 0 rad/s, stepped as an evaluation steps it.
// Returns the centre of mass's mean velocity (m/s, world x and y; +x is
// upstream) from `from` to `to` s, and how far the body's nose turned
// from +x (rad) at `to`.
struct FreeSwim {
  double vx = 0.0, vy = 0.0, heading = 0.0;
};

template <typename Stroke>
FreeSwim free_fish(const CompiledScenario& model, Stroke caudal, double from, double to) {
  init_physics();
  dRandSetSeed(1);
  World world(model);
  const auto axes = static_cast<std::size_t>(model.motor_axes);
  std::vector<double> angles(axes, 0.0), targets(axes, 0.0);
  int fin = -1;
  for (const JointModel& j : model.joints)
    if (j.name == "caudal")
      fin = j.first_axis;
  EXPECT_GE(fin, 0);
  const double dt = model.control.timestep;
  const auto first = static_cast<int>(std::lround(from / dt));
  const auto last = static_cast<int>(std::lround(to / dt));
  Vec3 a{};
  for (int k = 0; k < last; ++k) {
    if (k == first)
      a = world.centre_of_mass();
    const Blowup b = world.find_blowup();
    EXPECT_FALSE(b) << "body " << b.body << " at step " << k;
    if (b)
      return {};
    world.read_angles(angles.data());
    targets[static_cast<std::size_t>(fin)] = caudal(k * dt);
    world.actuate(targets.data(), angles.data());
    world.apply_water(k * dt);
    world.collide();
    world.step();
  }
  const Vec3 e = world.centre_of_mass();
  double pose[7];
  world.pose(0, pose);  // the capsule: its local z is the nose's direction
  const double w = pose[3], x = pose[4], y = pose[5], z = pose[6];
  const double nose_x = 2 * (x * z + w * y), nose_y = 2 * (y * z - w * x);
  return {(e[0] - a[0]) / (to - from), (e[1] - a[1]) / (to - from), std::atan2(nose_y, nose_x)};
}

// docs/physics.md, "The free fish": symmetric strokes of the caudal fin,
// +-30 degrees, on the free fish. On a fixed hinge they make no thrust
// (ASymmetricStrokeGivesNoThrustAnAsymmetricOneDoes); free, the body's
// recoil changes that. The table in the docs is this test's output.
TEST(FreeFish, SymmetricCaudalStrokesAgainstTheStillFish) {
  const auto config =
      load_experiment(test::source_dir() / "configs/chapter3/trial1_front.yaml", {});
  const auto model = compile(compile_scenario(config.scenario()));
  const double amplitude = config.scenario().robot().fish().caudal_limit_deg() * kPi / 180;
  const double top = config.scenario().robot().fish().caudal_max_speed();
  const double from = 30, to = 60;
  const FreeSwim still = free_fish(
      *model, [](double) { return 0.0; }, from, to);
  auto sine = [&](double hz) {
    return free_fish(
        *model, [&](double t) { return amplitude * std::sin(2 * kPi * hz * t); }, from, to);
  };
  // The servo's triangle: the target itself moves at the servo's top speed
  // between the stops, so the fin follows it at that speed both ways.
  const double period = 4 * amplitude / top;
  const FreeSwim triangle = free_fish(
      *model,
      [&](double t) {
        const double s = std::fmod(t, period) / period;  // 0 -> +A -> 0 -> -A -> 0
        return amplitude * (s < 0.25 ? 4 * s : s < 0.75 ? 2 - 4 * s : 4 * s - 4);
      },
      from, to);
  const FreeSwim s1 = sine(1), s2 = sine(2), s24 = sine(2.4);
  // The fixed hinge's best stroke (TheCaudalFinCanOutpushTheChapter3Flow):
  // out at half the top speed, back at the top speed, to both sides.
  const double out = amplitude / (top / 2), back = amplitude / top, half = out + back;
  auto paddle_stroke = [&](double t) {
    double s = std::fmod(t, 2 * half);
    const double side = s < half ? 1.0 : -1.0;
    s = std::fmod(s, half);
    return side * (s < out ? top / 2 * s : amplitude - top * (s - out));
  };
  const FreeSwim paddle = free_fish(*model, paddle_stroke, from, to);
  // Algorithm 1's linear law, k = 10 N s/m^3.
  v1::ScenarioConfig linear_config = config.scenario();
  linear_config.mutable_water()->set_drag_law(v1::WaterConfig::LINEAR);
  const auto linear = compile(compile_scenario(linear_config));
  const FreeSwim linear_still = free_fish(
      *linear, [](double) { return 0.0; }, from, to);
  const FreeSwim linear_triangle = free_fish(
      *linear,
      [&](double t) {
        const double s = std::fmod(t, period) / period;
        return amplitude * (s < 0.25 ? 4 * s : s < 0.75 ? 2 - 4 * s : 4 * s - 4);
      },
      from, to);
  for (const auto& [name, r] :
       {std::pair{"still", still}, std::pair{"sine 1 Hz", s1}, std::pair{"sine 2 Hz", s2},
        std::pair{"sine 2.4 Hz", s24}, std::pair{"triangle", triangle}, std::pair{"paddle", paddle},
        std::pair{"linear still", linear_still}, std::pair{"linear triangle", linear_triangle}})
    std::printf("free fish %-16s vx %+8.3f mm/s  vy %+8.3f mm/s  heading %+7.2f deg\n", name,
                r.vx * 1e3, r.vy * 1e3, r.heading * 180 / kPi);

  const double flow = config.scenario().water().flow().speed();
  EXPECT_LT(still.vx, -0.5 * flow);  // the still fish drifts downstream
  // Free, every symmetric stroke slows the drift (on a fixed hinge they make
  // no thrust), the more the faster the fin moves: a 1 Hz sine least, the
  // servo's triangle (its top speed throughout) most.
  EXPECT_GT(s1.vx, still.vx);
  EXPECT_GT(s2.vx, s1.vx);
  EXPECT_GT(s24.vx, s2.vx);
  EXPECT_GT(triangle.vx, s24.vx);
  // None holds the 3-D fish against the trial 1 flow; the fixed hinge's
  // asymmetric stroke swims upstream.
  EXPECT_LT(triangle.vx, 0.0);
  EXPECT_GT(paddle.vx, 0.0);
  // The strokes keep the fish heading into the flow, within 5 degrees.
  for (const FreeSwim& r : {s1, s2, s24, triangle, paddle})
    EXPECT_LT(std::abs(r.heading), 5 * kPi / 180);
  // Under Algorithm 1's linear law the triangle gains less than a tenth of
  // what it gains under the quadratic one (here it drifts faster than the
  // still fish).
  EXPECT_LT(linear_triangle.vx - linear_still.vx, 0.1 * (triangle.vx - still.vx));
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

// docs/study-station.md, "The third output governs oscillation": the last
// generation's champion of seed 5 (trial 1) of the reduced study under
// servo_output amplitude (2.4 Hz), nine inputs and no clock. Under that
// mapping it stays near the station; the same genome read as target angles,
// today's default, does not; a fin beating at full amplitude with no
// network at all (every output fed by the bias) beats the still fish but
// not the champion; and the champion loses its margin when its commands are
// held for 10 ms instead of 5: its extra thrust rides on a flicker of its
// amplitude command at every update.
TEST(StationKeeping, AnEvolvedChampionOfTheAmplitudeMappingKeepsStation) {
  auto scenario = [](const std::vector<std::string>& more) {
    std::vector<ConfigOverride> o = {
        parse_override("scenario.duration=30"),
        parse_override("scenario.station_keeping.transient=15"),
        parse_override("scenario.station_keeping.reward_radius=0.3"),
        parse_override("scenario.controller.network.servo_frequency=2.4")};
    for (const auto& m : more)
      o.push_back(parse_override(m));
    return compile(compile_scenario(
        load_experiment(test::source_dir() / "configs/chapter3/trial1_front.yaml", o).scenario()));
  };
  v1::Genome champion;
  ASSERT_TRUE(
      google::protobuf::util::JsonStringToMessage(
          test::read_file(test::source_dir() /
                          "docs/results/station-oscillation/trial1-amplitude-seed5.genome.json"),
          &champion)
          .ok());
  ASSERT_EQ(champion.neat().inputs(), 9u);
  const auto amplitude = scenario({"scenario.controller.network.servo_output=amplitude"});
  const v1::Result held = evaluate(*amplitude, champion, 0);
  ASSERT_EQ(held.outcome(), v1::OUTCOME_OK) << held.error();
  EXPECT_GT(held.fitness(), 0.8);
  EXPECT_LT(metric(held, "mean_station_distance"), 0.06);  // m

  EvaluationOptions still_options;
  still_options.physics_only = true;
  const double still = evaluate(*amplitude, v1::Genome{}, 0, still_options).fitness();
  EXPECT_GT(held.fitness(), still + 0.4);

  const v1::Result as_targets = evaluate(*scenario({}), champion, 0);
  ASSERT_EQ(as_targets.outcome(), v1::OUTCOME_OK) << as_targets.error();
  EXPECT_LT(as_targets.fitness(), still);

  v1::Genome beat;  // the caudal output 1 (full amplitude), the flippers 0
  neat::Genome bias = neat::seed_genome(9, 3, v1::NeatNeuronGene::LINEAR);
  for (auto& l : bias.links)
    l.weight = l.from == bias.bias_id() && l.to == bias.first_output_id() + 2 ? 1.0 : 0.0;
  *beat.mutable_neat() = neat::to_proto(bias);
  const double beating = evaluate(*amplitude, beat, 0).fitness();
  EXPECT_GT(beating, still);
  EXPECT_LT(beating, held.fitness() - 0.2);

  const auto slower = scenario(
      {"scenario.controller.network.servo_output=amplitude", "scenario.control_period=0.01"});
  EXPECT_LT(evaluate(*slower, champion, 0).fitness(), beating);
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
