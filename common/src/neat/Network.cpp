#include "sinew/common/neat/Network.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "sinew/common/Error.hpp"

namespace sinew::neat {

const double detail::kExp2Table[64] = {
    0x1.0000000000000p+0, 0x1.02c9a3e778061p+0, 0x1.059b0d3158574p+0, 0x1.0874518759bc8p+0,
    0x1.0b5586cf9890fp+0, 0x1.0e3ec32d3d1a2p+0, 0x1.11301d0125b51p+0, 0x1.1429aaea92de0p+0,
    0x1.172b83c7d517bp+0, 0x1.1a35beb6fcb75p+0, 0x1.1d4873168b9aap+0, 0x1.2063b88628cd6p+0,
    0x1.2387a6e756238p+0, 0x1.26b4565e27cddp+0, 0x1.29e9df51fdee1p+0, 0x1.2d285a6e4030bp+0,
    0x1.306fe0a31b715p+0, 0x1.33c08b26416ffp+0, 0x1.371a7373aa9cbp+0, 0x1.3a7db34e59ff7p+0,
    0x1.3dea64c123422p+0, 0x1.4160a21f72e2ap+0, 0x1.44e086061892dp+0, 0x1.486a2b5c13cd0p+0,
    0x1.4bfdad5362a27p+0, 0x1.4f9b2769d2ca7p+0, 0x1.5342b569d4f82p+0, 0x1.56f4736b527dap+0,
    0x1.5ab07dd485429p+0, 0x1.5e76f15ad2148p+0, 0x1.6247eb03a5585p+0, 0x1.6623882552225p+0,
    0x1.6a09e667f3bcdp+0, 0x1.6dfb23c651a2fp+0, 0x1.71f75e8ec5f74p+0, 0x1.75feb564267c9p+0,
    0x1.7a11473eb0187p+0, 0x1.7e2f336cf4e62p+0, 0x1.82589994cce13p+0, 0x1.868d99b4492edp+0,
    0x1.8ace5422aa0dbp+0, 0x1.8f1ae99157736p+0, 0x1.93737b0cdc5e5p+0, 0x1.97d829fde4e50p+0,
    0x1.9c49182a3f090p+0, 0x1.a0c667b5de565p+0, 0x1.a5503b23e255dp+0, 0x1.a9e6b5579fdbfp+0,
    0x1.ae89f995ad3adp+0, 0x1.b33a2b84f15fbp+0, 0x1.b7f76f2fb5e47p+0, 0x1.bcc1e904bc1d2p+0,
    0x1.c199bdd85529cp+0, 0x1.c67f12e57d14bp+0, 0x1.cb720dcef9069p+0, 0x1.d072d4a07897cp+0,
    0x1.d5818dcfba487p+0, 0x1.da9e603db3285p+0, 0x1.dfc97337b9b5fp+0, 0x1.e502ee78b3ff6p+0,
    0x1.ea4afa2a490dap+0, 0x1.efa1bee615a27p+0, 0x1.f50765b6e4540p+0, 0x1.fa7c1819e90d8p+0,
};

namespace {

using detail::kExp2Table;

// x = (k / 64) ln 2 + r, |r| <= ln 2 / 128; e^x = 2^(k >> 6) 2^((k & 63) / 64) e^r.
constexpr double kInvLn2N = 0x1.71547652b82fep+6;  // 64 / ln 2
constexpr double kLn2HiN = 0x1.62e42fee00000p-7;   // ln 2 / 64, high 32 bits: k kLn2HiN is exact
constexpr double kLn2LoN = 0x1.a39ef35793c76p-39;  // the rest of ln 2 / 64
constexpr double kShift = 0x1.8p52;                // adding it rounds to an integer
constexpr double kExpMax = 709.0;
constexpr double kExpMin = -708.0;
constexpr double kSteep = 4.9;

[[gnu::always_inline]] inline double exp_inline(double x) {
  if (x != x)
    return x;
  if (x > kExpMax)
    return std::numeric_limits<double>::infinity();
  if (x < kExpMin)
    return 0.0;
  const double shifted = x * kInvLn2N + kShift;
  const double k = shifted - kShift;
  const auto ki = static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(shifted) -
                                            std::bit_cast<std::uint64_t>(kShift));
  const double r = (x - k * kLn2HiN) - k * kLn2LoN;
  const double p =
      1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0)))));
  const auto exponent = static_cast<std::uint64_t>((ki >> 6) + 1023) << 52;
  return (kExp2Table[ki & 63] * p) * std::bit_cast<double>(exponent);
}

