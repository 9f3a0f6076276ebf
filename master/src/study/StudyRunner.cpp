#include "sinew/master/study/StudyRunner.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <memory>
#include <optional>

#include "sinew/common/Error.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/master/run/RunLoop.hpp"
#include "sinew/master/study/StudyFiles.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A run's own log: its directory's log.txt, as when it runs alone, and
// not the console (the study's progress line speaks for it there).
std::shared_ptr<spdlog::logger> run_logger(const fs::path& dir) {
  auto sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(RunFiles(dir).log().string());
  sink->set_pattern("%Y-%m-%dT%H:%M:%S.%e [%n] %l %v");
  auto logger = std::make_shared<spdlog::logger>("sinew", sink);
  logger->set_level(spdlog::level::debug);
  logger->flush_on(spdlog::level::info);
  return logger;
}

void log_generation(spdlog::logger& log, const GenerationReport& r) {
  log.info("gen {} ({}/{})  best {:.5g}  mean {:.5g}  {:.1f} evals/s  {} workers", r.generation,
           r.generation + 1, r.generations, r.best, r.mean, r.evaluations_per_second, r.workers);
}

// The study's runs as the scheduler keeps them: which are left to start,
// which are open on the pool and which batch each waits for.
class Scheduler {
 public:
  Scheduler(const std::vector<StudyRun>& runs, TaskPool& pool, const StudyRunOptions& options)
      : runs_(runs),
        pool_(pool),
        options_(options),
        start_(Clock::now()),
        busy_at_start_(pool.busy_seconds()) {}

  StudyOutcome run() {
    // Each run's state is read once (its checkpoint), before any starts.
    for (std::size_t i = 0; i < runs_.size(); ++i) {
      try {
        const RunState state = run_state(runs_[i]);
        if (state == RunState::kDone)
          ++outcome_.runs_done;
        else
          left_.push_back({i, state == RunState::kPartial});
      } catch (const Error& e) {
        fail(i, e.what());
      }
    }
    try {
      for (open_runs(); !open_.empty(); open_runs()) {
        const std::vector<TaskPool::BatchId> done = pool_.wait(std::chrono::milliseconds(200));
        undo_liars();
        for (TaskPool::BatchId batch : done)
          on_batch_done(batch);
        progress(false);
      }
    } catch (const Interrupted&) {
      for (auto& [batch, open] : open_)
        open.loop->interrupt();
      open_.clear();
      outcome_.interrupted = true;
    }
    progress(true);
    finish_outcome();
    return outcome_;
  }

 private:
  struct Open {
    std::size_t run = 0;
    std::unique_ptr<RunLoop> loop;
  };

  PoolSample sample() const { return {pool_.busy_seconds(), pool_.workers()}; }

  std::size_t cap() const {
    if (options_.concurrent_runs > 0)
      return static_cast<std::size_t>(options_.concurrent_runs);
    return concurrent_runs_for(pool_.workers(), tasks_of(runs_.front()), runs_.size());
  }

  // Stage "open": starts runs (in plan order) while fewer than cap() are open.
  void open_runs() {
    while (!left_.empty() && open_.size() < cap()) {
      const Left next = left_.front();
      left_.erase(left_.begin());
      try {
        open_run(next.run, next.resuming);
      } catch (const Error& e) {
        fail(next.run, e.what());
      }
    }
  }

  void open_run(std::size_t i, bool resuming) {
    const StudyRun& r = runs_[i];
    if (!resuming) {
      std::error_code ec;
      fs::remove_all(r.dir, ec);  // a run that never recorded a generation starts again
      prepare_run_directory(r.dir, r.config);
    }
    RunOptions options;
    options.out_dir = r.dir;
    options.resume = resuming;
    options.log = run_logger(r.dir);
    options.log->info("run {} (study run {} of {}): {} generations, seed {}{}", r.dir.string(),
                      i + 1, runs_.size(), r.config.generations(), r.config.seed(),
                      resuming ? ", resuming" : "");
    options.observers.push_back(
        observe_generations([log = options.log](const GenerationReport& g, const GenerationView&) {
          log_generation(*log, g);
        }));
    if (options_.observe_run) {
      if (auto observer = options_.observe_run(i))
        options.observers.push_back(std::move(observer));
    }
    const std::uint64_t hash = pool_.add_scenario(compile_scenario(r.config.scenario()));
    auto loop = std::make_unique<RunLoop>(r.config, options, static_cast<std::uint32_t>(i), hash);
    if (loop->finished()) {
      finish(i, *loop);
      return;
    }
    submit(Open{i, std::move(loop)});
  }

  void submit(Open open) {
    open.loop->submitted(sample());
    const TaskPool::BatchId batch = pool_.submit(open.loop->batch(), open.loop->generation());
    open_.emplace(batch, std::move(open));
  }

  // Stage "undo": workers proven to have lied are undone in every open run
  // (RunLoop::undo); a run already finished keeps its results.
  void undo_liars() {
    for (const std::uint64_t liar : pool_.take_liars()) {
      for (auto& [batch, open] : open_)
        open.loop->undo(liar);
    }
  }

