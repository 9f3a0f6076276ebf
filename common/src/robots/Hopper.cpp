#include "sinew/common/robots/Hopper.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "robots/Legged.hpp"

namespace sinew {
namespace {

using robots::set;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kGravity = 9.81;     // m/s^2, the strengths' unit
constexpr double kClearance = 0.001;  // m: feet start this far above the ground
constexpr double kComRange = 0.25;    // body lengths either side of the centre
constexpr double kHipX = -0.30;       // body lengths from the torso's centre
constexpr double kShoulderX = 0.35;   // body lengths from the torso's centre
constexpr double kTailLimitDeg = 45;  // the tail hinge's range, +-
constexpr double kTailLengthMin = 0.07, kTailLengthMax = 2.2;  // body lengths
constexpr double kTailMassMin = 3.25e-4, kTailMassMax = 0.6;   // body masses

// One limb segment: a capsule from its proximal joint, at its standing
// angle, and the hinge at that joint (docs/physics.md, "The hopper").
struct Segment {
  const char* name;
  const char* joint;
  double length;     // body lengths, joint to joint (the capsule's cylinder)
  double radius;     // body lengths
  double mass;       // body masses
  double angle_deg;  // standing pose: from straight down, + towards +x (forward)
  double limit_deg;  // the hinge's range about the standing pose, +-
};

// Hind leg: hip, knee, ankle, toe; the toe lies flat on the ground.
constexpr std::array<Segment, 4> kHind{{
    {"thigh", "hip", 0.25, 0.07, 0.060, 60, 50},
    {"shank", "knee", 0.35, 0.035, 0.025, -70, 50},
    {"foot", "ankle", 0.25, 0.03, 0.008, 80, 50},
    {"toe", "toe", 0.12, 0.025, 0.003, 90, 30},
}};
// Fore leg: shoulder, elbow; hanging straight down to the ground.
constexpr std::array<Segment, 2> kFore{{
    {"upper_arm", "shoulder", 0.12, 0.025, 0.006, 0, 45},
    {"forearm", "elbow", 0.12, 0.025, 0.004, 0, 45},
}};

bool has_tail(const v1::HopperConfig& cfg) {
  return cfg.treatment() != v1::HopperConfig::NO_TAIL;
}

bool tail_driven(const v1::HopperConfig& cfg) {
  return has_tail(cfg) && cfg.treatment() != v1::HopperConfig::FIXED_TAIL;
}

double torso_mass_fraction() {
  double legs = 0.0;
  for (const Segment& s : kHind)
    legs += 2 * s.mass;
  for (const Segment& s : kFore)
    legs += 2 * s.mass;
  return 1.0 - legs;
}

struct Point {
  double x, z;
};

// Adds a chain of segments from `start` and their hinges; `parent` is the
// body the first hangs from. Returns nothing: bodies and joints go to robot.
void add_chain(v1::RobotDescription& robot, std::span<const Segment> chain, const char* side,
               double y, Point start, const v1::HopperConfig& cfg, const HopperGenes& g, bool hind,
               std::vector<SineDrive>* drives) {
  const double L = cfg.body_length();
  const double unit = hopper_torque_unit(cfg);
  std::string parent = "torso";
  Point at = start;
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const Segment& s = chain[i];
    const std::string name = std::string(side) + "_" + s.name;
    const double a = s.angle_deg * kDeg;
    const double dx = std::sin(a), dz = -std::cos(a);
    const double len = s.length * L;
    auto* b = robot.add_bodies();
    b->set_name(name);
    b->set_shape(v1::Body::CAPSULE);
    set(b->mutable_size(), s.radius * L, 0, len);
    b->set_mass(s.mass * cfg.body_mass());
    set(b->mutable_position(), at.x + dx * len / 2, y, at.z + dz * len / 2);
    set(b->mutable_z_axis(), dx, 0, dz);
    b->set_touch_sensor(i + 1 == chain.size());

    auto* j = robot.add_joints();
    j->set_name(std::string(side) + "_" + s.joint);
    j->set_type(v1::Joint::HINGE);
    j->set_parent(parent);
    j->set_child(name);
    set(j->mutable_anchor(), at.x, y, at.z);
    set(j->mutable_axis1(), 0, 1, 0);
    j->set_lo1(-s.limit_deg * kDeg);
    j->set_hi1(s.limit_deg * kDeg);
    const double strength = hind ? g.power[i] * cfg.hind_strength() : cfg.fore_strength();
    j->set_max_force(strength * unit);
    j->set_max_speed(cfg.max_speed());
    if (drives != nullptr) {
      const int gene = hind ? static_cast<int>(i) : 4 + static_cast<int>(i);
      drives->push_back({g.leg_frequency, g.phase_deg[static_cast<std::size_t>(gene)] * kDeg});
    }
    parent = name;
    at = {at.x + dx * len, at.z + dz * len};
  }
}

// Height of a chain's start above its last joint.
double drop(std::span<const Segment> chain, double L) {
  double h = 0.0;
  for (const Segment& s : chain)
    h += std::cos(s.angle_deg * kDeg) * s.length * L;
  return h;
}

void add_tail(v1::RobotDescription& robot, const v1::HopperConfig& cfg, const HopperGenes& g,
              double torso_z, std::vector<SineDrive>* drives) {
  const double L = cfg.body_length();
  const double len = g.tail_length * L;
  const double r = cfg.tail_radius();
  // The configured slope, or less if the tip would reach the ground.
  double slope = cfg.tail_angle_deg() * kDeg;
  const double room = torso_z - r - kClearance;
  if (std::sin(slope) * len > room)
    slope = len > 0 ? std::asin(std::clamp(room / len, 0.0, 1.0)) : 0.0;
  const double dx = -std::cos(slope), dz = -std::sin(slope);
  const Point anchor{-L / 2, torso_z};
  auto* b = robot.add_bodies();
  b->set_name("tail");
  b->set_shape(v1::Body::CAPSULE);
  set(b->mutable_size(), r, 0, len);
  b->set_mass(g.tail_mass * cfg.body_mass());
  set(b->mutable_position(), anchor.x + dx * len / 2, 0, anchor.z + dz * len / 2);
  set(b->mutable_z_axis(), dx, 0, dz);
  b->set_ground_contact(cfg.treatment() != v1::HopperConfig::GHOST_TAIL);

  auto* j = robot.add_joints();
  j->set_name("tail");
  j->set_type(tail_driven(cfg) ? v1::Joint::HINGE : v1::Joint::FIXED);
  j->set_parent("torso");
  j->set_child("tail");
  set(j->mutable_anchor(), anchor.x, 0, anchor.z);
  set(j->mutable_axis1(), 0, 1, 0);
  j->set_lo1(-kTailLimitDeg * kDeg);
  j->set_hi1(kTailLimitDeg * kDeg);
  j->set_max_force(cfg.tail_strength() * hopper_torque_unit(cfg));
  j->set_max_speed(cfg.max_speed());
  if (drives != nullptr)
    drives->push_back({g.tail_frequency, g.tail_phase_deg * kDeg});
}

bool bad(double v, double lo, double hi) {
  return !std::isfinite(v) || v < lo || v > hi;
}

}  // namespace