// Every NaN a neuron takes is this one, whichever path computed it: of two
// NaN operands x86 returns the first, and which is first in a commutative
// operation is the compiler's choice. Only scalar code can make a NaN (the
// vector lanes take arguments in exp's range only), so it is done there.
[[gnu::always_inline]] inline double canonical(double y) {
  return y != y ? std::numeric_limits<double>::quiet_NaN() : y;
}

[[gnu::always_inline]] inline double sigmoid_value(double sum) {
  return canonical(1.0 / (1.0 + exp_inline(-kSteep * sum)));
}

// out[p] = 1 / (1 + e^(-4.9 sums[p])) for p in [begin, end).
// Two at a time with SSE2 where both are in range: lane by lane the same
// IEEE operations as exp_inline (the exponent by a logical shift of
// k + 1023 x 64, equal to (k >> 6) + 1023 for every k in range), so the
// same bits; a pair with an argument out of range goes the scalar way.
#if defined(__SSE2__)
void sigmoid_steepened_sse2(const double* sums, double* out, std::uint32_t begin,
                            std::uint32_t end) {
  std::uint32_t p = begin;
  const __m128d steep = _mm_set1_pd(-kSteep);
  const __m128d inv = _mm_set1_pd(kInvLn2N);
  const __m128d hi = _mm_set1_pd(kLn2HiN);
  const __m128d lo = _mm_set1_pd(kLn2LoN);
  const __m128d shift = _mm_set1_pd(kShift);
  const __m128d one = _mm_set1_pd(1.0);
  const __m128d c2 = _mm_set1_pd(0.5);
  const __m128d c3 = _mm_set1_pd(1.0 / 6.0);
  const __m128d c4 = _mm_set1_pd(1.0 / 24.0);
  const __m128d c5 = _mm_set1_pd(1.0 / 120.0);
  const __m128d top = _mm_set1_pd(kExpMax);
  const __m128d bottom = _mm_set1_pd(kExpMin);
  const __m128i bias = _mm_set1_epi64x(1023 * 64);
  for (; p + 2 <= end; p += 2) {
    const __m128d x = _mm_mul_pd(_mm_loadu_pd(sums + p), steep);
    if (_mm_movemask_pd(_mm_and_pd(_mm_cmple_pd(x, top), _mm_cmpge_pd(x, bottom))) != 3) {
      out[p] = sigmoid_value(sums[p]);
      out[p + 1] = sigmoid_value(sums[p + 1]);
      continue;
    }
    const __m128d shifted = _mm_add_pd(_mm_mul_pd(x, inv), shift);
    const __m128d k = _mm_sub_pd(shifted, shift);
    const __m128i ki = _mm_sub_epi64(_mm_castpd_si128(shifted), _mm_castpd_si128(shift));
    const __m128d r = _mm_sub_pd(_mm_sub_pd(x, _mm_mul_pd(k, hi)), _mm_mul_pd(k, lo));
    __m128d poly = _mm_add_pd(c4, _mm_mul_pd(r, c5));
    poly = _mm_add_pd(c3, _mm_mul_pd(r, poly));
    poly = _mm_add_pd(c2, _mm_mul_pd(r, poly));
    poly = _mm_add_pd(one, _mm_mul_pd(r, poly));
    poly = _mm_add_pd(one, _mm_mul_pd(r, poly));
    const auto j0 = static_cast<std::uint64_t>(_mm_cvtsi128_si64(ki)) & 63;
    const auto j1 = static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(ki, ki))) & 63;
    const __m128d table = _mm_set_pd(kExp2Table[j1], kExp2Table[j0]);
    const __m128i exponent = _mm_slli_epi64(_mm_srli_epi64(_mm_add_epi64(ki, bias), 6), 52);
    const __m128d e = _mm_mul_pd(_mm_mul_pd(table, poly), _mm_castsi128_pd(exponent));
    const __m128d y = _mm_div_pd(one, _mm_add_pd(one, e));
    _mm_storeu_pd(out + p, y);
  }
  for (; p < end; ++p)
    out[p] = sigmoid_value(sums[p]);
}
#endif

