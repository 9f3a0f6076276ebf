// The AVX2 kernels of Network (Network::Kernels), four rows or four
// sigmoids per register. Only these functions are compiled for AVX2 (by
// target attributes, not by flags for the whole file, so nothing else here
// or in the headers can leak AVX2 code into the baseline binary); Network
// calls them only when __builtin_cpu_supports("avx2"). No FMA: each lane
// does exactly the IEEE operations of the scalar and SSE2 kernels in
// Network.cpp, in the same order, so all three give the same bits; the one
// exception, exp's scaling by 2^(k >> 6) done as an integer add to the
// exponent before the last multiplication instead of a multiplication
// after it, is exact (see finish4) and so gives the same bits too.

#include <algorithm>
#include <cstdint>

#include "sinew/common/neat/Network.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define SINEW_NETWORK_AVX2 1
#endif

namespace sinew::neat {

#if defined(SINEW_NETWORK_AVX2)
namespace {

#define SINEW_AVX2 __attribute__((target("avx2")))

// values[index[0 .. 3]], by four loads rather than vgatherdpd: as fast in
// synchronous mode and no slower in feed-forward mode, which reads values
// the previous level has just stored (measured; a gather may not take
// them from the store buffer as plain loads do).
SINEW_AVX2 [[gnu::always_inline]] inline __m256d gather(const double* values,
                                                        const std::uint32_t* index) {
  const __m128d lo = _mm_loadh_pd(_mm_load_sd(values + index[0]), values + index[1]);
  const __m128d hi = _mm_loadh_pd(_mm_load_sd(values + index[2]), values + index[3]);
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(lo), hi, 1);
}

// acc + weight[4t .. 4t+3] * values[source[4t .. 4t+3]], lane by lane.
SINEW_AVX2 [[gnu::always_inline]] inline __m256d step(__m256d acc, const double* values,
                                                      const std::uint32_t* source,
                                                      const double* weight, std::uint32_t t) {
  return _mm256_add_pd(
      acc, _mm256_mul_pd(_mm256_loadu_pd(weight + 4 * t), gather(values, source + 4 * t)));
}

// The four sums of a quad of `n` steps whose slots start at source and
// weight: lane r of accumulator j is partial sum j of row r.
SINEW_AVX2 [[gnu::always_inline]] inline __m256d quad_sums(const double* values,
                                                           const std::uint32_t* source,
                                                           const double* weight, std::uint32_t n) {
  __m256d acc0 = _mm256_setzero_pd();
  __m256d acc1 = _mm256_setzero_pd();
  __m256d acc2 = _mm256_setzero_pd();
  __m256d acc3 = _mm256_setzero_pd();
  for (; n >= 4; n -= 4, source += 16, weight += 16) {
    acc0 = step(acc0, values, source, weight, 0);
    acc1 = step(acc1, values, source, weight, 1);
    acc2 = step(acc2, values, source, weight, 2);
    acc3 = step(acc3, values, source, weight, 3);
  }
  if (n > 0) {
    acc0 = step(acc0, values, source, weight, 0);
    if (n > 1) {
      acc1 = step(acc1, values, source, weight, 1);
      if (n > 2)
        acc2 = step(acc2, values, source, weight, 2);
    }
  }
  return _mm256_add_pd(_mm256_add_pd(acc0, acc1), _mm256_add_pd(acc2, acc3));
}

// quad_sums() of a quad of exactly N steps, unrolled: no loop and no
// tests, the same operations in the same order.
template <std::uint32_t N>
SINEW_AVX2 [[gnu::always_inline]] inline __m256d quad_sums_of(const double* values,
                                                              const std::uint32_t* source,
                                                              const double* weight) {
  __m256d acc[4] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(),
                    _mm256_setzero_pd()};
#pragma GCC unroll 16
  for (std::uint32_t t = 0; t < N; ++t)
    acc[t % 4] = step(acc[t % 4], values, source, weight, t);
  return _mm256_add_pd(_mm256_add_pd(acc[0], acc[1]), _mm256_add_pd(acc[2], acc[3]));
}

