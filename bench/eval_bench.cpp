// sinew_bench_eval: evaluations per second of the chapter 6 quadruped, full
// DMM evaluation against physics alone (docs/performance.md).
//
//   sinew_bench_eval [--set KEY=VALUE ...] [Google Benchmark flags]
//
// --set changes the scenario as in a config file, for example
// --set scenario.physics.stepper=exact.

#include <benchmark/benchmark.h>

#include <cstring>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "sinew/worker/Simulation.hpp"

namespace {

constexpr int kGenomes = 64;  // cycled through, so one lucky genome does not decide

std::vector<std::string>& overrides() {
  static std::vector<std::string> o;
  return o;
}

struct Fixture {
  sinew::v1::ScenarioConfig scenario = sinew::bench::chapter6_scenario(overrides());
  std::shared_ptr<const sinew::worker::CompiledScenario> compiled =
      (sinew::worker::init_physics(), sinew::worker::compile(scenario));
  std::vector<sinew::v1::Genome> genomes = [this] {
    std::vector<sinew::v1::Genome> g;
    for (int i = 0; i < kGenomes; ++i)
      g.push_back(sinew::bench::random_genome(scenario, 1000 + i));
    return g;
  }();
  // Every alpha 0: the controller runs but commands 0, so the robot stands
  // exactly as in physics_only. Separates the controller's own cost from
  // the cost of simulating a moving robot.
  std::vector<sinew::v1::Genome> slack = [this] {
    std::vector<sinew::v1::Genome> g = genomes;
    for (auto& genome : g) {
      for (int k = 2; k < genome.genes_size(); k += 4)
        genome.set_genes(k, 0.0);
    }
    return g;
  }();
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void run(benchmark::State& state, bool physics_only, bool slack = false) {
  const Fixture& f = fixture();
  const auto& genomes = slack ? f.slack : f.genomes;
  sinew::worker::EvaluationOptions options;
  options.physics_only = physics_only;
  std::size_t i = 0;
  double fitness = 0.0;
  for (auto _ : state) {
    const auto r = sinew::worker::evaluate(*f.compiled, genomes[i % kGenomes], i, options);
    fitness += r.fitness();
    ++i;
  }
  benchmark::DoNotOptimize(fitness);
  state.counters["evals_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sinew::worker::describe(*f.compiled).steps,
      benchmark::Counter::kIsRate);
}

void BM_FullEvaluation(benchmark::State& state) {
  run(state, false);
}
void BM_PhysicsOnly(benchmark::State& state) {
  run(state, true);
}
void BM_ControllerAtRest(benchmark::State& state) {
  run(state, false, true);
}

}  // namespace

BENCHMARK(BM_FullEvaluation)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ControllerAtRest)->Unit(benchmark::kMillisecond)->MinTime(2.0);

int main(int argc, char** argv) {
  // Take our --set options out before Google Benchmark sees the rest.
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
      overrides().push_back(argv[++i]);
    } else {
      rest.push_back(argv[i]);
    }
  }
  int count = static_cast<int>(rest.size());
  benchmark::Initialize(&count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(count, rest.data()))
    return 1;
  std::string joined;
  for (const auto& o : overrides())
    joined += (joined.empty() ? "" : " ") + o;
  if (!joined.empty())
    benchmark::AddCustomContext("set", joined);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