  // Stage "deliver": a run's batch is in; it records and breeds at once,
  // and its next batch goes to the pool while the others are still out.
  void on_batch_done(TaskPool::BatchId batch) {
    auto it = open_.find(batch);
    if (it == open_.end())
      return;
    Open open = std::move(it->second);
    open_.erase(it);
    try {
      const std::vector<std::uint64_t> sources = pool_.sources(batch);
      std::vector<v1::Result> results = pool_.take(batch);
      outcome_.evaluations += results.size();
      open.loop->deliver(std::move(results), sample(), sources);
    } catch (const Error& e) {
      fail(open.run, e.what());
      return;
    }
    if (open.loop->finished())
      finish(open.run, *open.loop);
    else
      submit(std::move(open));
  }

  void finish(std::size_t i, const RunLoop& loop) {
    ++outcome_.runs_done;
    if (options_.on_run_done)
      options_.on_run_done(i, loop.summary());
    progress(true);
  }

  void fail(std::size_t i, const std::string& why) {
    ++outcome_.runs_failed;
    if (options_.on_run_failed)
      options_.on_run_failed(i, why);
  }

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  void progress(bool now) {
    const auto t = Clock::now();
    if (!options_.on_progress || (!now && t - last_progress_ < options_.progress_interval))
      return;
    last_progress_ = t;
    StudyProgress p;
    p.runs = runs_.size();
    p.done = outcome_.runs_done;
    p.running = open_.size();
    p.workers = pool_.workers();
    const double wall = elapsed();
    const double busy = pool_.busy_seconds() - busy_at_start_;
    std::uint64_t left = 0;
    for (const auto& [batch, open] : open_)
      left += open.loop->evaluations_left();
    for (const Left& l : left_)
      left +=
          static_cast<std::uint64_t>(runs_[l.run].config.generations()) * tasks_of(runs_[l.run]);
    p.evaluations_per_second = wall > 0 ? static_cast<double>(outcome_.evaluations) / wall : 0.0;
    p.utilisation = p.workers > 0 && wall > 0 ? busy / (p.workers * wall) : 0.0;
    p.remaining_seconds =
        p.evaluations_per_second > 0 ? static_cast<double>(left) / p.evaluations_per_second : 0.0;
    options_.on_progress(p);
  }

  static std::uint64_t tasks_of(const StudyRun& r) {
    const auto& c = r.config;
    return static_cast<std::uint64_t>(c.has_neat() ? c.neat().population() : c.ga().population()) *
           static_cast<std::uint64_t>(c.trials());
  }

  void finish_outcome() {
    outcome_.wall_seconds = elapsed();
    outcome_.busy_seconds = pool_.busy_seconds() - busy_at_start_;
    const int workers = std::max(pool_.workers(), 1);
    outcome_.utilisation =
        outcome_.wall_seconds > 0 ? outcome_.busy_seconds / (workers * outcome_.wall_seconds) : 0;
  }

  const std::vector<StudyRun>& runs_;
  TaskPool& pool_;
  const StudyRunOptions& options_;
  Clock::time_point start_;
  double busy_at_start_ = 0;
  Clock::time_point last_progress_{};
  // Runs not started yet, in plan order, and whether each resumes.
  struct Left {
    std::size_t run = 0;
    bool resuming = false;
  };
  std::vector<Left> left_;
  std::map<TaskPool::BatchId, Open> open_;
  StudyOutcome outcome_;
};

}  // namespace

std::size_t concurrent_runs_for(int workers, std::size_t tasks_per_generation,
                                std::size_t runs_left) {
  const std::size_t slots = static_cast<std::size_t>(std::max(workers, 1));
  const std::size_t per_run = std::max<std::size_t>(tasks_per_generation, 1);
  const std::size_t enough = (2 * slots + per_run - 1) / per_run;
  return std::max<std::size_t>(1, std::min(std::max<std::size_t>(enough, 2), runs_left));
}

void append_study_session(const fs::path& out_dir, const StudyOutcome& o) {
  const fs::path file = StudyFiles(out_dir).pool();
  const bool fresh = !fs::exists(file);
  std::ofstream out(file, std::ios::binary | std::ios::app);
  if (fresh)
    out << "wall_seconds,busy_seconds,utilisation,evaluations,runs_done,runs_failed,interrupted\n";
  out << fmt::format("{},{},{},{},{},{},{}\n", o.wall_seconds, o.busy_seconds, o.utilisation,
                     o.evaluations, o.runs_done, o.runs_failed, o.interrupted ? 1 : 0);
  if (!out)
    throw Error(file.string() + ": cannot write");
}

StudyOutcome run_study(const std::vector<StudyRun>& runs, TaskPool& pool,
                       const StudyRunOptions& options) {
  if (runs.empty())
    return {};
  return Scheduler(runs, pool, options).run();
}

}  // namespace sinew::master