void sigmoid_steepened_scalar(const double* sums, double* out, std::uint32_t begin,
                              std::uint32_t end) {
  for (std::uint32_t p = begin; p < end; ++p)
    out[p] = sigmoid_value(sums[p]);
}

// Network::Kernels::sums, one row at a time.
void sums_scalar(const double* values, const std::uint32_t* source, const double* weight,
                 const std::uint32_t* steps, std::uint32_t begin, std::uint32_t end, double* sums) {
  for (std::uint32_t q = begin; q < end; ++q) {
    for (std::uint32_t r = 0; r < 4; ++r) {
      double s[4] = {0.0, 0.0, 0.0, 0.0};
      for (std::uint32_t t = steps[q]; t < steps[q + 1]; ++t)
        s[(t - steps[q]) & 3] += weight[4 * t + r] * values[source[4 * t + r]];
      sums[4 * q + r] = (s[0] + s[1]) + (s[2] + s[3]);
    }
  }
}

#if defined(__SSE2__)
// Network::Kernels::sums, rows 0 and 1 of a quad in one register, rows 2
// and 3 in another: lane by lane the same operations as sums_scalar.
void sums_sse2(const double* values, const std::uint32_t* source, const double* weight,
               const std::uint32_t* steps, std::uint32_t begin, std::uint32_t end, double* sums) {
  for (std::uint32_t q = begin; q < end; ++q) {
    __m128d a[4] = {_mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd()};
    __m128d b[4] = {_mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd(), _mm_setzero_pd()};
    const auto step = [&](std::uint32_t t, int j) {
      const std::uint32_t* src = source + 4 * t;
      const double* w = weight + 4 * t;
      const __m128d v01 = _mm_loadh_pd(_mm_load_sd(values + src[0]), values + src[1]);
      const __m128d v23 = _mm_loadh_pd(_mm_load_sd(values + src[2]), values + src[3]);
      a[j] = _mm_add_pd(a[j], _mm_mul_pd(_mm_loadu_pd(w), v01));
      b[j] = _mm_add_pd(b[j], _mm_mul_pd(_mm_loadu_pd(w + 2), v23));
    };
    std::uint32_t t = steps[q];
    const std::uint32_t last = steps[q + 1];
    for (; t + 4 <= last; t += 4) {
      step(t, 0);
      step(t + 1, 1);
      step(t + 2, 2);
      step(t + 3, 3);
    }
    for (int j = 0; t < last; ++t, ++j)
      step(t, j);
    _mm_storeu_pd(sums + 4 * q, _mm_add_pd(_mm_add_pd(a[0], a[1]), _mm_add_pd(a[2], a[3])));
    _mm_storeu_pd(sums + 4 * q + 2, _mm_add_pd(_mm_add_pd(b[0], b[1]), _mm_add_pd(b[2], b[3])));
  }
}
#endif

constexpr Network::Kernels kScalarKernels{sums_scalar, sigmoid_steepened_scalar};
#if defined(__SSE2__)
constexpr Network::Kernels kSse2Kernels{sums_sse2, sigmoid_steepened_sse2};
#endif

}  // namespace

double exp(double x) {
  return exp_inline(x);
}

double transfer(Activation activation, double x) {
  switch (activation) {
    case v1::NeatNeuronGene::SIGMOID_STEEPENED:
      return 1.0 / (1.0 + exp_inline(-kSteep * x));
    case v1::NeatNeuronGene::SIGMOID:
      return 1.0 / (1.0 + neat::exp(-x));
    case v1::NeatNeuronGene::SIGNED_SIGMOID:
      return 2.0 / (1.0 + neat::exp(-4.9 * x)) - 1.0;
    case v1::NeatNeuronGene::TANH:
      return std::tanh(x);
    case v1::NeatNeuronGene::GAUSSIAN:
      return neat::exp(-x * x);
    case v1::NeatNeuronGene::LINEAR:
      return x;
    case v1::NeatNeuronGene::STEP:
      return x > 0.0 ? 1.0 : 0.0;
    case v1::NeatNeuronGene::RELU:
      return x > 0.0 ? x : 0.0;
    case v1::NeatNeuronGene::SINE:
      return std::sin(x);
    case v1::NeatNeuronGene::ABS:
      return std::fabs(x);
  }
  return x;
}

