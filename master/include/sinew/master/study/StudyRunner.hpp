#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "sinew/master/pool/TaskPool.hpp"
#include "sinew/master/run/RunOptions.hpp"
#include "sinew/master/study/Study.hpp"

namespace sinew::master {

// How the study as a whole is doing, for its progress line.
struct StudyProgress {
  std::size_t runs = 0;               // in the study
  std::size_t done = 0;               // finished (this session or before)
  std::size_t running = 0;            // open on the pool now
  double evaluations_per_second = 0;  // this session's
  int workers = 0;
  double utilisation = 0;        // busy worker time over workers x wall, this session
  double remaining_seconds = 0;  // estimate, from this session's pace
};

struct StudyRunOptions {
  // Runs open on the pool at once; 0 chooses (concurrent_runs_for()).
  int concurrent_runs = 0;
  // Called at most every progress_interval (and when a run finishes).
  std::function<void(const StudyProgress&)> on_progress;
  std::chrono::milliseconds progress_interval{2000};
  // Called when a run finishes (or fails), with its index in `runs`.
  std::function<void(std::size_t run, const RunSummary&)> on_run_done;
  // An observer for each run (its index in `runs`), told of its generations
  // after the run's own log; may be empty, or return none.
  std::function<std::shared_ptr<RunObserver>(std::size_t run)> observe_run;
  // Called when a run fails (its error; the study goes on with the others).
  std::function<void(std::size_t run, const std::string& error)> on_run_failed;
};

struct StudyOutcome {
  std::size_t runs_done = 0;    // finished, this session or before
  std::size_t runs_failed = 0;  // stopped by an error (every evaluation failed, ...)
  bool interrupted = false;
  double wall_seconds = 0;
  double busy_seconds = 0;  // the pool's, this session
  double utilisation = 0;   // busy_seconds over mean workers x wall
  std::uint64_t evaluations = 0;
};

// The runs a study keeps open on a pool of `workers` evaluation slots when
// not told: enough that their generations' tasks fill the pool twice over
// (so one run's last evaluations and its breeding never leave a worker
// idle), at least 2, at most the runs left. `tasks_per_generation` is a
// run's (population x trials).
std::size_t concurrent_runs_for(int workers, std::size_t tasks_per_generation,
                                std::size_t runs_left);

// Runs every run of a study not finished yet on one pool: new runs start
// in their directories, partial ones resume from their checkpoints, up to
// options.concurrent_runs at once, each run's batches submitted at the
// priority of their generation (the run furthest behind is served first).
// A run's next generation starts as soon as its own results are in; a
// finished run's files are complete the moment it finishes. Every run's
// outputs are byte-identical to the same run alone (sinew run --seed N).
// A run that fails (e.g. every evaluation failed) is reported and the
// others go on. On a stop request every open run is checkpointed.
StudyOutcome run_study(const std::vector<StudyRun>& runs, TaskPool& pool,
                       const StudyRunOptions& options);

// Appends a row for this session of the study to out_dir/pool.csv (not
// deterministic): wall time, busy worker time, utilisation, evaluations,
// runs done and failed, whether it was interrupted.
void append_study_session(const std::filesystem::path& out_dir, const StudyOutcome& outcome);

}  // namespace sinew::master