double hopper_torque_unit(const v1::HopperConfig& cfg) {
  return cfg.body_mass() * kGravity * cfg.body_length();
}

int hopper_gene_count(const v1::HopperConfig& cfg) {
  if (cfg.treatment() == v1::HopperConfig::EVOLVED_TAIL)
    return 16;
  return tail_driven(cfg) ? 14 : 12;
}

GeneLayout hopper_gene_layout(const v1::HopperConfig& cfg,
                              const v1::SinusoidControllerConfig& controller) {
  GeneLayout layout;
  const GeneSpec phase{0.0, 360.0, true};
  layout.genes.push_back({0.0, controller.max_frequency()});
  for (int i = 0; i < 6; ++i)
    layout.genes.push_back(phase);
  layout.genes.push_back({-kComRange, kComRange});
  for (int i = 0; i < 4; ++i)
    layout.genes.push_back({0.0, 1.0});
  if (tail_driven(cfg)) {
    layout.genes.push_back({0.0, controller.max_tail_frequency()});
    layout.genes.push_back(phase);
  }
  if (cfg.treatment() == v1::HopperConfig::EVOLVED_TAIL) {
    layout.genes.push_back({kTailLengthMin, kTailLengthMax});
    layout.genes.push_back({kTailMassMin, kTailMassMax});
  }
  return layout;
}

HopperGenes hopper_nominal(const v1::HopperConfig& cfg) {
  HopperGenes g;
  g.tail_length = cfg.tail_length();
  g.tail_mass = cfg.tail_mass();
  return g;
}

