#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "sinew/common/Random.hpp"
#include "sinew/master/evolution/Evolver.hpp"
#include "sinew/master/run/Provenance.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/master/run/RunOptions.hpp"
#include "sinew/master/run/RunRecorder.hpp"
#include "sinew/v1/checkpoint.pb.h"
#include "sinew/v1/config.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew::master {

// The evaluating pool's counters at a moment, for timings.csv: busy
// slot-seconds so far (BatchEvaluator::busy_seconds) and workers serving.
struct PoolSample {
  double busy_seconds = 0;
  int workers = 0;
};

// One run of an experiment, as the stages of a generation, like MuJoCo's
// mj_step names the stages of a physics step:
//
//   start       resume from the checkpoint, or initialise generation 0
//   breed       the next generation from the last one's fitness
//   make_tasks  every individual's trials as tasks  -> batch()
//   (evaluate)  done outside, by whoever runs the batch  -> deliver()
//   combine     trials into one result per individual; failures noted
//   solve test  champion-tested tasks: a second batch of one  -> deliver()
//   record      CSV rows, champions, the checkpoint, timings, progress
//   go back     a worker proven to have lied gave results to a generation
//               recorded: the run returns to that generation  <- undo()
//
// The loop never evaluates anything itself: it hands out a batch and waits
// to be given its results, so one front end runs it alone
// (run_experiment: evaluate, deliver, repeat) and another runs many at once
// on one pool (run_study). Results are applied in task order, so its
// outputs depend only on the config and its seed. Every decision draws from
// the run's Rng; nothing depends on time.
class RunLoop {
 public:
  // Opens (or resumes, with options.resume) the run in options.out_dir,
  // prepared by prepare_run_directory, and makes generation `first`'s
  // batch. `run` is the run's index in a study, carried in its tasks'
  // TaskId.run; `scenario_hash` (if not 0) is stamped on its tasks. Throws
  // sinew::Error naming the file if the checkpoint is damaged or of another
  // config.
  RunLoop(const v1::ExperimentConfig& config, const RunOptions& options, std::uint32_t run = 0,
          std::uint64_t scenario_hash = 0);

  bool finished() const { return finished_; }
  // The batch the run waits for: a generation's tasks (individual i's trial
  // k is task i x trials + k) or its champion's solve test, but for those
  // whose results it kept from before it went back (undo()). Never empty
  // until the run is finished.
  const std::vector<v1::Task>& batch() const;
  // The generation the batch belongs to (a study serves the oldest first).
  std::uint32_t generation() const { return generation_; }

  // The results of batch(), results[i] for batch()[i], and the workers
  // that gave them, sources[i] for results[i] (as the pool names them; empty
  // if it does not). Runs the stages up to the next batch: combine, the
  // solve test's batch if one is due, else record, breed and make_tasks;
  // or, after undo(), go back. Throws sinew::Error if every evaluation of a
  // generation failed (nothing to select from).
  void deliver(std::vector<v1::Result> results, const PoolSample& pool = {},
               std::span<const std::uint64_t> sources = {});
  // The worker `source` (as deliver()'s sources name it) was proven to have
  // lied (dispatch.verify_fraction): the run forgets its results and, at the
  // next deliver(), goes back to the first generation it gave a result to
  // (its files cut there) and goes on without it, reusing the results it
  // keeps of the others. Its outputs then equal an honest run's. Nothing if
  // the run is finished, keeps no provenance (verify_fraction 0, or no run
  // directory) or never had a result of that worker.
  void undo(std::uint64_t source);
  // The front end sent batch() to be evaluated (timings.csv measures a
  // batch from here to its deliver()).
  void submitted(const PoolSample& pool = {});

  // The run stops here (a stop was requested): the last generation
  // recorded is checkpointed, and the run can be resumed later.
  void interrupt();

  const RunSummary& summary() const { return summary_; }
  // Evaluations this run still has to do (its generations left x tasks per
  // generation), for a study's time estimate.
  std::uint64_t evaluations_left() const;

 private:
  void open_individuals();
  using Clock = std::chrono::steady_clock;

  void start();
  void breed();
  void make_tasks();
  // Individual results from the generation's trial results; failures noted.
  void combine(const std::vector<v1::Result>& trial_results);
  void make_solve_test();
  void record(const std::optional<v1::Result>& solve_test);
  void keep_state(std::uint32_t gen);
  // The stages after a batch's results, full (every task of batch_source()).
  void apply(std::vector<v1::Result> results, const PoolSample& pool);
  // The tasks the batch in hand is made of: the generation's, or its solve test.
  const std::vector<v1::Task>& batch_source() const {
    return in_solve_test_ ? solve_test_ : tasks_;
  }
  // Fills results_in_hand_ with the results kept for the batch in hand, and
  // pending_ with the tasks left to evaluate.
  void take_kept_results();
  // Stage "go back" (undo()): the run returns to the nearest state kept at
  // or before `generation`, its files cut there.
  void go_back(std::uint32_t generation);
  void restore(const Provenance::State& state);
  v1::ChampionRecord champion_record(std::uint32_t individual, const v1::Result& result) const;

  v1::ExperimentConfig config_;
  RunOptions options_;
  std::uint32_t run_ = 0;
  std::uint64_t scenario_hash_ = 0;
  v1::ScenarioConfig scenario_;
  std::unique_ptr<Evolver> evolver_;
  std::uint64_t config_hash_ = 0;
  std::uint32_t total_ = 0;
  std::uint32_t trials_ = 1;
  bool champion_tested_ = false;

  Rng rng_;
  std::optional<RunRecorder> recorder_;
  std::uint32_t first_ = 0;        // the first generation of this session
  std::uint32_t generation_ = 0;   // the generation in hand
  std::uint64_t evaluations_ = 0;  // so far, trials counted
  std::vector<double> fitness_;    // the generation's, individual order
  v1::ChampionRecord best_;
  v1::RunCheckpoint recorded_;  // the state after the last generation recorded
  RunSummary summary_;
  bool finished_ = false;

  std::vector<v1::Task> tasks_;       // the generation's
  std::vector<v1::Task> solve_test_;  // its champion's solve test, when due
  bool in_solve_test_ = false;

  // Provenance (dispatch.verify_fraction > 0 and a run directory): where
  // results came from, to undo a liar. Off, the batch is batch_source().
  bool provenance_on_ = false;
  Provenance provenance_;
  std::optional<std::uint32_t> go_back_to_;  // set by undo(), acted on by deliver()
  // Of the batch in hand: results kept from before going back, by task;
  // their sources; and the tasks left to evaluate (batch() when any was kept).
  std::vector<std::optional<v1::Result>> results_in_hand_;
  std::vector<std::uint64_t> sources_in_hand_;
  std::vector<std::size_t> pending_index_;
  std::vector<v1::Task> pending_;
  bool partial_ = false;             // some results of the batch in hand were kept
  std::vector<v1::Result> results_;  // combined, individual order
  std::size_t trial_results_ = 0;    // evaluations of the generation

  // Timings (not deterministic; timings.csv only).
  Clock::time_point session_start_;
  Clock::time_point batch_start_;
  double master_seconds_ = 0;
  double breed_seconds_ = 0;  // of the generation in hand
  PoolSample pool_at_submit_;
  double wall_seconds_ = 0;        // of the generation's batch
  double batch_busy_seconds_ = 0;  // the pool's, during that batch
  int batch_workers_ = 0;
};

}  // namespace sinew::master
