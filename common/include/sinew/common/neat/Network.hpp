#pragma once

#include <cstdint>
#include <new>
#include <span>
#include <vector>

#include "sinew/common/neat/Genome.hpp"
#include "sinew/v1/neat.pb.h"

namespace sinew::neat {

// e^x, within 1 ulp of the exact value, computed here (a table of 64
// powers of 2 and a degree-5 polynomial) so that it gives the same bits on
// every machine, unlike libm's, which may take an FMA path on some CPUs;
// and about twice as fast. +inf above 709, 0 below -708 (where e^x is
// subnormal), NaN for NaN.
double exp(double x);

namespace detail {
// 2^(j/64), j = 0 .. 63, correctly rounded: neat::exp's table.
extern const double kExp2Table[64];
}  // namespace detail

// f(x) of one neuron (v1::NeatNeuronGene::Activation documents each); the
// sigmoids and the Gaussian use neat::exp, tanh and sine libm's.
double transfer(Activation activation, double x);

// The network a NEAT genome decodes to, in flat arrays: the incoming links
// of each computed neuron are one contiguous row of (source slot, weight),
// rows in evaluation order (CSR). Activation allocates nothing.
//
// Disabled links are left out. Each activation first writes the inputs and the bias into the neuron
// values, then snapshots every value as "previous", then computes each
// output and hidden neuron, in evaluation order, as f(sum of w * source),
// where a link reads its source's current value or its previous one:
//   - synchronous mode: every link reads the previous value (inputs and the
//     bias are already the current ones), so one activation is one step of
//     the whole network and a signal crosses one link per activation;
//   - feed-forward mode: neurons are computed in a topological order of the
//     links not flagged recurrent (depth first from each output and hidden
//     neuron in neuron order, each neuron after the sources of its links in
//     link order); such a link reads its source's current value, a
//     recurrent link or a self-loop the previous one. Should the unflagged
//     links hold a cycle (the engine never makes one, but a genome from
//     elsewhere may), the link by which the depth-first walk closes it reads
//     the previous value too.
// Neurons are computed level by level (all at once in synchronous mode; by
// depth over the current-value links in feed-forward mode, which computes
// the same values as any other topological order): each level's sums
// first, then its transfer functions, so independent neurons overlap.
// Sums over a row use four partial sums (links k, k+4, ... in each), added
// as (s0 + s1) + (s2 + s3): the same bits on every machine.
//
// The rows of a level are laid out four at a time, interleaved, so that
// SIMD lanes are rows: the SSE2 path runs two rows per register, the AVX2
// path (chosen at run time when the CPU has AVX2) four. Every path does
// the same IEEE operations per neuron in the same order, so the values do
// not depend on the path or the CPU (tested).
//
// A network is a value; copy it to run several at once. Not thread-safe.
class Network {
 public:
  using Mode = v1::NeatNetworkConfig::Mode;
  // The instruction set an activation uses; every one gives the same bits.
  enum class Simd : std::uint8_t { kScalar, kSse2, kAvx2 };
  // The widest this build and CPU run (AVX2 only if the CPU reports it).
  static Simd best_simd();
  struct Options {
    Mode mode = v1::NeatNetworkConfig::SYNCHRONOUS;
    double bias = 1.0;  // the bias neuron's value
  };

  Network() = default;
  // Throws sinew::Error naming the problem if validate(genome) fails.
  explicit Network(const Genome& genome, Options options);
  Network(const Genome& genome) : Network(genome, Options{}) {}

  std::size_t input_count() const { return inputs_; }
  std::size_t output_count() const { return outputs_; }
  std::size_t neuron_count() const { return neurons_; }
  std::size_t link_count() const { return links_; }  // enabled links
  Mode mode() const { return options_.mode; }
  // best_simd() unless set_simd() chose another; for tests and benchmarks.
  Simd simd() const { return simd_; }
  // Uses `simd`, or best_simd() if this CPU cannot run it.
  void set_simd(Simd simd);

  // Every neuron's value (current and previous) back to 0, the state a new
  // network starts in.
  void reset();
  // One activation with inputs[0 .. input_count()). The caller guarantees
  // the size; nothing is checked here.
  void activate(const double* inputs);
  void activate(std::span<const double> inputs) { activate(inputs.data()); }

  // The outputs of the last activation (0 before the first), in the
  // genome's order.
  std::span<const double> outputs() const { return {ordered_.data() + inputs_ + 1, outputs_}; }
  // Every neuron's current value, in the genome's neuron order (gathered
  // from the rows on each call; outputs() is part of the same span).
  std::span<const double> values() const;

