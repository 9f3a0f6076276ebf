#include "sinew/master/stats/Stats.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <numeric>
#include <vector>

namespace sinew::stats {
namespace {

// Two-sided 97.5% quantiles of Student's t for 1..30 degrees of freedom.
constexpr double kT975[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                            2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                            2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};

double t975(int df) {
  if (df < 1)
    return 0.0;
  if (df <= 30)
    return kT975[df - 1];
  return 1.960 + 2.4 / df;  // within 0.002 of the quantile for df > 30
}

double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

// The midranks of `values`, in their order (1-based; equal values share
// the mean of their ranks), and the tie term: the sum of t^3 - t over the
// groups of t equal values (0 without ties).
struct Midranks {
  std::vector<double> rank;
  double tie_term = 0.0;
};
Midranks midranks(std::span<const double> values) {
  const std::size_t n = values.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  Midranks m{std::vector<double>(n), 0.0};
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j < n && values[order[j]] == values[order[i]])
      ++j;
    const double t = static_cast<double>(j - i);
    m.tie_term += t * t * t - t;
    for (std::size_t k = i; k < j; ++k)
      m.rank[order[k]] = 0.5 * static_cast<double>(i + 1 + j);
    i = j;
  }
  return m;
}

// Two-sided p of the normal approximation: `diff` is the statistic less its
// mean, moved `correction` towards 0 (R's continuity correction), over `sd`.
double two_sided_normal_p(double diff, double correction, double sd) {
  if (sd <= 0)
    return 1.0;
  const double z = (diff - (diff > 0 ? correction : diff < 0 ? -correction : 0.0)) / sd;
  return std::min(1.0, 2.0 * std::min(normal_cdf(z), 1.0 - normal_cdf(z)));
}

// Two-sided p from an exact distribution given as counts per statistic
// value: the tail on the statistic's side of the middle, doubled, at most 1.
double two_sided_exact_p(const std::vector<double>& counts, std::size_t statistic, bool upper) {
  const double total = std::accumulate(counts.begin(), counts.end(), 0.0);
  const auto at = counts.begin() + static_cast<std::ptrdiff_t>(statistic);
  const double tail =
      upper ? std::accumulate(at, counts.end(), 0.0) : std::accumulate(counts.begin(), at + 1, 0.0);
  return std::min(1.0, 2.0 * tail / total);
}

}  // namespace

Summary summarize(std::span<const double> values) {
  Summary s;
  s.n = static_cast<int>(values.size());
  if (s.n == 0)
    return s;
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / s.n;
  double ss = 0.0;
  for (double v : values)
    ss += (v - s.mean) * (v - s.mean);
  s.sd = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  s.ci95 = s.n > 1 ? t975(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n)) : 0.0;
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const auto n = sorted.size();
  s.median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  s.min = sorted.front();
  s.max = sorted.back();
  return s;
}

double rank_sum_p(std::span<const double> a, std::span<const double> b) {
  const std::size_t n1 = a.size(), n2 = b.size();
  if (n1 == 0 || n2 == 0)
    return 1.0;
  // Midranks of the pooled sample, a first.
  std::vector<double> pooled(a.begin(), a.end());
  pooled.insert(pooled.end(), b.begin(), b.end());
  const Midranks m = midranks(pooled);
  const double rank_sum_a =
      std::accumulate(m.rank.begin(), m.rank.begin() + static_cast<std::ptrdiff_t>(n1), 0.0);
  const double tie_term = m.tie_term;
  const bool ties = tie_term > 0;
  const double d1 = static_cast<double>(n1), d2 = static_cast<double>(n2);
  const double w = rank_sum_a - d1 * (d1 + 1) / 2;  // U statistic of a
  if (!ties && n1 < 50 && n2 < 50) {
    // Exact: counts of U over all splits, by the recursion on the largest value.
    // f[i][j][u]: arrangements of i from a and j from b with statistic u.
    const std::size_t umax = n1 * n2;
    std::vector<std::vector<std::vector<double>>> f(
        n1 + 1, std::vector<std::vector<double>>(n2 + 1, std::vector<double>(umax + 1, 0.0)));
    for (std::size_t i = 0; i <= n1; ++i) {
      for (std::size_t j = 0; j <= n2; ++j) {
        if (i == 0 || j == 0) {
          f[i][j][0] = 1.0;
          continue;
        }
        for (std::size_t u = 0; u <= i * j; ++u) {
          double c = f[i][j - 1][u];  // the largest is from b: adds nothing
          if (u >= j)
            c += f[i - 1][j][u - j];  // the largest is from a: beats all j of b
          f[i][j][u] = c;
        }
      }
    }
    return two_sided_exact_p(f[n1][n2], static_cast<std::size_t>(std::llround(w)), w > d1 * d2 / 2);
  }
  const double var = d1 * d2 / 12 * ((d1 + d2 + 1) - tie_term / ((d1 + d2) * (d1 + d2 - 1)));
  return two_sided_normal_p(w - d1 * d2 / 2, 0.5, var > 0 ? std::sqrt(var) : 0.0);
}

