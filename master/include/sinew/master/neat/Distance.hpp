#pragma once

#include "sinew/common/neat/Genome.hpp"

namespace sinew::neat {

struct DistanceCoefficients {
  double excess = 1.0;    // per excess gene (c1)
  double disjoint = 1.0;  // per disjoint gene (c2)
  double weight = 0.5;    // per unit of mean |weight difference| of matching genes (c3)
};

// NEAT's compatibility distance, not normalised by genome size (as in
// MultiNEAT's default and in NEAT 1.2.1):
//   excess x E + disjoint x D + weight x mean |w_a - w_b| over matching genes
// (0 if none match). A link gene of one genome beyond the other's highest
// innovation is excess; any other unmatched one is disjoint. One merge of
// the innovation-sorted link lists, from the highest innovation down (the
// order the weight differences are summed in).
double compatibility_distance(const Genome& a, const Genome& b, const DistanceCoefficients& c);

// compatibility_distance(a, b, c) <= threshold, with the same arithmetic,
// but stops as soon as the unmatched genes alone put the distance above
// the threshold.
bool compatible(const Genome& a, const Genome& b, const DistanceCoefficients& c, double threshold);

}  // namespace sinew::neat