// Network::Kernels::sums. The slots of consecutive quads are consecutive,
// so one pointer walks them. Most quads have few steps (a network of 1,000
// links and 300 neurons averages about 3), so the loop and tests of
// quad_sums() would cost as much as the steps: a quad of up to 8 steps
// takes its unrolled copy instead. Rows are sorted by link count, so
// quads of one size come in runs and the jump to their copy is predicted.
SINEW_AVX2 void sums_avx2(const double* values, const std::uint32_t* source, const double* weight,
                          const std::uint32_t* steps, std::uint32_t begin, std::uint32_t end,
                          double* sums) {
  source += 4 * std::size_t{steps[begin]};
  weight += 4 * std::size_t{steps[begin]};
  for (std::uint32_t q = begin; q < end; ++q) {
    const std::uint32_t n = steps[q + 1] - steps[q];
    __m256d s;
    switch (n) {
      case 0:
        s = quad_sums_of<0>(values, source, weight);
        break;
      case 1:
        s = quad_sums_of<1>(values, source, weight);
        break;
      case 2:
        s = quad_sums_of<2>(values, source, weight);
        break;
      case 3:
        s = quad_sums_of<3>(values, source, weight);
        break;
      case 4:
        s = quad_sums_of<4>(values, source, weight);
        break;
      case 5:
        s = quad_sums_of<5>(values, source, weight);
        break;
      case 6:
        s = quad_sums_of<6>(values, source, weight);
        break;
      case 7:
        s = quad_sums_of<7>(values, source, weight);
        break;
      case 8:
        s = quad_sums_of<8>(values, source, weight);
        break;
      default:
        s = quad_sums(values, source, weight, n);
        break;
    }
    _mm256_storeu_pd(sums + 4 * q, s);
    source += 4 * n;
    weight += 4 * n;
  }
}

// The constants of neat::exp (Network.cpp).
constexpr double kInvLn2N = 0x1.71547652b82fep+6;
constexpr double kLn2HiN = 0x1.62e42fee00000p-7;
constexpr double kLn2LoN = 0x1.a39ef35793c76p-39;
constexpr double kShift = 0x1.8p52;
constexpr double kExpMax = 709.0;
constexpr double kExpMin = -708.0;
constexpr double kSteep = 4.9;

// The first half of y = 1 / (1 + e^(-4.9 s)) lane by lane, by the
// operations of Network.cpp's SSE2 kernel: x = -4.9 s = (k / 64) ln 2 + r,
// r and k into r and ki. Returns the lanes whose argument is in exp's
// range, all ones.
SINEW_AVX2 [[gnu::always_inline]] inline __m256d reduce4(__m256d s, double* r, std::int64_t* ki) {
  const __m256d x = _mm256_mul_pd(s, _mm256_set1_pd(-kSteep));
  const __m256d in_range = _mm256_and_pd(_mm256_cmp_pd(x, _mm256_set1_pd(kExpMax), _CMP_LE_OQ),
                                         _mm256_cmp_pd(x, _mm256_set1_pd(kExpMin), _CMP_GE_OQ));
  const __m256d shift = _mm256_set1_pd(kShift);
  const __m256d shifted = _mm256_add_pd(_mm256_mul_pd(x, _mm256_set1_pd(kInvLn2N)), shift);
  const __m256d k = _mm256_sub_pd(shifted, shift);
  _mm256_store_si256(reinterpret_cast<__m256i*>(ki),
                     _mm256_sub_epi64(_mm256_castpd_si256(shifted), _mm256_castpd_si256(shift)));
  _mm256_store_pd(r, _mm256_sub_pd(_mm256_sub_pd(x, _mm256_mul_pd(k, _mm256_set1_pd(kLn2HiN))),
                                   _mm256_mul_pd(k, _mm256_set1_pd(kLn2LoN))));
  return in_range;
}

// The second half: y = 1 / (1 + (table x 2^(k >> 6)) x e^r), e^r by
// exp_inline's polynomial in Horner's order. The table entry is scaled
// by adding k >> 6 to its exponent: exact, as every e^x in range is a
// normal number, so the product rounds as exp_inline's (table x e^r) x
// 2^(k >> 6) does. Its index is read back from memory, not extracted
// from a register: the loads are idle here, the vector units are not.
SINEW_AVX2 [[gnu::always_inline]] inline __m256d finish4(const double* r_in,
                                                         const std::int64_t* ki_in) {
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d r = _mm256_load_pd(r_in);
  __m256d poly =
      _mm256_add_pd(_mm256_set1_pd(1.0 / 24.0), _mm256_mul_pd(r, _mm256_set1_pd(1.0 / 120.0)));
  poly = _mm256_add_pd(_mm256_set1_pd(1.0 / 6.0), _mm256_mul_pd(r, poly));
  poly = _mm256_add_pd(_mm256_set1_pd(0.5), _mm256_mul_pd(r, poly));
  poly = _mm256_add_pd(one, _mm256_mul_pd(r, poly));
  poly = _mm256_add_pd(one, _mm256_mul_pd(r, poly));
  const double* const table = detail::kExp2Table;
  const __m256d entry = _mm256_insertf128_pd(
      _mm256_castpd128_pd256(
          _mm_loadh_pd(_mm_load_sd(table + (ki_in[0] & 63)), table + (ki_in[1] & 63))),
      _mm_loadh_pd(_mm_load_sd(table + (ki_in[2] & 63)), table + (ki_in[3] & 63)), 1);
  // (k >> 6) << 52, the arithmetic shift made logical by a bias of 1023 x 64.
  const __m256i ki = _mm256_load_si256(reinterpret_cast<const __m256i*>(ki_in));
  const __m256i power = _mm256_slli_epi64(
      _mm256_sub_epi64(_mm256_srli_epi64(_mm256_add_epi64(ki, _mm256_set1_epi64x(1023 * 64)), 6),
                       _mm256_set1_epi64x(1023)),
      52);
  const __m256d scaled = _mm256_castsi256_pd(_mm256_add_epi64(_mm256_castpd_si256(entry), power));
  return _mm256_div_pd(one, _mm256_add_pd(one, _mm256_mul_pd(scaled, poly)));
}