bool decode_hopper(const v1::HopperConfig& cfg, const v1::SinusoidControllerConfig& controller,
                   std::span<const double> genes, HopperGenes& out, std::string& error) {
  const GeneLayout layout = hopper_gene_layout(cfg, controller);
  if (genes.size() != layout.genes.size()) {
    error = "the genome has " + std::to_string(genes.size()) + " genes; the hopper (" +
            v1::HopperConfig::Treatment_Name(cfg.treatment()) + ") needs " +
            std::to_string(layout.genes.size());
    return false;
  }
  for (std::size_t i = 0; i < genes.size(); ++i) {
    const GeneSpec& s = layout.genes[i];
    if (s.circular ? !std::isfinite(genes[i]) : bad(genes[i], s.lo, s.hi)) {
      error = "gene " + std::to_string(i) + " is " + std::to_string(genes[i]) +
              (s.circular ? "; phases must be finite"
                          : ", outside [" + std::to_string(s.lo) + ", " + std::to_string(s.hi) +
                                "] (table 5.1)");
      return false;
    }
  }
  out = hopper_nominal(cfg);
  out.leg_frequency = genes[kLegFrequency];
  for (std::size_t i = 0; i < out.phase_deg.size(); ++i)
    out.phase_deg[i] = genes[kHipPhase + i];
  out.centre_of_mass = genes[kCentreOfMass];
  for (std::size_t i = 0; i < out.power.size(); ++i)
    out.power[i] = genes[kHipPower + i];
  if (genes.size() > kTailFrequency) {
    out.tail_frequency = genes[kTailFrequency];
    out.tail_phase_deg = genes[kTailPhase];
  }
  if (genes.size() > kTailLength) {
    out.tail_length = genes[kTailLength];
    out.tail_mass = genes[kTailMass];
  }
  return true;
}

v1::RobotDescription make_hopper(const v1::HopperConfig& cfg, const HopperGenes& g,
                                 std::vector<SineDrive>* drives) {
  const double L = cfg.body_length();
  v1::RobotDescription robot;
  if (drives != nullptr)
    drives->clear();
  // The toe's axis lies 1 mm plus the thicker of foot and toe above the
  // ground (the foot's end cap is at the toe joint); the hip and
  // the torso's centre sit the hind leg's drop above that.
  const double toe_z = kClearance + std::max(kHind[2].radius, kHind[3].radius) * L;
  const double torso_z = toe_z + drop(kHind, L);
  auto* torso = robot.add_bodies();
  torso->set_name("torso");
  torso->set_shape(v1::Body::BOX);
  set(torso->mutable_size(), L, cfg.body_width(), cfg.body_height());
  torso->set_mass(torso_mass_fraction() * cfg.body_mass());
  set(torso->mutable_position(), 0, 0, torso_z);
  // The centre-of-mass gene moves the torso's mass along x inside the box.
  set(torso->mutable_mass_offset(), g.centre_of_mass * L, 0, 0);
  robot.set_torso("torso");
  robot.set_self_collision(false);

  const double hind_y = cfg.body_width() / 2 + kHind.front().radius * L;
  for (const auto& [side, y] : {std::pair{"left", hind_y}, std::pair{"right", -hind_y}}) {
    add_chain(robot, kHind, side, y, {kHipX * L, torso_z}, cfg, g, true, drives);
  }
  // Fore legs hang from shoulders placed so that the paws start 1 mm up.
  const double paw_z = kClearance + kFore.back().radius * L;
  const double shoulder_z = paw_z + drop(kFore, L);
  const double fore_y = cfg.body_width() / 3;
  for (const auto& [side, y] : {std::pair{"left", fore_y}, std::pair{"right", -fore_y}}) {
    add_chain(robot, kFore, side, y, {kShoulderX * L, shoulder_z}, cfg, g, false, drives);
  }
  if (has_tail(cfg))
    add_tail(robot, cfg, g, torso_z, drives);
  return robot;
}

namespace robots {
namespace {

GeneLayout gene_layout(const v1::ScenarioConfig& scenario) {
  return hopper_gene_layout(scenario.robot().hopper(), scenario.controller().sinusoid());
}

RobotPass nominal(const v1::ScenarioConfig& scenario) {
  const v1::HopperConfig& cfg = scenario.robot().hopper();
  RobotPass pass;
  pass.robot = make_hopper(cfg, hopper_nominal(cfg));
  return pass;
}

// The hopper's shape follows its genome (centre of mass, joint power,
// tail): one pass, with the robot built from the decoded genes (the nominal
// shape for physics_only) and its joints' sinusoids. Its water is the
// nominal body's (RobotPass::Medium::kAsCompiled).
v1::Result evaluate(const v1::ScenarioConfig& scenario, std::span<const double> genes,
                    bool physics_only, const RunPass& run_pass) {
  const v1::HopperConfig& cfg = scenario.robot().hopper();
  HopperGenes decoded = hopper_nominal(cfg);
  std::string error;
  if (!physics_only && !decode_hopper(cfg, scenario.controller().sinusoid(), genes, decoded, error))
    return invalid_genome(error);
  RobotPass pass;
  pass.robot = make_hopper(cfg, decoded, &pass.drives);
  return run_pass(pass);
}

constexpr GenomeShape kShape{nominal, evaluate};

}  // namespace

extern constinit const RobotKind kHopper{
    .kind = v1::RobotConfig::kHopper,
    .key = "hopper",
    .name = "the hopper",
    .genome_shape = &kShape,
    .gene_layout = gene_layout,
    .sinusoid = true,
};

}  // namespace robots
}  // namespace sinew
