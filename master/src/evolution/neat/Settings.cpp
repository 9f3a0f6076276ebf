#include "sinew/master/evolution/neat/Settings.hpp"

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"

namespace sinew::neat {

Settings resolve(const v1::NeatConfig& config) {
  v1::NeatConfig full = config;
  materialize_defaults(full);
  validate_ranges(full, "neat");

  Settings s;
  s.vocabulary =
      config.has_stanley() ? Settings::Vocabulary::kStanley : Settings::Vocabulary::kMultineat;
  s.multineat = full.multineat();
  s.stanley = full.stanley();
  materialize_defaults(s.multineat);
  materialize_defaults(s.stanley);
  s.shared = full;
  s.shared.clear_vocabulary();

  if (full.min_species() > full.max_species()) {
    throw ConfigError("neat: min_species: " + std::to_string(full.min_species()) +
                      " is above max_species (" + std::to_string(full.max_species()) + ")");
  }
  if (s.stanley_rules()) {
    s.excess_coeff = s.stanley.c1();
    s.disjoint_coeff = s.stanley.c2();
    s.weight_coeff = s.stanley.c3();
    s.parent_fraction = s.stanley.survival_threshold();
    s.multipoint_prob = s.stanley.mate_multipoint_prob();
  } else {
    const auto& m = s.multineat;
    if (!(m.add_neuron_prob() + m.add_link_prob() + m.remove_link_prob() + m.mutate_weights_prob() >
          0.0)) {
      throw ConfigError(
          "neat: multineat.mutate_weights_prob: the mutation roulette weights (add_neuron_prob, "
          "add_link_prob, remove_link_prob, mutate_weights_prob) are all 0");
    }
    s.excess_coeff = m.excess_coeff();
    s.disjoint_coeff = m.disjoint_coeff();
    s.weight_coeff = m.weight_diff_coeff();
    s.parent_fraction = m.survival_rate();
    s.multipoint_prob = m.multipoint_crossover_rate();
  }
  return s;
}

}  // namespace sinew::neat
