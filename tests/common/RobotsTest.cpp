// The hexapod, worm and fish generators: structure, limits, the worm's
// invariants (total size and mass whatever its joint count) and the fish's
// prototype dimensions and neutral buoyancy.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/robots/Fish.hpp"
#include "sinew/common/robots/Hexapod.hpp"
#include "sinew/common/robots/Hopper.hpp"
#include "sinew/common/robots/Worm.hpp"

namespace sinew {
namespace {

constexpr double kPi = std::numbers::pi;

int motor_axes(const v1::RobotDescription& r) {
  int axes = 0;
  for (const auto& j : r.joints())
    axes += j.type() == v1::Joint::UNIVERSAL ? 2 : 1;
  return axes;
}

const v1::Body& body(const v1::RobotDescription& r, const std::string& name) {
  for (const auto& b : r.bodies()) {
    if (b.name() == name)
      return b;
  }
  throw std::runtime_error("no body " + name);
}

v1::ScenarioConfig compiled(const std::string& yaml) {
  return compile_scenario(parse_experiment(yaml, "test.yaml").scenario());
}

TEST(Hexapod, HasTwelveJointsAndTwentyFourAxesInLegOrder) {
  const auto r = make_hexapod(v1::HexapodConfig{});
  EXPECT_EQ(r.bodies_size(), 13);  // torso + 6 x (upper, lower)
  ASSERT_EQ(r.joints_size(), 12);
  EXPECT_EQ(motor_axes(r), 24);
  EXPECT_EQ(r.torso(), "torso");
  EXPECT_TRUE(r.self_collision());
  const char* legs[] = {"front_left",   "front_right", "middle_left",
                        "middle_right", "rear_left",   "rear_right"};
  for (int l = 0; l < 6; ++l) {
    const std::string leg = legs[l];
    EXPECT_EQ(r.joints(2 * l).name(), leg + "_hip");
    EXPECT_EQ(r.joints(2 * l).parent(), "torso");
    EXPECT_EQ(r.joints(2 * l).child(), leg + "_upper");
    EXPECT_EQ(r.joints(2 * l + 1).name(), leg + "_knee");
    EXPECT_EQ(r.joints(2 * l + 1).parent(), leg + "_upper");
    EXPECT_EQ(r.joints(2 * l + 1).child(), leg + "_lower");
    EXPECT_TRUE(body(r, leg + "_lower").touch_sensor()) << leg;
    EXPECT_FALSE(body(r, leg + "_upper").touch_sensor()) << leg;
  }
  EXPECT_FALSE(body(r, "torso").touch_sensor());
  for (const auto& j : r.joints()) {
    EXPECT_EQ(j.type(), v1::Joint::UNIVERSAL);
    EXPECT_DOUBLE_EQ(j.lo1(), -kPi / 2) << j.name();  // SPEC ch. 7: +-90 degrees
    EXPECT_DOUBLE_EQ(j.hi1(), kPi / 2) << j.name();
    EXPECT_DOUBLE_EQ(j.lo2(), -kPi / 2) << j.name();
    EXPECT_DOUBLE_EQ(j.hi2(), kPi / 2) << j.name();
  }
}

TEST(Hexapod, FeetStartJustAboveTheGroundAndLegsOutsideTheTorso) {
  const v1::HexapodConfig cfg;
  const auto r = make_hexapod(cfg);
  const auto& torso = body(r, "torso");
  for (const auto& b : r.bodies()) {
    if (b.shape() != v1::Body::CAPSULE)
      continue;
    EXPECT_GT(std::abs(b.position().y()), cfg.torso_width() / 2) << b.name();
    if (b.touch_sensor()) {
      const double foot = b.position().z() - b.size().z() / 2 - b.size().x();
      EXPECT_NEAR(foot, 0.001, 1e-12) << b.name();
    }
  }
  double mass = 0.0;
  for (const auto& b : r.bodies())
    mass += b.mass();
  EXPECT_NEAR(mass, 3.0, 1e-12);  // 1.5 kg torso + 6 x (0.15 + 0.10) kg
  EXPECT_NEAR(torso.position().z(), 0.221, 1e-12);
}

TEST(Hexapod, LimitsForceAndSpeedFollowTheConfig) {
  v1::HexapodConfig cfg;
  cfg.set_hip_limit_deg(45);
  cfg.set_knee_limit_deg(30);
  cfg.set_max_force(1.25);
  cfg.set_max_speed(4);
  const auto r = make_hexapod(cfg);
  for (int i = 0; i < r.joints_size(); ++i) {
    const auto& j = r.joints(i);
    const double limit = (i % 2 == 0 ? 45.0 : 30.0) * kPi / 180.0;
    EXPECT_DOUBLE_EQ(j.lo1(), -limit) << j.name();
    EXPECT_DOUBLE_EQ(j.hi1(), limit) << j.name();
    EXPECT_DOUBLE_EQ(j.lo2(), -limit) << j.name();
    EXPECT_DOUBLE_EQ(j.hi2(), limit) << j.name();
    EXPECT_EQ(j.max_force(), 1.25);
    EXPECT_EQ(j.max_speed(), 4);
  }
}

TEST(Hexapod, IsAConfigKeyAndDrivesTwelveMuscleGroups) {
  const auto s = compiled("scenario:\n  robot:\n    hexapod: {}\n");
  ASSERT_TRUE(s.robot().has_description());
  EXPECT_EQ(s.robot().description().joints_size(), 12);
  EXPECT_EQ(gene_layout(s).genes.size(), 12u * 4u * 4u);  // groups x nodes x parameters
}

TEST(Worm, HasNJointsAndNPlusOneSegmentsForEveryJointCount) {
  for (int n = 1; n <= 12; ++n) {
    v1::WormConfig cfg;
    cfg.set_joints(n);
    const auto r = make_worm(cfg);
    ASSERT_EQ(r.joints_size(), n);
    ASSERT_EQ(r.bodies_size(), n + 1);
    EXPECT_EQ(motor_axes(r), 2 * n);
    EXPECT_FALSE(r.self_collision());
    EXPECT_EQ(r.torso(), "segment_" + std::to_string(n / 2));
    for (int i = 0; i < n; ++i) {
      const auto& j = r.joints(i);
      EXPECT_EQ(j.type(), v1::Joint::UNIVERSAL);
      EXPECT_EQ(j.parent(), "segment_" + std::to_string(i));
      EXPECT_EQ(j.child(), "segment_" + std::to_string(i + 1));
      // Both axes perpendicular to the long axis (x), and to each other.
      EXPECT_EQ(j.axis1().x(), 0.0);
      EXPECT_EQ(j.axis2().x(), 0.0);
      EXPECT_EQ(j.axis1().y() * j.axis2().y() + j.axis1().z() * j.axis2().z(), 0.0);
      EXPECT_DOUBLE_EQ(j.lo1(), -kPi / 2);  // SPEC ch. 8: +-90 degrees
      EXPECT_DOUBLE_EQ(j.hi1(), kPi / 2);
      EXPECT_DOUBLE_EQ(j.lo2(), -kPi / 2);
      EXPECT_DOUBLE_EQ(j.hi2(), kPi / 2);
      // The anchor is on the face the two segments share.
      const auto& a = body(r, j.parent());
      const auto& b = body(r, j.child());
      EXPECT_NEAR(j.anchor().x(), a.position().x() - a.size().x() / 2, 1e-12);
      EXPECT_NEAR(j.anchor().x(), b.position().x() + b.size().x() / 2, 1e-12);
      EXPECT_EQ(j.anchor().z(), a.position().z());
    }
    for (const auto& b : r.bodies())
      EXPECT_TRUE(b.touch_sensor()) << "n " << n << " " << b.name();
  }
}

TEST(Worm, KeepsItsTotalMassLengthWidthAndHeightAtEveryJointCount) {
  v1::WormConfig cfg;
  cfg.set_length(0.7);
  cfg.set_width(0.13);
  cfg.set_height(0.03);
  cfg.set_mass(1.7);
  for (int n = 1; n <= 12; ++n) {
    cfg.set_joints(n);
    const auto r = make_worm(cfg);
    double mass = 0.0;
    double length = 0.0;
    double front = -1e9;
    double rear = 1e9;
    for (const auto& b : r.bodies()) {
      EXPECT_EQ(b.shape(), v1::Body::BOX);
      mass += b.mass();
      length += b.size().x();
      front = std::max(front, b.position().x() + b.size().x() / 2);
      rear = std::min(rear, b.position().x() - b.size().x() / 2);
      EXPECT_EQ(b.size().y(), 0.13) << "n " << n;
      EXPECT_EQ(b.size().z(), 0.03) << "n " << n;
      EXPECT_NEAR(b.position().z(), 0.03 / 2 + 0.001, 1e-15) << "n " << n;  // 1 mm clearance
      EXPECT_EQ(b.position().y(), 0.0);
    }
    EXPECT_NEAR(mass, 1.7, 1e-12) << "n " << n;
    EXPECT_NEAR(length, 0.7, 1e-12) << "n " << n;
    EXPECT_NEAR(front - rear, 0.7, 1e-12) << "n " << n;  // end to end, no gaps or overlaps
    EXPECT_NEAR(front, 0.35, 1e-12) << "n " << n;        // centred on x = 0
  }
}

TEST(Worm, EachJointCanLiftHalfTheWormAboutItsMiddle) {
  v1::WormConfig cfg;
  // Default: strength 1 x 1 kg x 9.81 m/s^2 x 0.6 m / 8.
  EXPECT_NEAR(worm_max_force(cfg), 9.81 * 0.6 / 8, 1e-15);
  cfg.set_strength(2.5);
  cfg.set_mass(2);
  cfg.set_length(0.8);
  cfg.set_limit_deg(60);
  cfg.set_max_speed(3);
  cfg.set_joints(5);
  const double expected = 2.5 * 2 * 9.81 * 0.8 / 8;
  const auto r = make_worm(cfg);
  for (const auto& j : r.joints()) {
    EXPECT_NEAR(j.max_force(), expected, 1e-12);
    EXPECT_EQ(j.max_speed(), 3);
    EXPECT_DOUBLE_EQ(j.lo1(), -kPi / 3);
    EXPECT_DOUBLE_EQ(j.hi1(), kPi / 3);
    EXPECT_DOUBLE_EQ(j.lo2(), -kPi / 3);
    EXPECT_DOUBLE_EQ(j.hi2(), kPi / 3);
  }
  // The torque that holds half the worm (mass / 2, centre length / 4 from
  // the middle joint) horizontal, at strength 1.
  EXPECT_NEAR(worm_max_force(cfg) / 2.5, (2.0 / 2) * 9.81 * (0.8 / 4), 1e-12);
}

TEST(Worm, IsAConfigKeyWithSixJointsByDefault) {
  const auto s = compiled("scenario:\n  robot:\n    worm: {}\n");
  ASSERT_TRUE(s.robot().has_description());
  EXPECT_EQ(s.robot().description().joints_size(), 6);
  EXPECT_EQ(s.robot().description().bodies_size(), 7);
  EXPECT_EQ(gene_layout(s).genes.size(), 6u * 16u);
  const auto twelve = compiled("scenario:\n  robot:\n    worm: {joints: 12}\n");
  EXPECT_EQ(twelve.robot().description().joints_size(), 12);
  EXPECT_THROW(compiled("scenario:\n  robot:\n    worm: {joints: 13}\n"), ConfigError);
  EXPECT_THROW(compiled("scenario:\n  robot:\n    worm: {joints: 0}\n"), ConfigError);
  EXPECT_THROW(compiled("scenario:\n  robot:\n    worm: {}\n    hexapod: {}\n"), ConfigError);
}

// The chapter 3 prototype (fig. 3.1): 13 cm body of 8 cm diameter, fins
// 8 cm long and 2 cm wide, a caudal fin within +-30 degrees and two
// flippers without stops, in the network's output order.
TEST(Fish, HasThePrototypesDimensionsAndJointsInOutputOrder) {
  const v1::RobotDescription r = make_fish(v1::FishConfig{});
  ASSERT_EQ(r.bodies_size(), 4);
  ASSERT_EQ(r.joints_size(), 3);
  const auto& b = body(r, "body");
  EXPECT_EQ(b.shape(), v1::Body::CAPSULE);
  EXPECT_DOUBLE_EQ(2 * b.size().x() + b.size().z(), 0.13);  // caps included
  EXPECT_DOUBLE_EQ(2 * b.size().x(), 0.08);
  EXPECT_EQ(b.z_axis().x(), 1.0);  // along x
  EXPECT_EQ(r.torso(), "body");
  EXPECT_FALSE(r.self_collision());
  const auto& caudal = body(r, "caudal");
  EXPECT_DOUBLE_EQ(caudal.size().x(), 0.08);
  EXPECT_DOUBLE_EQ(caudal.size().z(), 0.02);
  EXPECT_DOUBLE_EQ(caudal.position().x() + caudal.size().x() / 2, -0.065);  // at the tail
  for (const char* name : {"flipper_left", "flipper_right"}) {
    const auto& f = body(r, name);
    EXPECT_DOUBLE_EQ(f.size().y(), 0.08) << name;                            // span
    EXPECT_DOUBLE_EQ(f.size().x(), 0.02) << name;                            // chord
    EXPECT_GT(std::abs(f.position().y()) - f.size().y() / 2, 0.04) << name;  // off the body
  }
  EXPECT_EQ(r.joints(0).child(), "flipper_left");
  EXPECT_EQ(r.joints(1).child(), "flipper_right");
  EXPECT_EQ(r.joints(2).child(), "caudal");
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(r.joints(i).type(), v1::Joint::HINGE);
    EXPECT_EQ(r.joints(i).drive(), v1::Joint::VELOCITY);
    EXPECT_EQ(r.joints(i).axis1().y(), 1.0);
  }
  EXPECT_EQ(r.joints(2).drive(), v1::Joint::POSITION);
  EXPECT_EQ(r.joints(2).axis1().z(), 1.0);
  EXPECT_NEAR(r.joints(2).hi1(), 30 * kPi / 180, 1e-12);
  EXPECT_NEAR(r.joints(2).lo1(), -30 * kPi / 180, 1e-12);
}

TEST(Fish, EveryPartWeighsItsVolumeOfWater) {
  const v1::RobotDescription r = make_fish(v1::FishConfig{});
  const double rr = 0.04, cyl = 0.05;
  EXPECT_NEAR(body(r, "body").mass(), 1000 * (kPi * rr * rr * cyl + 4.0 / 3 * kPi * rr * rr * rr),
              1e-12);
  EXPECT_NEAR(body(r, "caudal").mass(), 1000 * 0.08 * 0.02 * 0.004, 1e-15);
  v1::FishConfig heavy;
  heavy.set_density(1100);
  EXPECT_NEAR(make_fish(heavy).bodies(3).mass(), 1100 * 0.08 * 0.02 * 0.004, 1e-15);
}

TEST(Fish, ABodyShorterThanItsDiameterIsAConfigError) {
  v1::FishConfig cfg;
  cfg.set_body_length(0.05);
  EXPECT_THROW(make_fish(cfg), ConfigError);
}

// Chapter 3's network: 9 inputs and 3 outputs (table 3.1).
TEST(Fish, IsAConfigKeyWithChapter3sNineInputsAndThreeOutputs) {
  const auto s = compiled(R"(
scenario:
  medium: water
  robot: {fish: {}}
  controller:
    network:
      sensors: {sinusoid: false, touch: false, joint_angles: false, previous_outputs: true,
                position: true, station_offset: true}
)");
  ASSERT_TRUE(s.robot().has_description());
  const NetworkShape shape = network_shape(s);
  EXPECT_EQ(shape.inputs, 9);
  EXPECT_EQ(shape.outputs, 3);
  EXPECT_EQ(shape.previous_output_inputs, 3);
  EXPECT_EQ(shape.position_inputs, 3);
  EXPECT_EQ(shape.station_inputs, 3);
}

TEST(Fish, AVelocityDriveOnAUniversalJointIsAConfigError) {
  EXPECT_THROW(compiled(R"(
scenario:
  robot:
    description:
      torso: a
      bodies:
        - {name: a, shape: sphere, size: {x: 0.1}, position: {z: 1}}
        - {name: b, shape: sphere, size: {x: 0.1}, position: {z: 1.3}}
      joints:
        - {name: j, parent: a, child: b, anchor: {z: 1.15}, axis1: {y: 1}, axis2: {x: 1},
           drive: velocity}
)"),
               ConfigError);
}

// --- The chapter 5 hopper -------------------------------------------------

namespace hopper {

v1::HopperConfig treatment(v1::HopperConfig::Treatment t) {
  v1::HopperConfig c;
  c.set_treatment(t);
  return c;
}

double total_mass(const v1::RobotDescription& r) {
  double m = 0.0;
  for (const auto& b : r.bodies())
    m += b.mass();
  return m;
}

// x of the whole robot's centre of mass (shape centre + mass offset).
double centre_of_mass_x(const v1::RobotDescription& r) {
  double mx = 0.0;
  for (const auto& b : r.bodies())
    mx += b.mass() * (b.position().x() + b.mass_offset().x());
  return mx / total_mass(r);
}

const v1::Joint& joint(const v1::RobotDescription& r, const std::string& name) {
  for (const auto& j : r.joints()) {
    if (j.name() == name)
      return j;
  }
  throw std::runtime_error("no joint " + name);
}

}  // namespace hopper

TEST(Hopper, GenomeSizesFollowTable51) {
  using T = v1::HopperConfig;
  const std::map<T::Treatment, int> sizes{{T::NO_TAIL, 12},
                                          {T::FIXED_TAIL, 12},
                                          {T::ACTUATED_TAIL, 14},
                                          {T::GHOST_TAIL, 14},
                                          {T::EVOLVED_TAIL, 16}};
  for (const auto& [t, n] : sizes) {
    const auto cfg = hopper::treatment(t);
    EXPECT_EQ(hopper_gene_count(cfg), n) << T::Treatment_Name(t);
    const GeneLayout layout = hopper_gene_layout(cfg, {});
    ASSERT_EQ(static_cast<int>(layout.genes.size()), n);
    EXPECT_EQ(layout.genes[kLegFrequency].hi, 2.5);
    EXPECT_TRUE(layout.genes[kHipPhase].circular);
    EXPECT_EQ(layout.genes[kCentreOfMass].lo, -0.25);
    EXPECT_EQ(layout.genes[kCentreOfMass].hi, 0.25);
    EXPECT_EQ(layout.genes[kHipPower + 3].hi, 1.0);
    if (n == 16) {
      EXPECT_EQ(layout.genes[kTailLength].lo, 0.07);
      EXPECT_EQ(layout.genes[kTailLength].hi, 2.2);
      EXPECT_EQ(layout.genes[kTailMass].lo, 3.25e-4);
      EXPECT_EQ(layout.genes[kTailMass].hi, 0.6);
    }
  }
}

TEST(Hopper, HasTheJointsOfChapter5AndTheTreatmentsTail) {
  using T = v1::HopperConfig;
  const auto no_tail = make_hopper(hopper::treatment(T::NO_TAIL), {});
  EXPECT_EQ(no_tail.bodies_size(), 13);  // torso, 2 x 4 hind, 2 x 2 fore
  EXPECT_EQ(no_tail.joints_size(), 12);
  for (const char* side : {"left", "right"}) {
    for (const char* j : {"hip", "knee", "ankle", "toe", "shoulder", "elbow"}) {
      EXPECT_EQ(hopper::joint(no_tail, std::string(side) + "_" + j).type(), v1::Joint::HINGE);
    }
  }
  const auto fixed = make_hopper(hopper::treatment(T::FIXED_TAIL), hopper_nominal({}));
  EXPECT_EQ(hopper::joint(fixed, "tail").type(), v1::Joint::FIXED);
  EXPECT_TRUE(body(fixed, "tail").ground_contact());
  const auto actuated = make_hopper(hopper::treatment(T::ACTUATED_TAIL), hopper_nominal({}));
  EXPECT_EQ(hopper::joint(actuated, "tail").type(), v1::Joint::HINGE);
  EXPECT_TRUE(body(actuated, "tail").ground_contact());
  const auto ghost = make_hopper(hopper::treatment(T::GHOST_TAIL), hopper_nominal({}));
  EXPECT_FALSE(body(ghost, "tail").ground_contact());
  // Nothing starts inside the ground.
  for (const auto* r : {&no_tail, &fixed, &actuated, &ghost}) {
    for (const auto& b : r->bodies()) {
      const double reach = b.shape() == v1::Body::CAPSULE
                               ? b.size().x() + 0.5 * b.size().z() * std::abs(b.z_axis().z())
                               : 0.5 * b.size().z();
      EXPECT_GE(b.position().z() - reach, 0.0009) << b.name();
    }
  }
}

// Left and right share every gene: the same sinusoid, the same power.
TEST(Hopper, LeftAndRightAreDrivenByOneGeneEach) {
  HopperGenes g;
  g.leg_frequency = 1.25;
  g.phase_deg = {10, 20, 30, 40, 50, 60};
  g.power = {0.1, 0.2, 0.3, 0.4};
  g.tail_frequency = 2.0;
  g.tail_phase_deg = 70;
  std::vector<SineDrive> drives;
  const auto cfg = hopper::treatment(v1::HopperConfig::ACTUATED_TAIL);
  const auto r = make_hopper(cfg, g, &drives);
  ASSERT_EQ(drives.size(), static_cast<std::size_t>(r.joints_size()));
  std::map<std::string, SineDrive> by_name;
  for (int i = 0; i < r.joints_size(); ++i)
    by_name[r.joints(i).name()] = drives[static_cast<std::size_t>(i)];
  const char* names[] = {"hip", "knee", "ankle", "toe", "shoulder", "elbow"};
  for (int i = 0; i < 6; ++i) {
    const auto& left = by_name.at(std::string("left_") + names[i]);
    const auto& right = by_name.at(std::string("right_") + names[i]);
    EXPECT_EQ(left.frequency, 1.25);
    EXPECT_EQ(right.frequency, 1.25);
    EXPECT_DOUBLE_EQ(left.phase, g.phase_deg[static_cast<std::size_t>(i)] * kPi / 180);
    EXPECT_EQ(left.phase, right.phase);
  }
  EXPECT_EQ(by_name.at("tail").frequency, 2.0);
  EXPECT_DOUBLE_EQ(by_name.at("tail").phase, 70 * kPi / 180);
  // Power scales the hind joints' torque: power x hind_strength x m g L.
  const double unit = hopper_torque_unit(cfg);
  for (int i = 0; i < 4; ++i) {
    for (const char* side : {"left_", "right_"}) {
      EXPECT_DOUBLE_EQ(hopper::joint(r, side + std::string(names[i])).max_force(),
                       g.power[static_cast<std::size_t>(i)] * cfg.hind_strength() * unit);
    }
  }
  EXPECT_DOUBLE_EQ(hopper::joint(r, "left_shoulder").max_force(), cfg.fore_strength() * unit);
}

// The centre-of-mass gene moves mass inside the torso: the total stays, the
// shapes stay, the robot's centre of mass moves by torso mass share x gene.
TEST(Hopper, CentreOfMassGeneMovesMassWithoutChangingTheTotal) {
  const auto cfg = hopper::treatment(v1::HopperConfig::FIXED_TAIL);
  HopperGenes g = hopper_nominal(cfg);
  const auto middle = make_hopper(cfg, g);
  const double torso_share = body(middle, "torso").mass() / hopper::total_mass(middle);
  for (const double c : {-0.25, -0.1, 0.25}) {
    g.centre_of_mass = c;
    const auto moved = make_hopper(cfg, g);
    EXPECT_DOUBLE_EQ(hopper::total_mass(moved), hopper::total_mass(middle)) << c;
    EXPECT_DOUBLE_EQ(body(moved, "torso").mass_offset().x(), c * cfg.body_length());
    EXPECT_EQ(body(moved, "torso").position().x(), body(middle, "torso").position().x());
    EXPECT_NEAR(hopper::centre_of_mass_x(moved) - hopper::centre_of_mass_x(middle),
                torso_share * c * cfg.body_length(), 1e-12)
        << c;
  }
  // Without a tail the animat weighs body_mass exactly; a tail adds its own.
  const auto bare = make_hopper(hopper::treatment(v1::HopperConfig::NO_TAIL), {});
  EXPECT_NEAR(hopper::total_mass(bare), cfg.body_mass(), 1e-15);
  EXPECT_NEAR(hopper::total_mass(middle), cfg.body_mass() * (1 + cfg.tail_mass()), 1e-15);
}

TEST(Hopper, TreatmentFiveGenesSetTheTailsLengthAndMass) {
  const auto cfg = hopper::treatment(v1::HopperConfig::EVOLVED_TAIL);
  std::vector<double> genes{1, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 0.5, 90, 0.07, 0.6};
  HopperGenes g;
  std::string error;
  ASSERT_TRUE(decode_hopper(cfg, {}, genes, g, error)) << error;
  const auto r = make_hopper(cfg, g);
  EXPECT_DOUBLE_EQ(body(r, "tail").size().z(), 0.07 * cfg.body_length());
  EXPECT_DOUBLE_EQ(body(r, "tail").mass(), 0.6 * cfg.body_mass());
  genes[kTailLength] = 2.2;
  genes[kTailMass] = 3.25e-4;
  ASSERT_TRUE(decode_hopper(cfg, {}, genes, g, error)) << error;
  const auto long_tail = make_hopper(cfg, g);
  EXPECT_DOUBLE_EQ(body(long_tail, "tail").size().z(), 2.2 * cfg.body_length());
  EXPECT_DOUBLE_EQ(body(long_tail, "tail").mass(), 3.25e-4 * cfg.body_mass());
}

TEST(Hopper, DecodeRefusesGenomesOutsideTable51) {
  const auto cfg = hopper::treatment(v1::HopperConfig::ACTUATED_TAIL);
  std::vector<double> genes{1, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 0.5, 90};
  HopperGenes g;
  std::string error;
  ASSERT_TRUE(decode_hopper(cfg, {}, genes, g, error));
  genes[kLegFrequency] = 1e6;  // a phase may be anything finite (it wraps)...
  genes[kHipPhase] = 1e6;
  EXPECT_FALSE(decode_hopper(cfg, {}, genes, g, error));
  EXPECT_NE(error.find("gene 0"), std::string::npos) << error;
  genes[kLegFrequency] = 1;
  EXPECT_TRUE(decode_hopper(cfg, {}, genes, g, error));
  genes[kHipPower + 1] = 1.5;  // ...a power may not
  EXPECT_FALSE(decode_hopper(cfg, {}, genes, g, error));
  EXPECT_NE(error.find("gene 9"), std::string::npos) << error;
  genes[kHipPower + 1] = 1;
  genes[kHipPhase] = std::nan("");
  EXPECT_FALSE(decode_hopper(cfg, {}, genes, g, error));
  genes.pop_back();
  EXPECT_FALSE(decode_hopper(cfg, {}, genes, g, error));
  EXPECT_NE(error.find("needs 14"), std::string::npos) << error;
}

TEST(Hopper, TheHopperNeedsTheSinusoidControllerAndViceVersa) {
  EXPECT_NO_THROW(compiled("scenario: {robot: {hopper: {}}, controller: {sinusoid: {}}}"));
  EXPECT_THROW(compiled("scenario: {robot: {hopper: {}}, controller: {dmm: {}}}"), ConfigError);
  EXPECT_THROW(compiled("scenario: {robot: {quadruped: {}}, controller: {sinusoid: {}}}"),
               ConfigError);
  // The master leaves the hopper as it is: its shape follows the genome.
  const auto s = compiled(
      "scenario: {robot: {hopper: {treatment: evolved_tail}}, controller: "
      "{sinusoid: {}}}");
  EXPECT_TRUE(s.robot().has_hopper());
  EXPECT_EQ(gene_layout(s).genes.size(), 16u);
}

}  // namespace
}  // namespace sinew
