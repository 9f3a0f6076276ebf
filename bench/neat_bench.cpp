// sinew_bench_neat: the cost of NEAT's evolutionary step and of its
// networks (docs/performance.md, "NEAT").
//
//   sinew_bench_neat [Google Benchmark flags]
//
// BM_Epoch/P: one epoch (rank, share, allocate, reproduce, speciate) of a
// population of P genomes of about 1,000 links (22 inputs, 16 outputs, as
// the comparison with MultiNEAT), the dissertation's table 7.1
// parameters, random fitness. BM_Activate: one activation of such a network
// (BM_Activate*Sse2: without AVX2).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/common/neat/Network.hpp"
#include "sinew/master/evolution/neat/Mutation.hpp"
#include "sinew/master/evolution/neat/Neat.hpp"

namespace {

using namespace sinew;
using namespace sinew::neat;

constexpr std::uint32_t kInputs = 22;
constexpr std::uint32_t kOutputs = 16;
constexpr std::size_t kLinks = 1000;

// A genome grown from the seed by add-neuron and add-link mutations until
// it has kLinks links, `hidden` of the mutations (or as many as fit) adding
// neurons.
Genome grown_genome(InnovationHistory& history, const Settings& settings, Rng& rng,
                    std::size_t hidden = 120) {
  Genome g = seed_genome(kInputs, kOutputs, settings.shared.output_activation());
  for (LinkGene& l : g.links)
    l.weight = rng.uniform(-1.0, 1.0);
  while (g.links.size() < kLinks) {
    const double left = static_cast<double>(kLinks - g.links.size());
    const double neurons_left = static_cast<double>(hidden) - static_cast<double>(g.hidden_count());
    if (neurons_left > 0 && rng.chance(std::min(1.0, neurons_left / left))) {
      add_neuron(g, history, settings, rng);
    } else {
      add_link(g, history, settings, rng);
    }
  }
  return g;
}

// A population of `size` variants of one grown genome (each a few
// mutations away, as after a long run), in one species, then one epoch so
// that it is speciated as the engine would.
Population grown_population(const Neat& neat, Rng& rng) {
  Population p = neat.initial_population(rng);
  const Genome base = grown_genome(p.innovations, neat.settings(), rng);
  for (Genome& g : p.genomes) {
    const std::uint64_t id = g.id;
    g = base;
    g.id = id;
    for (int m = 0; m < 5; ++m)
      mutate(g, p.innovations, neat.settings(), rng);
  }
  Species all;
  all.id = p.next_species_id++;
  all.representative = p.genomes.front();
  for (std::uint32_t i = 0; i < p.genomes.size(); ++i)
    all.members.push_back(i);
  p.species = {all};
  std::vector<double> fitness(p.genomes.size());
  for (int warmup = 0; warmup < 3; ++warmup) {
    for (double& f : fitness)
      f = rng.uniform(1.0, 100.0);
    neat.epoch(p, fitness, rng);
  }
  return p;
}

void BM_Epoch(benchmark::State& state) {
  v1::NeatConfig config;  // the dissertation's table 7.1 (Sinew's defaults)
  config.set_population(static_cast<int>(state.range(0)));
  config.mutable_multineat();
  const Neat neat(config, kInputs, kOutputs);
  Rng rng(1);
  const Population start = grown_population(neat, rng);
  std::vector<double> fitness(start.genomes.size());
  double links = 0.0;
  for (const Genome& g : start.genomes)
    links += static_cast<double>(g.links.size());
  std::size_t species = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Population p = start;
    for (double& f : fitness)
      f = rng.uniform(1.0, 100.0);
    state.ResumeTiming();
    neat.epoch(p, fitness, rng);
    benchmark::DoNotOptimize(p.genomes.data());
    species = p.species.size();
    state.PauseTiming();
    p = Population{};  // freeing the old generation is not the epoch's cost
    state.ResumeTiming();
  }
  state.counters["mean_links"] = links / static_cast<double>(start.genomes.size());
  state.counters["species"] = static_cast<double>(species);
}
BENCHMARK(BM_Epoch)->Arg(150)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

void activate(benchmark::State& state, Network::Mode mode,
              Network::Simd simd = Network::best_simd()) {
  v1::NeatConfig config;
  config.mutable_multineat();
  config.set_recurrent_prob(0.25);
  const Settings settings = resolve(config);
  Rng rng(7);
  Genome seed = seed_genome(kInputs, kOutputs, settings.shared.output_activation());
  InnovationHistory history(seed);
  const Genome g = grown_genome(history, settings, rng, static_cast<std::size_t>(state.range(0)));
  Network net(g, {mode, 1.0});
  net.set_simd(simd);
  if (net.simd() != simd) {
    state.SkipWithError("this CPU cannot run that instruction set");
    return;
  }
  std::vector<std::vector<double>> inputs(64, std::vector<double>(kInputs));
  for (auto& in : inputs) {
    for (double& x : in)
      x = rng.uniform(-1.0, 1.0);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    net.activate(inputs[i++ % inputs.size()]);
    benchmark::DoNotOptimize(net.outputs().data());
  }
  state.counters["links"] = static_cast<double>(net.link_count());
  state.counters["hidden"] = static_cast<double>(g.hidden_count());
}

void BM_ActivateSynchronous(benchmark::State& state) {
  activate(state, v1::NeatNetworkConfig::SYNCHRONOUS);
}
void BM_ActivateFeedForward(benchmark::State& state) {
  activate(state, v1::NeatNetworkConfig::FEED_FORWARD);
}
// The argument is the hidden neuron count: each costs a transfer function
// (an exp) per activation, so it matters as much as the links. These use
// the widest instruction set the CPU has (AVX2 where it has it).
BENCHMARK(BM_ActivateSynchronous)->Arg(50)->Arg(120)->Arg(300);
BENCHMARK(BM_ActivateFeedForward)->Arg(50)->Arg(120)->Arg(300);

// The same with the SSE2 kernels, as on a CPU without AVX2 (same bits).
void BM_ActivateSynchronousSse2(benchmark::State& state) {
  activate(state, v1::NeatNetworkConfig::SYNCHRONOUS, Network::Simd::kSse2);
}
void BM_ActivateFeedForwardSse2(benchmark::State& state) {
  activate(state, v1::NeatNetworkConfig::FEED_FORWARD, Network::Simd::kSse2);
}
BENCHMARK(BM_ActivateSynchronousSse2)->Arg(300);
BENCHMARK(BM_ActivateFeedForwardSse2)->Arg(300);

// Decoding a genome into a network: once per evaluation on a worker.
void BM_Decode(benchmark::State& state) {
  v1::NeatConfig config;
  config.mutable_multineat();
  const Settings settings = resolve(config);
  Rng rng(9);
  Genome seed = seed_genome(kInputs, kOutputs, settings.shared.output_activation());
  InnovationHistory history(seed);
  const Genome g = grown_genome(history, settings, rng);
  for (auto _ : state) {
    Network net(g, {v1::NeatNetworkConfig::FEED_FORWARD, 1.0});
    benchmark::DoNotOptimize(net.outputs().data());
  }
}
BENCHMARK(BM_Decode)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