  // The kernels each instruction set provides (NetworkAvx2.cpp has the
  // AVX2 ones); internal.
  struct Kernels {
    // sums[4q + r] for quads q in [begin, end): row r of quad q sums
    // weight[4s + r] * values[source[4s + r]] over its steps s in
    // [steps[q], steps[q + 1]), step s - steps[q] into partial sum
    // (s - steps[q]) mod 4.
    void (*sums)(const double* values, const std::uint32_t* source, const double* weight,
                 const std::uint32_t* steps, std::uint32_t begin, std::uint32_t end, double* sums);
    // out[p] = 1 / (1 + e^(-4.9 sums[p])) for p in [begin, end).
    void (*sigmoid_steepened)(const double* sums, double* out, std::uint32_t begin,
                              std::uint32_t end);
  };

 private:
  Options options_;
  std::size_t inputs_ = 0;
  std::size_t outputs_ = 0;
  std::size_t neurons_ = 0;
  // A run of rows of one level with one transfer function.
  struct Group {
    std::uint32_t begin = 0;  // rows [begin, end) of order_
    std::uint32_t end = 0;
    Activation function = v1::NeatNeuronGene::SIGMOID_STEEPENED;
  };
  struct Level {
    std::uint32_t group_begin = 0;  // groups_ [group_begin, group_end)
    std::uint32_t group_end = 0;
    std::uint32_t quad_begin = 0;  // rows [4 quad_begin, 4 quad_end)
    std::uint32_t quad_end = 0;
  };

  // Storage the kernels read 32 bytes at a time, on 64-byte boundaries so
  // that no aligned quad of it straddles a cache line.
  template <class T>
  struct CacheAligned {
    using value_type = T;
    CacheAligned() = default;
    template <class U>
    explicit CacheAligned(const CacheAligned<U>&) {}
    T* allocate(std::size_t n) {
      return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{64}));
    }
    void deallocate(T* p, std::size_t) { ::operator delete (p, std::align_val_t{64}); }
    friend bool operator==(const CacheAligned&, const CacheAligned&) { return true; }
  };
  using Doubles = std::vector<double, CacheAligned<double>>;

  // Rows: each level's computed neurons, by transfer function, then by
  // link count, padded to a multiple of 4 rows (padding rows have no links
  // and belong to no group). Quad q is rows 4q .. 4q+3; its links are the
  // steps steps_[q] .. steps_[q+1], one link of each row per step (4 slots
  // of source_ and weight_), as many steps as its longest row, shorter rows
  // padded with weight-0 links from a zero slot (adding +0 changes no sum:
  // the partial sums start at +0 and so are never -0).
  std::vector<std::uint32_t> order_;         // per row: its neuron (kPadding for padding rows)
  std::vector<Group> groups_;                // rows cut into runs of one function
  std::vector<Level> levels_;                // in evaluation order
  std::vector<std::uint32_t> steps_;         // quads + 1 offsets
  std::vector<std::uint32_t> source_;        // per slot: index into the values read, see values_
  Doubles weight_;                           // per slot
  Doubles sums_;                             // per row: the weighted sum of this activation
  std::vector<std::uint32_t> output_slots_;  // per output: its value's index in a buffer
  std::size_t links_ = 0;                    // enabled links
  static constexpr std::uint32_t kPadding = 0xffffffffU;
  // Two buffers of slots_ values each: the inputs and the bias (inputs_ +
  // 1), unused slots up to rows_at_, then one value per row (row p at
  // rows_at_ + p, so that a level's transfer functions store their results
  // side by side, each quad of rows on a 32-byte boundary), then unused
  // slots and a 0 (the zero slot, at slots_ - 1). Synchronous: the buffers take turns
  // as previous and current (sources relative to the previous buffer), so
  // nothing is copied. Feed-forward: the first buffer is current, the
  // second previous (a source below slots_ reads the current value, one
  // at slots_ + i the previous value of slot i).
  Doubles values_;
  std::size_t rows_at_ = 0;  // row 0's slot: inputs_ + 1 rounded up to a multiple of 4
  std::size_t slots_ = 0;    // a multiple of 4
  std::size_t current_ = 0;  // offset of the current buffer: 0 or slots_
  // Every neuron's value in the genome's order: the inputs, the bias and
  // the outputs after each activation, the hidden neurons when values()
  // is called.
  mutable std::vector<double> ordered_;
  static const Kernels& kernels_for(Simd simd);
  Simd simd_ = best_simd();
  const Kernels* kernels_ = &kernels_for(simd_);
};

namespace detail {
// transfer(activation, sum) as a neuron takes it: a NaN is always the
// positive quiet NaN, so that no value depends on the path or the CPU.
double neuron_value(Activation activation, double sum);
// The AVX2 kernels (NetworkAvx2.cpp, compiled for AVX2 by target
// attributes), or null where this build has none. Call them only when the
// CPU has AVX2.
const Network::Kernels* avx2_kernels();
}  // namespace detail

}  // namespace sinew::neat
