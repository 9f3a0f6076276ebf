#pragma once

#include "sinew/v1/neat.pb.h"

namespace sinew::neat {

// A NeatConfig resolved into the terms the engine works in. Both
// vocabularies map onto the same fields (docs/neat.md, "Parameters"); the
// vocabulary-only knobs stay in `multineat` or `stanley`, whichever applies.
struct Settings {
  enum class Vocabulary { kMultineat, kStanley };

  Vocabulary vocabulary = Vocabulary::kMultineat;
  v1::NeatConfig shared;              // the shared keys, defaults filled in
  v1::NeatMultineatConfig multineat;  // read only under kMultineat
  v1::NeatStanleyConfig stanley;      // read only under kStanley

  // Compatibility distance: excess_coeff / c1, disjoint_coeff / c2,
  // weight_diff_coeff / c3.
  double excess_coeff = 1.0;
  double disjoint_coeff = 1.0;
  double weight_coeff = 0.5;
  // Parents are the best floor(parent_fraction x size + 1) of a species:
  // survival_rate / survival_threshold.
  double parent_fraction = 0.2;
  // A crossover takes matching genes from either parent (else averages):
  // multipoint_crossover_rate / mate_multipoint_prob.
  double multipoint_prob = 0.75;

  bool stanley_rules() const { return vocabulary == Vocabulary::kStanley; }
};

// Defaults filled in, every value checked against its schema range and the
// cross-field rules (min_species <= max_species; under MultiNEAT some
// roulette weight > 0). Throws ConfigError naming the key as
// "neat: <key>: ..." or "neat: <vocabulary>.<key>: ...".
Settings resolve(const v1::NeatConfig& config);

}  // namespace sinew::neat
