// sinew_bench_eval: evaluations per second of the chapter 6 quadruped, full
// DMM evaluation against physics alone, of the chapter 7 hexapod and the
// 12-joint chapter 8 worm under the SC hybrid with every sensor and
// evolved-size networks (about 1,000 links, 100 hidden neurons), full
// evaluation against physics alone, of the chapter 3 fish (120 s in water)
// against the same fish without water, of the chapter 5 hopper and of the
// chapter 4 amphibian on land and in water (docs/performance.md).
//
//   sinew_bench_eval [--set KEY=VALUE ...] [Google Benchmark flags]
//
// --set changes the scenario as in a config file, for example
// --set scenario.physics.stepper=exact.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "sim/Model.hpp"
#include "sim/Water.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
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

// The network controllers: chapter 7's hexapod (10 s, friction 3,
// configs/chapter7/hexapod_sc.yaml) and chapter 8's worm at 12 joints
// (configs/chapter8/worm_sc.yaml), SC hybrids.
constexpr int kNetworkGenomes = 8;
constexpr int kHidden = 100;
constexpr int kLinks = 1000;

const char* const kHexapodSc = R"(
scenario:
  duration: 10
  physics: {friction: 3.0}
  robot: {hexapod: {hip_limit_deg: 90, knee_limit_deg: 90}}
  controller:
    network:
      mapping: sc
      sensors: {sinusoid: true, touch: true, joint_angles: true}
)";
const char* const kWorm12Sc = R"(
scenario:
  duration: 10
  robot: {worm: {joints: 12, limit_deg: 90}}
  controller:
    network:
      mapping: sc
      sensors: {sinusoid: false, touch: true, joint_angles: true}
)";

// The chapter 3 fish, trial 1 (configs/chapter3/trial1_front.yaml): 120 s
// in a 2 cm/s flow, a network every 5 ms. kFishDry: the same fish and
// controller with no water and no gravity, so the bodies move as freely.
const char* const kFish = R"(
scenario:
  duration: 120
  control_period: 0.005
  medium: water
  water: {flow: {kind: constant, speed: 0.02}}
  objective: station_keeping
  robot: {fish: {}}
  controller:
    network:
      sensors: {sinusoid: false, touch: false, joint_angles: false, previous_outputs: true,
                position: true, station_offset: true}
)";
const std::vector<std::string> kDry{"scenario.medium=land", "scenario.physics.gravity=0"};
constexpr int kFishHidden = 10;  // chapter 3's networks are small
constexpr int kFishLinks = 60;

struct NetworkFixture {
  explicit NetworkFixture(const char* yaml, std::vector<std::string> extra = {},
                          int hidden = kHidden, int links = kLinks)
      : scenario(sinew::bench::scenario_from_yaml(yaml, with(overrides(), extra))),
        compiled((sinew::worker::init_physics(), sinew::worker::compile(scenario))) {
    for (int i = 0; i < kNetworkGenomes; ++i) {
      genomes.push_back(sinew::bench::random_network_genome(scenario, hidden, links, 3.0,
                                                            static_cast<std::uint64_t>(2000 + i)));
    }
    // Every alpha 0: the network and the sensors run, but every group
    // commands 0, so the robot rests as in physics_only (ControllerAtRest).
    slack = genomes;
    for (auto& genome : slack) {
      for (int k = 2; k < genome.genes_size(); k += 4)
        genome.set_genes(k, 0.0);
      // ANN-only: every weight 0 gives every output 0.5, a command of 0.
      if (genome.genes_size() == 0) {
        for (auto& link : *genome.mutable_neat()->mutable_links())
          link.set_weight(0.0);
      }
    }
  }
  static std::vector<std::string> with(std::vector<std::string> a,
                                       const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  }
  sinew::v1::ScenarioConfig scenario;
  std::shared_ptr<const sinew::worker::CompiledScenario> compiled;
  std::vector<sinew::v1::Genome> genomes;
  std::vector<sinew::v1::Genome> slack;
};

const NetworkFixture& hexapod() {
  static const NetworkFixture f(kHexapodSc);
  return f;
}
const NetworkFixture& worm12() {
  static const NetworkFixture f(kWorm12Sc);
  return f;
}

const NetworkFixture& fish() {
  static const NetworkFixture f(kFish, {}, kFishHidden, kFishLinks);
  return f;
}
const NetworkFixture& dry_fish() {
  static const NetworkFixture f(kFish, kDry, kFishHidden, kFishLinks);
  return f;
}

