// sinew_bench_recorder: what the master's recording costs (docs/performance.md,
// "Recording every individual").
//
//   sinew_bench_recorder [Google Benchmark flags]
//
// BM_IndividualsCsv: one generation of chapter 4's population (250) written
// to individuals.csv as a run with record_individuals writes it: 11 genes
// and the two media's distances per row, shortest round-trip numbers, one
// buffered write and a flush. Items are rows; the chapter 4 study's
// 2,000,000 rows take rows / (items per second) seconds.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "sinew/common/Random.hpp"
#include "sinew/master/run/RunRecorder.hpp"

namespace {

using namespace sinew;
namespace fs = std::filesystem;

void BM_IndividualsCsv(benchmark::State& state) {
  const fs::path dir = fs::temp_directory_path() / "sinew-bench-recorder";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<std::string> genes = {"fin_height",     "fin_width",    "body_width",
                                          "arm_width",      "fin_friction", "land_frequency",
                                          "land_high_deg",  "land_low_deg", "water_frequency",
                                          "water_high_deg", "water_low_deg"};
  const std::vector<std::string> metrics = {"land_distance", "water_distance"};
  constexpr std::size_t kPopulation = 250;
  Rng rng(20261217);
  std::vector<v1::Genome> genomes(kPopulation);
  std::vector<v1::Result> results(kPopulation);
  for (std::size_t i = 0; i < kPopulation; ++i) {
    for (std::size_t g = 0; g < genes.size(); ++g)
      genomes[i].add_genes(rng.uniform(-70.0, 70.0));
    results[i].set_outcome(v1::OUTCOME_OK);
    results[i].set_fitness(rng.uniform(0.0, 9.0));
    // distance, mean_torso_height and the like come first, as a worker sends them
    for (const char* name : {"distance", "mean_torso_height", "land_distance", "water_distance"}) {
      auto* m = results[i].add_metrics();
      m->set_name(name);
      m->set_value(rng.uniform(0.0, 0.5));
    }
  }
  std::vector<const v1::Genome*> pointers;
  for (const auto& g : genomes)
    pointers.push_back(&g);
  {
    master::RunRecorder recorder(dir, false, std::nullopt);
    recorder.open_individuals(genes, metrics);
    std::uint32_t generation = 0;
    for (auto _ : state)
      recorder.individuals(generation++, pointers, results);
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kPopulation));
    state.counters["bytes_per_row"] = benchmark::Counter(
        static_cast<double>(fs::file_size(dir / "individuals.csv")) /
        static_cast<double>(std::max<std::int64_t>(1, state.iterations() * kPopulation)));
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_IndividualsCsv);

}  // namespace

BENCHMARK_MAIN();
