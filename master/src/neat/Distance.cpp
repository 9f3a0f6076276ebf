#include "sinew/master/neat/Distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sinew::neat {
namespace {

// The distance, or +inf as soon as min(excess, disjoint) x unmatched
// exceeds `bound` (never, with bound = +inf).
double distance_bounded(const Genome& a, const Genome& b, const DistanceCoefficients& c,
                        double bound) {
  const LinkGene* pa = a.links.data();
  const LinkGene* pb = b.links.data();
  const LinkGene* const ea = pa + a.links.size();
  const LinkGene* const eb = pb + b.links.size();
  const double per_unmatched = std::min(c.excess, c.disjoint);
  double disjoint = 0.0;
  double matching = 0.0;
  double weight_difference = 0.0;
  while (pa != ea && pb != eb) {
    if (pa->innovation == pb->innovation) {
      matching += 1.0;
      weight_difference += std::fabs(pa->weight - pb->weight);
      ++pa;
      ++pb;
    } else {
      disjoint += 1.0;
      if (pa->innovation < pb->innovation) {
        ++pa;
      } else {
        ++pb;
      }
      if (per_unmatched * disjoint > bound)
        return std::numeric_limits<double>::infinity();
    }
  }
  const double excess = static_cast<double>((ea - pa) + (eb - pb));
  const double mean_difference = matching > 0.0 ? weight_difference / matching : 0.0;
  return c.excess * excess + c.disjoint * disjoint + c.weight * mean_difference;
}

}  // namespace

double compatibility_distance(const Genome& a, const Genome& b, const DistanceCoefficients& c) {
  return distance_bounded(a, b, c, std::numeric_limits<double>::infinity());
}

bool compatible(const Genome& a, const Genome& b, const DistanceCoefficients& c, double threshold) {
  return distance_bounded(a, b, c, threshold) <= threshold;
}

}  // namespace sinew::neat