double rank_sum_min_p(std::size_t n1, std::size_t n2) {
  if (n1 == 0 || n2 == 0)
    return 1.0;
  // C(n1 + n2, n1) as a product, in doubles: exact enough far past any study's size.
  double splits = 1.0;
  for (std::size_t k = 1; k <= n1; ++k)
    splits = splits * static_cast<double>(n2 + k) / static_cast<double>(k);
  return std::min(1.0, 2.0 / splits);
}

double spearman(std::span<const double> x, std::span<const double> y) {
  const std::size_t n = x.size();
  if (n != y.size() || n < 3)
    return 0.0;
  const std::vector<double> rx = midranks(x).rank, ry = midranks(y).rank;
  const double mean = 0.5 * static_cast<double>(n + 1);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxy += (rx[i] - mean) * (ry[i] - mean);
    sxx += (rx[i] - mean) * (rx[i] - mean);
    syy += (ry[i] - mean) * (ry[i] - mean);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

std::vector<double> holm(std::span<const double> p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return p[a] < p[b]; });
  std::vector<double> adjusted(m);
  double running = 0.0;  // adjusted values never decrease along the sorted order
  for (std::size_t k = 0; k < m; ++k) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - k) * p[order[k]]));
    adjusted[order[k]] = running;
  }
  return adjusted;
}

PairedT paired_t(std::span<const double> a, std::span<const double> b) {
  PairedT r;
  if (a.size() != b.size() || a.size() < 2)
    return r;
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    d[i] = a[i] - b[i];
  const Summary s = summarize(d);
  r.n = s.n;
  r.df = s.n - 1;
  r.mean_difference = s.mean;
  if (s.sd == 0) {
    r.t = s.mean == 0 ? 0.0 : std::copysign(INFINITY, s.mean);
    r.p = s.mean == 0 ? 1.0 : 0.0;
    return r;
  }
  r.t = s.mean / (s.sd / std::sqrt(static_cast<double>(s.n)));
  const boost::math::students_t_distribution<double> t(r.df);
  r.p = std::min(1.0, 2.0 * boost::math::cdf(boost::math::complement(t, std::abs(r.t))));
  return r;
}

double signed_rank_p(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size())
    return 1.0;
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i])
      d.push_back(a[i] - b[i]);
  }
  const std::size_t n = d.size();
  if (n == 0)
    return 1.0;
  std::vector<double> magnitude(n);
  for (std::size_t i = 0; i < n; ++i)
    magnitude[i] = std::abs(d[i]);
  const Midranks m = midranks(magnitude);
  double v = 0.0;  // the sum of the midranks of the positive differences
  for (std::size_t i = 0; i < n; ++i) {
    if (d[i] > 0)
      v += m.rank[i];
  }
  const double tie_term = m.tie_term;
  const double dn = static_cast<double>(n);
  const double mean = dn * (dn + 1) / 4;
  if (tie_term == 0 && n < 50) {
    // counts[s]: subsets of the ranks 1..n summing to s.
    std::vector<double> counts(n * (n + 1) / 2 + 1, 0.0);
    counts[0] = 1.0;
    for (std::size_t rank = 1; rank <= n; ++rank) {
      for (std::size_t s = counts.size() - 1; s >= rank; --s)
        counts[s] += counts[s - rank];
    }
    return two_sided_exact_p(counts, static_cast<std::size_t>(std::llround(v)), v > mean);
  }
  const double var = dn * (dn + 1) * (2 * dn + 1) / 24 - tie_term / 48;
  return two_sided_normal_p(v - mean, 0.5, var > 0 ? std::sqrt(var) : 0.0);
}

QuadraticFit quadratic_fit(std::span<const double> x, std::span<const double> y) {
  QuadraticFit fit;
  fit.n = static_cast<int>(std::min(x.size(), y.size()));
  std::vector<double> distinct(x.begin(), x.begin() + fit.n);
  std::sort(distinct.begin(), distinct.end());
  if (x.size() != y.size() || fit.n < 4 ||
      std::unique(distinct.begin(), distinct.end()) - distinct.begin() < 3)
    return fit;
  const Eigen::Index n = fit.n;
  Eigen::MatrixXd design(n, 3);
  Eigen::VectorXd target(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double xi = x[static_cast<std::size_t>(i)];
    design.row(i) << 1.0, xi, xi * xi;
    target(i) = y[static_cast<std::size_t>(i)];
  }
  const Eigen::Vector3d c = design.colPivHouseholderQr().solve(target);
  fit.fitted = true;
  fit.c0 = c(0);
  fit.c1 = c(1);
  fit.c2 = c(2);
  const double rss = (target - design * c).squaredNorm();
  const double tss = (target.array() - target.mean()).matrix().squaredNorm();
  if (tss <= 0)
    return fit;  // y is constant: nothing to explain
  fit.r2 = 1.0 - rss / tss;
  const double df_residual = static_cast<double>(n - 3);
  if (rss <= 0) {
    fit.f = INFINITY;
    fit.p = 0.0;
    return fit;
  }
  fit.f = ((tss - rss) / 2.0) / (rss / df_residual);
  const boost::math::fisher_f_distribution<double> f(2.0, df_residual);
  fit.p = boost::math::cdf(boost::math::complement(f, fit.f));
  return fit;
}

}  // namespace sinew::stats
