#pragma once

#include "sinew/common/neat/Genome.hpp"

namespace sinew::neat {

struct DistanceCoefficients {
  double excess = 1.0;     // per excess gene (c1)
  double disjoint = 1.0;   // per disjoint gene (c2)
  double weight = 0.5;     // per unit of mean |weight difference| of matching genes (c3)
  bool normalize = false;  // E and D divided by the larger genome's link count
};

// NEAT's compatibility distance:
//   excess x E / N + disjoint x D / N + weight x mean |w_a - w_b| over matching genes
// (0 if none match), where N is 1, or with `normalize` the larger genome's
// link count (at least 1), as MultiNEAT's NormalizeGenomeSize; NEAT 1.2.1
// never normalises. A link gene of one genome beyond the other's highest
// innovation is excess; any other unmatched one is disjoint. One merge of
// the innovation-sorted link lists, from the highest innovation down (the
// order the weight differences are summed in).
double compatibility_distance(const Genome& a, const Genome& b, const DistanceCoefficients& c);

// compatibility_distance(a, b, c) <= threshold, with the same arithmetic,
// but stops as soon as the unmatched genes alone put the distance above
// the threshold.
bool compatible(const Genome& a, const Genome& b, const DistanceCoefficients& c, double threshold);

}  // namespace sinew::neat