// Both halves of four lanes.
SINEW_AVX2 [[gnu::always_inline]] inline __m256d sigmoid4(__m256d s, __m256d& y) {
  alignas(32) double r[4];
  alignas(32) std::int64_t ki[4];
  const __m256d in_range = reduce4(s, r, ki);
  y = finish4(r, ki);
  return in_range;
}

// Network::Kernels::sigmoid_steepened, four at a time (a last one to three
// too: the rows of a level are padded to a multiple of four, so sums[p + 3]
// exists; only the lanes of [begin, end) are stored). The vector lanes are
// right for arguments in exp's range; the few neurons out of it are
// computed again afterwards by detail::neuron_value(), whose bits the
// lanes match in range, so that the loop makes no call (a call would cost
// every constant its register).
SINEW_AVX2 void sigmoid_steepened_avx2(const double* sums, double* out, std::uint32_t begin,
                                       std::uint32_t end) {
  // Lanes in range so far, tested once after the loop.
  __m256d all_in_range = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  std::uint32_t p = begin;
  // In chunks of up to kChunk lanes, the first halves of the whole chunk,
  // then the second halves: each lane's long chain of dependent operations
  // cut in two, so the core keeps more lanes in flight, and the second
  // halves' table loads use load ports the divisions leave idle
  // (docs/performance.md, "NEAT").
  constexpr std::uint32_t kChunk = 128;
  alignas(32) double r[kChunk];
  alignas(32) std::int64_t ki[kChunk];
  while (p + 4 <= end) {
    const std::uint32_t n = std::min(kChunk, (end - p) & ~3u);
    for (std::uint32_t i = 0; i < n; i += 4)
      all_in_range =
          _mm256_and_pd(all_in_range, reduce4(_mm256_loadu_pd(sums + p + i), r + i, ki + i));
    for (std::uint32_t i = 0; i < n; i += 4)
      _mm256_storeu_pd(out + p + i, finish4(r + i, ki + i));
    p += n;
  }
  if (p < end) {
    __m256d y;
    const __m256d in_range = sigmoid4(_mm256_loadu_pd(sums + p), y);
    const __m256i mine = _mm256_cmpgt_epi64(_mm256_set1_epi64x(end - p),
                                            _mm256_setr_epi64x(0, 1, 2, 3));  // lanes < end
    all_in_range = _mm256_and_pd(
        all_in_range,
        _mm256_or_pd(in_range, _mm256_andnot_pd(_mm256_castsi256_pd(mine),
                                                _mm256_castsi256_pd(_mm256_set1_epi64x(-1)))));
    _mm256_maskstore_pd(out + p, mine, y);
  }
  if (_mm256_movemask_pd(all_in_range) == 15)
    return;
  for (p = begin; p < end; ++p) {
    const double x = sums[p] * -kSteep;
    if (!(x <= kExpMax && x >= kExpMin))
      out[p] = detail::neuron_value(v1::NeatNeuronGene::SIGMOID_STEEPENED, sums[p]);
  }
}

#undef SINEW_AVX2

constexpr Network::Kernels kAvx2Kernels{sums_avx2, sigmoid_steepened_avx2};

}  // namespace

const Network::Kernels* detail::avx2_kernels() {
  return &kAvx2Kernels;
}

#else

const Network::Kernels* detail::avx2_kernels() {
  return nullptr;
}

#endif

}  // namespace sinew::neat
