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

}  // namespace
}  // namespace sinew
