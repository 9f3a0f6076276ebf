#include "sinew/master/evolution/neat/Distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sinew::neat {
namespace {

// The coefficients with `normalize` folded into the per-gene terms (x 1.0
// without it, so the arithmetic is unchanged).
DistanceCoefficients effective(const Genome& a, const Genome& b, const DistanceCoefficients& c) {
  if (!c.normalize)
    return c;
  const double n = static_cast<double>(std::max<std::size_t>({a.links.size(), b.links.size(), 1}));
  return {c.excess / n, c.disjoint / n, c.weight, false};
}

// The distance, or +inf as soon as the unmatched genes alone put it above
// `bound` (never, with bound = +inf). The merge runs from the highest
// innovation down: genomes of one lineage differ mostly in their newest
// genes, so an incompatible pair is found out after a few steps.
double distance_bounded(const Genome& a, const Genome& b, const DistanceCoefficients& c,
                        double bound) {
  const LinkGene* const fa = a.links.data();
  const LinkGene* const fb = b.links.data();
  const LinkGene* pa = fa + a.links.size();  // one past the next gene to look at
  const LinkGene* pb = fb + b.links.size();
  // Excess: the genes of either beyond the other's last innovation.
  double excess = 0.0;
  if (pa != fa && pb != fb) {
    const std::uint32_t last_a = (pa - 1)->innovation;
    const std::uint32_t last_b = (pb - 1)->innovation;
    for (; pa != fa && (pa - 1)->innovation > last_b; --pa)
      excess += 1.0;
    for (; pb != fb && (pb - 1)->innovation > last_a; --pb)
      excess += 1.0;
  } else {
    excess = static_cast<double>((pa - fa) + (pb - fb));
    pa = fa;
    pb = fb;
  }
  if (c.excess * excess > bound)
    return std::numeric_limits<double>::infinity();
  const double base = c.excess * excess;
  double disjoint = 0.0;
  double matching = 0.0;
  double weight_difference = 0.0;
  while (pa != fa && pb != fb) {
    const LinkGene& ga = *(pa - 1);
    const LinkGene& gb = *(pb - 1);
    if (ga.innovation == gb.innovation) {
      matching += 1.0;
      weight_difference += std::fabs(ga.weight - gb.weight);
      --pa;
      --pb;
    } else {
      disjoint += 1.0;
      if (ga.innovation > gb.innovation) {
        --pa;
      } else {
        --pb;
      }
      if (base + c.disjoint * disjoint > bound)
        return std::numeric_limits<double>::infinity();
    }
  }
  disjoint +=
      static_cast<double>((pa - fa) + (pb - fb));  // what is left is below the other's first
  const double mean_difference = matching > 0.0 ? weight_difference / matching : 0.0;
  return base + c.disjoint * disjoint + c.weight * mean_difference;
}

}  // namespace

double compatibility_distance(const Genome& a, const Genome& b, const DistanceCoefficients& c) {
  return distance_bounded(a, b, effective(a, b, c), std::numeric_limits<double>::infinity());
}

bool compatible(const Genome& a, const Genome& b, const DistanceCoefficients& given,
                double threshold) {
  const DistanceCoefficients c = effective(a, b, given);
  // Cheap lower bounds on the unmatched genes first: the size difference,
  // and the genes beyond the other genome's last innovation (excess).
  const double per_unmatched = std::min(c.excess, c.disjoint);
  if (per_unmatched > 0.0 && !a.links.empty() && !b.links.empty()) {
    const auto beyond = [](const Genome& x, std::uint32_t last) {
      const auto it = std::upper_bound(
          x.links.begin(), x.links.end(), last,
          [](std::uint32_t value, const LinkGene& l) { return value < l.innovation; });
      return static_cast<double>(x.links.end() - it);
    };
    const double size_gap =
        std::fabs(static_cast<double>(a.links.size()) - static_cast<double>(b.links.size()));
    const double excess =
        beyond(a, b.links.back().innovation) + beyond(b, a.links.back().innovation);
    if (per_unmatched * std::max(size_gap, excess) > threshold)
      return false;
  }
  return distance_bounded(a, b, c, threshold) <= threshold;
}

}  // namespace sinew::neat