double detail::neuron_value(Activation activation, double sum) {
  return canonical(transfer(activation, sum));
}

namespace {

// Evaluation order of the computed neurons (positions inputs+1 .. n-1) for
// feed-forward mode: depth first from each computed neuron in neuron order,
// a neuron after the sources of its unflagged links (in link order). A
// source still on the depth-first path closes a cycle; it comes later, so
// its link reads the previous value.
std::vector<std::uint32_t> topological_order(const Genome& g,
                                             const std::vector<std::uint32_t>& from_pos,
                                             const std::vector<std::uint32_t>& to_pos) {
  const std::size_t n = g.neurons.size();
  const std::size_t first = g.inputs + 1;  // inputs and bias are never computed
  std::vector<std::uint32_t> begin(n + 1, 0);
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (g.links[k].enabled && !g.links[k].recurrent && from_pos[k] != to_pos[k] &&
        from_pos[k] >= first)
      ++begin[to_pos[k] + 1];
  }
  for (std::size_t i = 0; i < n; ++i)
    begin[i + 1] += begin[i];
  std::vector<std::uint32_t> sources(begin[n]);
  std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (g.links[k].enabled && !g.links[k].recurrent && from_pos[k] != to_pos[k] &&
        from_pos[k] >= first)
      sources[fill[to_pos[k]]++] = from_pos[k];
  }
  enum : std::uint8_t { kNew, kOnPath, kDone };
  std::vector<std::uint8_t> state(n, kNew);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> path;  // (neuron, next source index)
  std::vector<std::uint32_t> order;
  order.reserve(n - first);
  for (std::size_t root = first; root < n; ++root) {
    if (state[root] != kNew)
      continue;
    state[root] = kOnPath;
    path.emplace_back(static_cast<std::uint32_t>(root), begin[root]);
    while (!path.empty()) {
      const std::uint32_t v = path.back().first;
      const std::uint32_t k = path.back().second;
      if (k < begin[v + 1]) {
        ++path.back().second;
        const std::uint32_t u = sources[k];
        if (state[u] == kNew) {
          state[u] = kOnPath;
          path.emplace_back(u, begin[u]);
        }
      } else {
        state[v] = kDone;
        order.push_back(v);
        path.pop_back();
      }
    }
  }
  return order;
}

}  // namespace

