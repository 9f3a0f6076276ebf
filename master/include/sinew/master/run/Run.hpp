#pragma once

#include "sinew/master/pool/BatchEvaluator.hpp"
#include "sinew/master/run/RunOptions.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew::master {

// Runs an experiment (GA or NEAT) to the end (or until the evaluator is interrupted),
// writing into a prepared run directory:
//   generations.csv  one row per generation, deterministic columns only
//   species.csv      NEAT runs: each generation's species by id and size
//   timings.csv      wall time, evaluations per second, workers: not deterministic
//   champions/gen_NNNNN.json  each generation's best (a v1::ChampionRecord)
//   champions/best.json       the best of the run so far
//   checkpoint.pb    state after the last checkpointed generation (a
//                    v1::RunCheckpoint), every config.checkpoint_every
//                    generations, at the end and when interrupted
// With options.resume it continues from checkpoint.pb (or, if the run has
// none yet, starts again from generation 0): rows and champions
// past the checkpoint are rewritten, so the finished run is byte-identical
// to one that never stopped.
// The loop reads: select and reproduce, evaluate, record. Results are applied
// in individual order, so outputs depend only on the config and its seed.
RunSummary run_experiment(const v1::ExperimentConfig& config, BatchEvaluator& evaluator,
                          const RunOptions& options);

}  // namespace sinew::master
