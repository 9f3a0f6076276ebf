// Sinew's cross-field rules, what the schema's ranges cannot say, and the
// resolution of an experiment: its defaults filled in, then checked.

#include "ConfigInternal.hpp"
#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"

namespace sinew {

using namespace config_internal;

namespace {

void check_order(double lo, double hi, const std::string& where, const std::string& path_lo,
                 const std::string& path_hi) {
  if (!(lo < hi)) {
    fail(where, path_lo,
         format_number(lo) + " must be below " + path_hi + " (" + format_number(hi) + ")");
  }
}

void check_dmm_bounds(const v1::DmmConfig& d, const std::string& where, const std::string& p) {
  check_order(d.mu_min(), d.mu_max(), where, p + "mu_min", p + "mu_max");
  check_order(d.sigma2_min(), d.sigma2_max(), where, p + "sigma2_min", p + "sigma2_max");
  check_order(d.alpha_min(), d.alpha_max(), where, p + "alpha_min", p + "alpha_max");
}

void check_rules(const ExperimentConfig& c, const std::string& where) {
  const auto& s = c.scenario();
  const bool network = s.has_task() || s.controller().has_network();
  if (c.has_ga()) {
    const auto& ga = c.ga();
    if (ga.tournament_size() > ga.population()) {
      fail(where, "ga.tournament_size", "must not exceed ga.population");
    }
    if (ga.elitism() >= ga.population())
      fail(where, "ga.elitism", "must be below ga.population");
    if (network) {
      fail(where, "ga",
           std::string(s.has_task() ? "a benchmark task" : "a network controller") +
               " evolves with neat; replace the ga section by a neat section");
    }
  }
  if (c.has_neat()) {
    if (!network) {
      fail(where, "neat",
           "the dmm controller has a real-valued genome that evolves with ga; use a network "
           "controller (scenario.controller.network) or a ga section");
    }
    if (c.neat().min_species() > c.neat().max_species())
      fail(where, "neat.min_species", "must not exceed neat.max_species");
  }
  if (s.has_task()) {
    if (s.robot().kind_case() != v1::RobotConfig::KIND_NOT_SET)
      fail(where, "scenario.robot", "a benchmark task (scenario.task) has no robot; remove it");
    if (s.controller().kind_case() != v1::ControllerConfig::KIND_NOT_SET) {
      fail(where, "scenario.controller",
           "a benchmark task (scenario.task) has no controller; remove it");
    }
    if (const char* key = xor_only_key_set(s.task()))
      fail(where, std::string("scenario.task.") + key, "only the xor task uses it");
    return;
  }
  if (s.control_period() < s.timestep()) {
    fail(where, "scenario.control_period", "must be at least scenario.timestep");
  }
  if (s.duration() < s.timestep())
    fail(where, "scenario.duration", "must be at least one timestep");
  if (s.controller().has_dmm())
    check_dmm_bounds(s.controller().dmm(), where, "scenario.controller.dmm.");
  if (s.controller().has_network()) {
    check_dmm_bounds(s.controller().network().dmm(), where, "scenario.controller.network.dmm.");
  }
  check_scenario(s, where);
}

}  // namespace

void resolve_experiment(ExperimentConfig& config, const std::string& where) {
  auto* scenario = config.mutable_scenario();
  const bool task = scenario->has_task();
  if (!task) {
    // The defaults: the chapter 6 quadruped and its DMM controller.
    if (scenario->robot().kind_case() == v1::RobotConfig::KIND_NOT_SET)
      scenario->mutable_robot()->mutable_quadruped();
    if (scenario->controller().kind_case() == v1::ControllerConfig::KIND_NOT_SET)
      scenario->mutable_controller()->mutable_dmm();
  }
  if (config.algorithm_case() == ExperimentConfig::ALGORITHM_NOT_SET) {
    if (task || scenario->controller().has_network()) {
      config.mutable_neat();
    } else {
      config.mutable_ga();
    }
  }
  // The MultiNEAT vocabulary applies when neither is given: write it out,
  // so the saved config shows every value in force.
  if (config.has_neat() && config.neat().vocabulary_case() == v1::NeatConfig::VOCABULARY_NOT_SET) {
    config.mutable_neat()->mutable_multineat();
  }
  materialize_defaults(config);
  if (!task)
    scenario->clear_task();  // its presence is what selects a task
  if (task && scenario->robot().kind_case() == v1::RobotConfig::KIND_NOT_SET)
    scenario->clear_robot();
  if (task && scenario->controller().kind_case() == v1::ControllerConfig::KIND_NOT_SET)
    scenario->clear_controller();
  validate_ranges(config, where);
  check_rules(config, where);
}

}  // namespace sinew