Network::Network(const Genome& g, Options options) : options_(options) {
  const std::string problem = validate(g);
  if (!problem.empty())
    throw Error("cannot decode NEAT genome " + std::to_string(g.id) + ": " + problem);
  inputs_ = g.inputs;
  outputs_ = g.outputs;
  neurons_ = g.neurons.size();
  const std::size_t fixed = inputs_ + 1;

  std::vector<std::uint32_t> from_pos;
  std::vector<std::uint32_t> to_pos;
  g.link_positions(from_pos, to_pos);

  // Which links read their source's current value: in feed-forward mode
  // the unflagged ones the depth-first order does not run backwards.
  std::vector<bool> current(g.links.size(), false);
  std::vector<std::uint32_t> level(neurons_, 0);  // synchronous: all one level
  if (options_.mode == v1::NeatNetworkConfig::FEED_FORWARD) {
    const std::vector<std::uint32_t> dfs = topological_order(g, from_pos, to_pos);
    std::vector<std::uint32_t> rank(neurons_, 0);  // inputs and bias 0, before everything
    for (std::size_t p = 0; p < dfs.size(); ++p)
      rank[dfs[p]] = static_cast<std::uint32_t>(p + 1);
    for (std::size_t k = 0; k < g.links.size(); ++k) {
      const LinkGene& l = g.links[k];
      current[k] = l.enabled && !l.recurrent && rank[from_pos[k]] < rank[to_pos[k]];
    }
    // Any topological order of the current links computes the same values;
    // ordering by depth puts independent neurons side by side, so the CPU
    // overlaps them instead of waiting on each in turn.
    std::vector<std::uint32_t> depth(neurons_, 0);
    std::vector<std::vector<std::uint32_t>> into(neurons_);
    for (std::size_t k = 0; k < g.links.size(); ++k) {
      if (current[k] && from_pos[k] >= fixed)
        into[to_pos[k]].push_back(from_pos[k]);
    }
    for (std::uint32_t v : dfs) {
      for (std::uint32_t u : into[v])
        depth[v] = std::max(depth[v], depth[u] + 1);
    }
    order_ = dfs;
    for (std::uint32_t v : order_)
      level[v] = depth[v];
  } else {
    order_.reserve(neurons_ - fixed);
    for (std::size_t i = fixed; i < neurons_; ++i)
      order_.push_back(static_cast<std::uint32_t>(i));
  }
  // Incoming enabled links per neuron.
  std::vector<std::uint32_t> count(neurons_, 0);
  links_ = 0;
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (g.links[k].enabled) {
      ++count[to_pos[k]];
      ++links_;
    }
  }
  // Within a level neurons are independent: sort them by transfer function,
  // so each level is a run of sums, then one tight loop per function, and
  // by link count, so the four rows of a quad have about as many links.
  std::stable_sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (level[a] != level[b])
      return level[a] < level[b];
    if (g.neurons[a].activation != g.neurons[b].activation)
      return g.neurons[a].activation < g.neurons[b].activation;
    return count[a] < count[b];
  });
  // Rows level by level, each level padded to a multiple of 4 rows.
  std::vector<std::uint32_t> sorted;
  sorted.swap(order_);
  std::vector<std::uint32_t> row_of(neurons_, 0);
  std::vector<std::uint32_t> row_links;  // per row; padding rows 0
  for (std::size_t p = 0; p < sorted.size();) {
    Level lv;
    lv.group_begin = static_cast<std::uint32_t>(groups_.size());
    lv.quad_begin = static_cast<std::uint32_t>(order_.size() / 4);
    const std::uint32_t this_level = level[sorted[p]];
    for (; p < sorted.size() && level[sorted[p]] == this_level; ++p) {
      const std::uint32_t v = sorted[p];
      const auto row = static_cast<std::uint32_t>(order_.size());
      if (groups_.size() == lv.group_begin || g.neurons[v].activation != groups_.back().function)
        groups_.push_back({row, row, g.neurons[v].activation});
      groups_.back().end = row + 1;
      row_of[v] = row;
      order_.push_back(v);
      row_links.push_back(count[v]);
    }
    while (order_.size() % 4 != 0) {
      order_.push_back(kPadding);  // in no group: never written
      row_links.push_back(0);
    }
    lv.group_end = static_cast<std::uint32_t>(groups_.size());
    lv.quad_end = static_cast<std::uint32_t>(order_.size() / 4);
    levels_.push_back(lv);
  }

  // Quad q takes as many steps as its longest row; link t of row r of the
  // quad (in innovation order) is slot 4 (steps_[q] + t) + r. The other
  // slots are weight-0 links from the zero slot.
  const std::size_t quads = order_.size() / 4;
  steps_.assign(quads + 1, 0);
  for (std::size_t q = 0; q < quads; ++q) {
    const std::uint32_t longest = std::max(std::max(row_links[4 * q], row_links[4 * q + 1]),
                                           std::max(row_links[4 * q + 2], row_links[4 * q + 3]));
    steps_[q + 1] = steps_[q] + longest;
  }
  rows_at_ = (fixed + 3) / 4 * 4;
  slots_ = (rows_at_ + order_.size() + 1 + 3) / 4 * 4;
  const auto zero = static_cast<std::uint32_t>(slots_ - 1);
  const auto slot_of = [&](std::uint32_t v) {
    return v < fixed ? v : static_cast<std::uint32_t>(rows_at_ + row_of[v]);
  };
  source_.assign(4 * std::size_t{steps_.back()}, zero);
  weight_.assign(source_.size(), 0.0);
  std::vector<std::uint32_t> filled(neurons_, 0);
  for (std::size_t k = 0; k < g.links.size(); ++k) {
    if (!g.links[k].enabled)
      continue;
    const std::uint32_t a = from_pos[k];
    const std::uint32_t row = row_of[to_pos[k]];
    const std::size_t slot = 4 * (std::size_t{steps_[row / 4]} + filled[to_pos[k]]++) + row % 4;
    // Synchronous: every link reads the previous buffer, which is what the
    // kernels get, so a's slot; feed-forward: current the slot, previous
    // slots_ + the slot.
    const bool previous = options_.mode == v1::NeatNetworkConfig::FEED_FORWARD && !current[k];
    source_[slot] = static_cast<std::uint32_t>((previous ? slots_ : 0) + slot_of(a));
    weight_[slot] = g.links[k].weight;
  }
  sums_.assign(order_.size(), 0.0);
  values_.assign(2 * slots_, 0.0);
  current_ = 0;
  for (std::size_t i = 0; i < outputs_; ++i)
    output_slots_.push_back(slot_of(static_cast<std::uint32_t>(inputs_ + 1 + i)));
  ordered_.assign(neurons_, 0.0);
}