// Evaluates genomes in turn; fails the benchmark if one does not end OK.
void run_genomes(benchmark::State& state, const sinew::worker::CompiledScenario& compiled,
                 const std::vector<sinew::v1::Genome>& genomes, bool physics_only) {
  sinew::worker::EvaluationOptions options;
  options.physics_only = physics_only;
  std::size_t i = 0;
  double fitness = 0.0;
  int unstable = 0;
  for (auto _ : state) {
    const auto r = sinew::worker::evaluate(compiled, genomes[i % genomes.size()], i, options);
    fitness += r.fitness();
    unstable += r.outcome() != sinew::v1::OUTCOME_OK;
    ++i;
  }
  benchmark::DoNotOptimize(fitness);
  if (unstable > 0)
    state.SkipWithError("an evaluation did not end OK");
  const auto info = sinew::worker::describe(compiled);
  state.counters["evals_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * info.steps, benchmark::Counter::kIsRate);
}

void run_network(benchmark::State& state, const NetworkFixture& f, bool physics_only,
                 bool slack = false) {
  run_genomes(state, *f.compiled, slack ? f.slack : f.genomes, physics_only);
  state.counters["links"] = static_cast<double>(f.genomes[0].neat().links_size());
}

// The scenario of a shipped config, e.g. "chapter5/hopper_no_tail.yaml".
sinew::v1::ScenarioConfig shipped(const std::string& config) {
  return sinew::bench::scenario_from_file(std::string(SINEW_CONFIGS_DIR) + "/" + config,
                                          overrides());
}

// The chapter 5 hopper as configs/chapter5 runs it (10 s, exact stepper,
// stop fudge 0.1), treatment 3 (actuated tail) and 5 (evolved tail): random
// genomes, physics alone (the nominal shape, every servo at 0), and the
// controller at rest (frequencies and phases 0, every power 1: the sinusoids
// hold the standing pose, and the shape is still rebuilt from each genome).
struct HopperFixture {
  explicit HopperFixture(const char* treatment)
      : scenario(shipped(std::string("chapter5/hopper_") + treatment + ".yaml")),
        compiled((sinew::worker::init_physics(), sinew::worker::compile(scenario))) {
    for (int i = 0; i < kGenomes; ++i)
      genomes.push_back(
          sinew::bench::random_genome(scenario, static_cast<std::uint64_t>(3000 + i)));
    at_rest = genomes;
    for (auto& g : at_rest) {
      for (int k = 0; k < 8; ++k)
        g.set_genes(k, 0.0);  // frequency, phases, centre of mass
      for (int k = 8; k < 12; ++k)
        g.set_genes(k, 1.0);  // power
      for (int k = 12; k < std::min(14, g.genes_size()); ++k)
        g.set_genes(k, 0.0);  // tail frequency and phase
    }
  }
  sinew::v1::ScenarioConfig scenario;
  std::shared_ptr<const sinew::worker::CompiledScenario> compiled;
  std::vector<sinew::v1::Genome> genomes;
  std::vector<sinew::v1::Genome> at_rest;
};

const HopperFixture& hopper(const char* treatment) {
  static const HopperFixture actuated("actuated_tail");
  static const HopperFixture evolved("evolved_tail");
  return std::strcmp(treatment, "evolved_tail") == 0 ? evolved : actuated;
}

void BM_HopperFull(benchmark::State& state) {
  run_genomes(state, *hopper("actuated_tail").compiled, hopper("actuated_tail").genomes, false);
}
void BM_HopperPhysicsOnly(benchmark::State& state) {
  run_genomes(state, *hopper("actuated_tail").compiled, hopper("actuated_tail").genomes, true);
}
void BM_HopperAtRest(benchmark::State& state) {
  run_genomes(state, *hopper("actuated_tail").compiled, hopper("actuated_tail").at_rest, false);
}
void BM_HopperEvolvedTailFull(benchmark::State& state) {
  run_genomes(state, *hopper("evolved_tail").compiled, hopper("evolved_tail").genomes, false);
}

// The chapter 4 amphibian as configs/chapter4 runs it (10 s, exact
// stepper), on land and in water: random genomes that meet table 4.1's
// constraints (drawn until one does, as the GA's first generation is), and
// physics alone (the arms held at 0, the fins still passive).
struct AmphibianFixture {
  explicit AmphibianFixture(const char* medium)
      : scenario(shipped(std::string("chapter4/") + medium + ".yaml")),
        compiled((sinew::worker::init_physics(), sinew::worker::compile(scenario))) {
    const sinew::GeneLayout layout = sinew::gene_layout(scenario);
    for (std::uint64_t seed = 4000; genomes.size() < kGenomes; ++seed) {
      sinew::v1::Genome g = sinew::bench::random_genome(scenario, seed);
      if (sinew::broken_constraint(
              layout, {g.genes().data(), static_cast<std::size_t>(g.genes_size())}) == nullptr)
        genomes.push_back(std::move(g));
    }
  }
  sinew::v1::ScenarioConfig scenario;
  std::shared_ptr<const sinew::worker::CompiledScenario> compiled;
  std::vector<sinew::v1::Genome> genomes;
};

const AmphibianFixture& amphibian(const char* medium) {
  static const AmphibianFixture land("land");
  static const AmphibianFixture water("water");
  return std::strcmp(medium, "water") == 0 ? water : land;
}

void BM_AmphibianLandFull(benchmark::State& state) {
  run_genomes(state, *amphibian("land").compiled, amphibian("land").genomes, false);
}
void BM_AmphibianLandPhysicsOnly(benchmark::State& state) {
  run_genomes(state, *amphibian("land").compiled, amphibian("land").genomes, true);
}
void BM_AmphibianWaterFull(benchmark::State& state) {
  run_genomes(state, *amphibian("water").compiled, amphibian("water").genomes, false);
}
void BM_AmphibianWaterPhysicsOnly(benchmark::State& state) {
  run_genomes(state, *amphibian("water").compiled, amphibian("water").genomes, true);
}

void BM_HexapodScFull(benchmark::State& state) {
  run_network(state, hexapod(), false);
}
void BM_HexapodScPhysicsOnly(benchmark::State& state) {
  run_network(state, hexapod(), true);
}
void BM_HexapodScAtRest(benchmark::State& state) {
  run_network(state, hexapod(), false, true);
}
void BM_Worm12ScFull(benchmark::State& state) {
  run_network(state, worm12(), false);
}
void BM_Worm12ScPhysicsOnly(benchmark::State& state) {
  run_network(state, worm12(), true);
}
void BM_Worm12ScAtRest(benchmark::State& state) {
  run_network(state, worm12(), false, true);
}

void BM_FishFull(benchmark::State& state) {
  run_network(state, fish(), false);
}
void BM_FishPhysicsOnly(benchmark::State& state) {
  run_network(state, fish(), true);
}
void BM_FishAtRest(benchmark::State& state) {
  run_network(state, fish(), false, true);
}
void BM_FishDryFull(benchmark::State& state) {
  run_network(state, dry_fish(), false);
}
void BM_FishDryPhysicsOnly(benchmark::State& state) {
  run_network(state, dry_fish(), true);
}

// The drag of one step on one body of the fish: the 24 patches (2 x 2 per
// face) and the 6 x 6 solve, for random velocities (half the patches move
// into the water). Per step the fish pays this for each of its 4 bodies.
void BM_DragOneBody(benchmark::State& state) {
  const auto& model = *fish().compiled;
  const auto& water = model.water;
  const auto& body = water.bodies[static_cast<std::size_t>(state.range(0))];
  std::vector<sinew::worker::Vec6> velocities(256);
  sinew::Rng rng(5);
  for (auto& u : velocities) {
    for (int c = 0; c < 6; ++c)
      u[c] = rng.uniform(-0.5, 0.5);
  }
  std::size_t i = 0;
  sinew::worker::Vec6 f = sinew::worker::Vec6::Zero();
  for (auto _ : state) {
    sinew::worker::drag_wrench(water, body, velocities[i++ % velocities.size()], 0.005, nullptr,
                               0.0, f);
    benchmark::DoNotOptimize(f);
  }
  state.SetLabel(model.bodies[static_cast<std::size_t>(state.range(0))].name);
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
BENCHMARK(BM_HopperFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_HopperPhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_HopperAtRest)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_HopperEvolvedTailFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_AmphibianLandFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_AmphibianLandPhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_AmphibianWaterFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_AmphibianWaterPhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ControllerAtRest)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_HexapodScFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_HexapodScPhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_HexapodScAtRest)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Worm12ScFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Worm12ScPhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Worm12ScAtRest)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FishFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FishPhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FishAtRest)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FishDryFull)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FishDryPhysicsOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DragOneBody)->Arg(0)->Arg(3)->MinTime(0.5);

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
