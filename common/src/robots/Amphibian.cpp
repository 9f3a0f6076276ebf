#include "sinew/common/robots/Amphibian.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "robots/Legged.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Results.hpp"

namespace sinew {
namespace {

using robots::add_box;
using robots::set;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kClearance = 0.001;   // m: on land the lowest point starts this far up
constexpr double kServoLimitDeg = 70;  // the arm servos' range, +- (table 4.1's limits)

struct Bound {
  double lo, hi;
  const char* name;
};
// Table 4.1, in SI (lengths in m) and degrees.
constexpr std::array<Bound, kAmphibianGenes> kTable41{{
    {0.01, 0.05, "fin_height"},
    {0.01, 0.03, "fin_width"},
    {0.045, 0.075, "body_width"},
    {0.01, 0.05, "arm_width"},
    {0.7, 1.0, "fin_friction"},
    {0.25, 1.0, "land_frequency"},
    {-70, 70, "land_high_deg"},
    {-70, 70, "land_low_deg"},
    {0.25, 1.0, "water_frequency"},
    {-70, 70, "water_high_deg"},
    {-70, 70, "water_low_deg"},
}};

bool outside(double v, const Bound& b) {
  return !std::isfinite(v) || v < b.lo || v > b.hi;
}

AmphibianController controller(std::span<const double> g, int first) {
  const auto i = static_cast<std::size_t>(first);
  return {g[i], g[i + 1], g[i + 2]};
}

v1::Joint* add_hinge(v1::RobotDescription& robot, const std::string& name,
                     const std::string& parent, double x, double y, double z, double lo,
                     double hi) {
  auto* j = robot.add_joints();
  j->set_name(name);
  j->set_type(v1::Joint::HINGE);
  j->set_parent(parent);
  j->set_child(name);
  set(j->mutable_anchor(), x, y, z);
  // ODE's hinge angle grows as the child turns the negative way about the
  // axis: about -y, + turns the fin's lower edge backwards (towards -x).
  set(j->mutable_axis1(), 0, -1, 0);
  j->set_lo1(lo);
  j->set_hi1(hi);
  return j;
}

}  // namespace

GeneLayout amphibian_gene_layout(const v1::AmphibianConfig& cfg) {
  GeneLayout layout;
  for (const Bound& b : kTable41) {
    layout.genes.push_back({b.lo, b.hi, false, false, 0.0});
    layout.names.emplace_back(b.name);
  }
  layout.constraints.push_back(
      {{{kFinWidth, 1.0}, {kArmWidth, -1.0}}, 0.0, false, "fin width <= arm width"});
  layout.constraints.push_back({{{kBodyWidth, 1.0}, {kArmWidth, 2.0}},
                                cfg.max_total_width(),
                                false,
                                "body width + 2 arm widths <= "
                                "scenario.robot.amphibian.max_total_width"});
  layout.constraints.push_back(
      {{{kLandLow, 1.0}, {kLandHigh, -1.0}}, 0.0, true, "land low limit < land high limit"});
  layout.constraints.push_back(
      {{{kWaterLow, 1.0}, {kWaterHigh, -1.0}}, 0.0, true, "water low limit < water high limit"});
  return layout;
}

double amphibian_least_total_width() {
  return kTable41[kBodyWidth].lo + 2 * kTable41[kArmWidth].lo;
}

AmphibianGenes amphibian_nominal() {
  return {};
}

bool decode_amphibian(const v1::AmphibianConfig& cfg, std::span<const double> genes,
                      AmphibianGenes& out, std::string& error) {
  if (genes.size() != kAmphibianGenes) {
    error = "the genome has " + std::to_string(genes.size()) +
            " genes; the amphibian needs 11 (table 4.1)";
    return false;
  }
  for (std::size_t i = 0; i < genes.size(); ++i) {
    const Bound& b = kTable41[i];
    if (outside(genes[i], b)) {
      error = "gene " + std::to_string(i) + " (" + b.name + ") is " + std::to_string(genes[i]) +
              ", outside [" + std::to_string(b.lo) + ", " + std::to_string(b.hi) + "] (table 4.1)";
      return false;
    }
  }
  const GeneLayout layout = amphibian_gene_layout(cfg);
  if (const GeneConstraint* c = broken_constraint(layout, genes)) {
    error = "the genome breaks the constraint " + c->what;
    return false;
  }
  out.fin_height = genes[kFinHeight];
  out.fin_width = genes[kFinWidth];
  out.body_width = genes[kBodyWidth];
  out.arm_width = genes[kArmWidth];
  out.fin_friction = genes[kFinFriction];
  out.land = controller(genes, kLandFrequency);
  out.water = controller(genes, kWaterFrequency);
  return true;
}

v1::RobotDescription make_amphibian(const v1::AmphibianConfig& cfg, const AmphibianGenes& g,
                                    AmphibianMedium medium, std::vector<SineDrive>* drives) {
  const AmphibianController& c = medium == AmphibianMedium::kLand ? g.land : g.water;
  const double half_arm = cfg.arm_thickness() / 2;
  // The arms' axes sit at the body's mid-height; on land the lower of the
  // body's underside and the fins' lower edges starts 1 mm up.
  const double z = medium == AmphibianMedium::kLand
                       ? kClearance + std::max(cfg.body_height() / 2, half_arm + g.fin_height)
                       : cfg.water_start_height();
  const double rho = cfg.density();
  v1::RobotDescription robot;
  auto* body =
      add_box(robot, "body", cfg.body_length(), g.body_width, cfg.body_height(), 0, 0, z, rho);
  body->set_friction(cfg.body_friction());
  body->set_touch_sensor(true);
  robot.set_torso("body");
  robot.set_self_collision(false);

  const double x = cfg.arm_x();
  const double arm_y = g.body_width / 2 + g.arm_width / 2;  // the arm's (and fin's) centre
  const std::array<std::pair<const char*, double>, 2> sides{{{"left", 1.0}, {"right", -1.0}}};
  for (const auto& [side, s] : sides) {
    auto* arm = add_box(robot, std::string(side) + "_arm", cfg.arm_chord(), g.arm_width,
                        cfg.arm_thickness(), x, s * arm_y, z, rho);
    arm->set_friction(cfg.body_friction());
  }
  for (const auto& [side, s] : sides) {
    auto* fin = add_box(robot, std::string(side) + "_fin", cfg.fin_thickness(), g.fin_width,
                        g.fin_height, x, s * arm_y, z - half_arm - g.fin_height / 2, rho);
    fin->set_friction(g.fin_friction);
    fin->set_touch_sensor(true);
  }
  if (drives != nullptr)
    drives->clear();
  for (const auto& [side, s] : sides) {
    auto* j = add_hinge(robot, std::string(side) + "_arm", "body", x, s * g.body_width / 2, z,
                        -kServoLimitDeg * kDeg, kServoLimitDeg * kDeg);
    j->set_max_force(cfg.max_force());
    j->set_max_speed(cfg.max_speed());
    if (drives != nullptr)
      drives->push_back({c.frequency, 0.0, c.low_deg * kDeg, c.high_deg * kDeg});
  }
  for (const auto& [side, s] : sides) {
    auto* j = add_hinge(robot, std::string(side) + "_fin", std::string(side) + "_arm", x, s * arm_y,
                        z - half_arm, 0.0, cfg.fin_fold_deg() * kDeg);
    j->set_drive(v1::Joint::PASSIVE);
    j->set_max_force(cfg.fin_hinge_friction());
    j->set_max_speed(0.0);
    if (drives != nullptr)
      drives->push_back({0.0, 0.0});
  }
  return robot;
}

double amphibious_fitness(double terr, double aqua) {
  auto unit = [](double v) { return std::isnan(v) ? 0.0 : std::clamp(v, 0.0, 1.0); };
  const double f = 4.0 - (2.0 - unit(aqua)) * (2.0 - unit(terr));
  return f * f;
}

namespace robots {
namespace {

constexpr const char* kMetrics[] = {"land_distance", "water_distance"};

GeneLayout gene_layout(const v1::ScenarioConfig& scenario) {
  return amphibian_gene_layout(scenario.robot().amphibian());
}

void check(const v1::ScenarioConfig& scenario, const std::string& prefix) {
  if (scenario.objective() != v1::ScenarioConfig::DISTANCE)
    throw ConfigError(prefix + "scenario.objective: the amphibian's fitness is distance");
  const double least = amphibian_least_total_width();
  if (!(scenario.robot().amphibian().max_total_width() > least)) {
    throw ConfigError(prefix + "scenario.robot.amphibian.max_total_width: must exceed " +
                      std::to_string(least) +
                      " m, the narrowest body plus two of the narrowest arms (table 4.1)");
  }
}

bool on_land(const v1::ScenarioConfig& scenario) {
  return scenario.medium() != v1::ScenarioConfig::WATER;  // medium land or both
}

bool in_water(const v1::ScenarioConfig& scenario) {
  return scenario.medium() != v1::ScenarioConfig::LAND;  // medium water or both
}

// Its nominal shape in the first medium it runs in; the fitness
// references checked first.
RobotPass nominal(const v1::ScenarioConfig& scenario) {
  for (double r :
       {scenario.amphibious().land_reference(), scenario.amphibious().water_reference()}) {
    if (!(r > 0) || !std::isfinite(r)) {
      throw ConfigError("scenario.amphibious: land_reference and water_reference must be positive");
    }
  }
  const v1::AmphibianConfig& cfg = scenario.robot().amphibian();
  RobotPass pass;
  pass.robot = make_amphibian(cfg, amphibian_nominal(),
                              on_land(scenario) ? AmphibianMedium::kLand : AmphibianMedium::kWater);
  pass.start_posed = cfg.start_at_first_target();
  return pass;
}

// Chapter 4: the amphibian's shape follows its genome, and it runs in each
// of its media (land first) with that medium's controller genes, under the
// same seed. One medium: that run's result, with its distance also as
// land_distance or water_distance. Both: eq. 4.1 from the two distances
// (docs/physics.md, "The amphibian"); a run that did not end OK makes the
// result, its error naming the medium.
v1::Result evaluate(const v1::ScenarioConfig& scenario, std::span<const double> genes,
                    bool physics_only, const RunPass& run_pass) {
  const v1::AmphibianConfig& cfg = scenario.robot().amphibian();
  AmphibianGenes decoded = amphibian_nominal();
  std::string error;
  if (!physics_only && !decode_amphibian(cfg, genes, decoded, error))
    return invalid_genome(error);
  const bool both = on_land(scenario) && in_water(scenario);
  v1::Result result;
  double distance[2] = {0.0, 0.0};  // land, water
  for (const AmphibianMedium medium : {AmphibianMedium::kLand, AmphibianMedium::kWater}) {
    const bool land = medium == AmphibianMedium::kLand;
    if (!(land ? on_land(scenario) : in_water(scenario)))
      continue;
    RobotPass pass;
    pass.robot = make_amphibian(cfg, decoded, medium, &pass.drives);
    pass.medium = land ? RobotPass::Medium::kLand : RobotPass::Medium::kWater;
    pass.start_posed = cfg.start_at_first_target();
    v1::Result part = run_pass(pass);
    const char* name = land ? "land" : "water";
    distance[land ? 0 : 1] = metric(part, "distance", 0.0);
    if (part.outcome() != v1::OUTCOME_OK) {
      part.set_error(std::string(name) + ": " + part.error());
      return part;
    }
    if (!both) {
      add_metric(part, land ? "land_distance" : "water_distance", distance[land ? 0 : 1]);
      return part;
    }
    if (land)
      result = part;  // its mean_torso_height and pose stay
  }
  const double terr = distance[0] / scenario.amphibious().land_reference();
  const double aqua = distance[1] / scenario.amphibious().water_reference();
  result.set_fitness(amphibious_fitness(terr, aqua));
  add_metric(result, "land_distance", distance[0]);
  add_metric(result, "water_distance", distance[1]);
  add_metric(result, "terr", terr);
  add_metric(result, "aqua", aqua);
  return result;
}

constexpr GenomeShape kShape{nominal, evaluate};

}  // namespace

extern constinit const RobotKind kAmphibian{
    .kind = v1::RobotConfig::kAmphibian,
    .key = "amphibian",
    .name = "the amphibian",
    .genome_shape = &kShape,
    .gene_layout = gene_layout,
    .check = check,
    .sinusoid = true,
    .both_media = true,
    .body_genes = kAmphibianBodyGenes,
    .metrics = kMetrics,
};

}  // namespace robots
}  // namespace sinew