Network::Simd Network::best_simd() {
#if defined(__x86_64__) || defined(__i386__)
  static const Simd best = [] {
    __builtin_cpu_init();
    if (detail::avx2_kernels() != nullptr && __builtin_cpu_supports("avx2"))
      return Simd::kAvx2;
#if defined(__SSE2__)
    return Simd::kSse2;
#else
    return Simd::kScalar;
#endif
  }();
  return best;
#else
  return Simd::kScalar;
#endif
}

const Network::Kernels& Network::kernels_for(Simd simd) {
  switch (simd) {
    case Simd::kAvx2:
      if (best_simd() == Simd::kAvx2)
        return *detail::avx2_kernels();
      [[fallthrough]];
    case Simd::kSse2:
#if defined(__SSE2__)
      return kSse2Kernels;
#endif
    case Simd::kScalar:
      break;
  }
  return kScalarKernels;
}

void Network::set_simd(Simd simd) {
  simd_ = simd;
  if (simd == Simd::kAvx2 && best_simd() != Simd::kAvx2)
    simd_ = best_simd();
#if !defined(__SSE2__)
  if (simd_ == Simd::kSse2)
    simd_ = Simd::kScalar;
#endif
  kernels_ = &kernels_for(simd_);
}

void Network::reset() {
  std::fill(values_.begin(), values_.end(), 0.0);
  std::fill(ordered_.begin(), ordered_.end(), 0.0);
}

std::span<const double> Network::values() const {
  const double* const current = values_.data() + current_;
  for (std::size_t p = 0; p < order_.size(); ++p) {
    if (order_[p] != kPadding)
      ordered_[order_[p]] = current[rows_at_ + p];
  }
  return ordered_;
}

void Network::activate(const double* inputs) {
  double* const base = values_.data();
  double* read = base;  // the values links read: current and previous (feed-forward)
  double* write = base;
  if (options_.mode == v1::NeatNetworkConfig::FEED_FORWARD) {
    if (inputs_ > 0)
      std::memcpy(base, inputs, inputs_ * sizeof(double));
    base[inputs_] = options_.bias;
    std::memcpy(base + slots_, base, slots_ * sizeof(double));
  } else {
    // The last activation's values are this one's previous values; every
    // computed neuron is written again, into the other buffer.
    read = base + current_;
    current_ = slots_ - current_;
    write = base + current_;
    for (double* buffer : {read, write}) {
      if (inputs_ > 0)
        std::memcpy(buffer, inputs, inputs_ * sizeof(double));
      buffer[inputs_] = options_.bias;
    }
  }
  const Kernels& kernels = *kernels_;
  double* const sums = sums_.data();
  double* const rows = write + rows_at_;
  for (const Level& lv : levels_) {
    kernels.sums(read, source_.data(), weight_.data(), steps_.data(), lv.quad_begin, lv.quad_end,
                 sums);
    for (std::uint32_t i = lv.group_begin; i < lv.group_end; ++i) {
      const Group& group = groups_[i];
      if (group.function == v1::NeatNeuronGene::SIGMOID_STEEPENED) {
        kernels.sigmoid_steepened(sums, rows, group.begin, group.end);
      } else {
        for (std::uint32_t p = group.begin; p < group.end; ++p)
          rows[p] = detail::neuron_value(group.function, sums[p]);
      }
    }
  }
  if (inputs_ > 0)
    std::memcpy(ordered_.data(), inputs, inputs_ * sizeof(double));
  ordered_[inputs_] = options_.bias;
  for (std::size_t i = 0; i < outputs_; ++i)
    ordered_[inputs_ + 1 + i] = write[output_slots_[i]];
}

}  // namespace sinew::neat
