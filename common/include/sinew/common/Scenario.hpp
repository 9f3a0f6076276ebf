#pragma once

#include <google/protobuf/message_lite.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sinew/v1/config.pb.h"

namespace sinew {

using v1::ScenarioConfig;

// Checks what the schema's ranges cannot: a robot description's names and
// references. Throws ConfigError naming the key path under `where`.
void check_scenario(const ScenarioConfig& scenario, const std::string& where);

// When chapter 3's station-keeping fitness samples (scenario.objective
// station_keeping), in physics steps: after step first + i x every for
// i = 0 .. samples - 1. Throws ConfigError naming the key if the transient
// leaves no sample before the end of the evaluation.
struct StationSchedule {
  int first = 0;    // step of the first sample: transient + sample_period
  int every = 1;    // steps between samples
  int samples = 0;  // at least 1
};
StationSchedule station_schedule(const ScenarioConfig& scenario);

// The key of a benchmark task that only the xor task reads ("activations",
// "solve_fitness") if it is set on another task, else nullptr. The master's
// config check and the worker's scenario compile both refuse it.
const char* xor_only_key_set(const v1::BenchmarkTaskConfig& task);

// True for benchmark tasks whose solve test is too costly for every genome
// (the double pole without velocities): each generation the run has one
// champion solve-tested (Task.solve_test; chosen by NEAT 1.2.1's rule,
// neat::champion_to_test), and the others only scored.
bool champion_tested(v1::BenchmarkTaskConfig::Kind kind);

// The scenario a worker receives: the same config with the robot compiled to
// an explicit description (generators run here, on the master), so workers
// need nothing but the task to evaluate it. The hopper stays as it is: its
// shape depends on the genome, so the worker runs its generator per genome.
ScenarioConfig compile_scenario(const ScenarioConfig& scenario);

// FNV-1a, 64 bits: a stable hash of bytes (the same on every machine).
std::uint64_t fnv1a(std::string_view bytes);
// FNV-1a of a message's deterministic serialisation: equal messages hash
// equal in every process (map fields in key order).
std::uint64_t message_hash(const google::protobuf::MessageLite& message);

// A stable 64-bit hash of a scenario's deterministic serialisation; the
// master sends a scenario once per worker and then only its hash.
std::uint64_t scenario_hash(const ScenarioConfig& scenario);

// One real-valued gene: its bounds and how evolution treats it.
struct GeneSpec {
  double lo = 0.0;
  double hi = 1.0;
  bool circular = false;     // wraps around [lo, hi) instead of clamping
  bool has_initial = false;  // starts at `initial` instead of uniform in bounds
  double initial = 0.0;
};

// A linear constraint between genes: the sum of coefficient x gene over
// `terms` is at most `bound` (below it, if `strict`). `what` says it in words
// for errors ("fin width <= arm width").
struct GeneConstraint {
  std::vector<std::pair<int, double>> terms;  // gene index, coefficient
  double bound = 0.0;
  bool strict = false;
  std::string what;
};

// The genome a scenario's controller needs: the genes in order, grouped in
// blocks (one muscle group each) that crossover exchanges whole, and the
// constraints between genes a genome must satisfy (the chapter 4
// amphibian's; the GA resamples a genome that breaks one, docs/ga.md).
struct GeneLayout {
  std::vector<GeneSpec> genes;
  int block_size = 1;
  std::vector<GeneConstraint> constraints;
  std::vector<std::string> names;  // one per gene, or none (individuals.csv: gene_<index>)
};

// The first constraint of `layout` that `genes` breaks (a NaN sum breaks
// it), or nullptr. `genes` must have the layout's size.
const GeneConstraint* broken_constraint(const GeneLayout& layout, std::span<const double> genes);

// The real-valued genome of a compiled scenario: the DMM controller's, the
// hopper's (table 5.1), the amphibian's (table 4.1), or the DMM half of a hybrid (sc, ic) network
// controller's. Empty for an
// ANN-only controller and a benchmark task.
GeneLayout gene_layout(const ScenarioConfig& compiled_scenario);

// Sizes of the network a compiled scenario's network controller or
// benchmark task needs (docs/controllers.md). The bias is the network's own
// neuron and not counted in `inputs`.
struct NetworkShape {
  // Sinusoid, touch sensors, joint angles, previous outputs, position,
  // station offset (those enabled), in this order.
  int inputs = 0;
  int outputs = 0;  // ann: motor axes; sc: muscle groups; ic: groups x nodes per group
  int sinusoid_inputs = 0;
  int touch_inputs = 0;
  int angle_inputs = 0;
  int previous_output_inputs = 0;  // one per output
  int position_inputs = 0;         // 3: x, y, z
  int station_inputs = 0;          // 3: x, y, z
};
// Throws ConfigError if the scenario has neither a network controller nor
// a task, or the controller has nothing to drive.
NetworkShape network_shape(const ScenarioConfig& compiled_scenario);

}  // namespace sinew
