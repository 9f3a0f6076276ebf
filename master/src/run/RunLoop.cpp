#include "sinew/master/run/RunLoop.hpp"

#include <fmt/format.h>
#include <google/protobuf/util/json_util.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Results.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/Seeds.hpp"
#include "sinew/common/robots/Robot.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/master/stats/Stats.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

spdlog::logger& log_of(const RunOptions& options) {
  return options.log ? *options.log : *spdlog::default_logger();
}

}  // namespace

RunLoop::RunLoop(const v1::ExperimentConfig& config, const RunOptions& options, std::uint32_t run,
                 std::uint64_t scenario_hash)
    : config_(config),
      options_(options),
      run_(run),
      scenario_hash_(scenario_hash),
      scenario_(compile_scenario(config.scenario())),
      evolver_(make_evolver(config_, scenario_)),
      config_hash_(config_identity(config_)),
      total_(static_cast<std::uint32_t>(config.generations())),
      trials_(static_cast<std::uint32_t>(config.trials())),
      champion_tested_(config.scenario().has_task() &&
                       sinew::champion_tested(config.scenario().task().kind())),
      rng_(evolution_seed(config.seed())),
      provenance_on_(config.dispatch().verify_fraction() > 0 && !options.out_dir.empty()),
      session_start_(Clock::now()) {
  start();
  make_tasks();
}

const std::vector<v1::Task>& RunLoop::batch() const {
  return partial_ ? pending_ : batch_source();
}

// Stage "start": generation 0, or the state a checkpoint saved. A run
// directory without a checkpoint yet (stopped in its first generations)
// starts again from generation 0: that is what it would have done, as
// generation 0 depends only on the config and seed.
void RunLoop::start() {
  const fs::path& dir = options_.out_dir;
  const fs::path checkpoint_path = RunFiles(dir).checkpoint();
  const std::optional<v1::RunCheckpoint> checkpoint =
      options_.resume ? read_checkpoint(checkpoint_path) : std::nullopt;
  if (options_.resume && !checkpoint)
    log_of(options_).info("{}: no checkpoint yet; starting again from generation 0", dir.string());
  if (!checkpoint) {
    evolver_->initialize(rng_);
    recorder_.emplace(dir, config_.has_neat(), std::nullopt);
    open_individuals();
    return;
  }
  recorded_ = *checkpoint;
  require_belongs(recorded_, config_, dir);
  try {
    evolver_->restore(recorded_);
    rng_.set_state(recorded_.rng_state());
  } catch (const Error& e) {
    throw Error(checkpoint_path.string() + ": " + e.what());
  }
  fitness_.assign(recorded_.fitness().begin(), recorded_.fitness().end());
  if (fitness_.size() != evolver_->size())
    throw Error(checkpoint_path.string() + ": fitness and population sizes differ");
  first_ = recorded_.generation() + 1;
  generation_ = first_;
  evaluations_ = recorded_.evaluations();
  best_ = recorded_.best();
  summary_.best_fitness = best_.fitness();
  summary_.best_generation = best_.generation();
  summary_.generations_done = first_;
  recorder_.emplace(dir, config_.has_neat(), first_);
  open_individuals();
  recorder_->best(best_);
  log_of(options_).info("resuming {} after generation {}", dir.string(), recorded_.generation());
  finished_ = first_ >= total_;  // a finished run resumed: nothing left to do
}

// individuals.csv (record_individuals): the genes by the layout's names
// (gene_<i> where it has none) and the metrics its robot's row names.
void RunLoop::open_individuals() {
  if (!config_.record_individuals())
    return;
  std::vector<std::string> genes;
  const GeneLayout layout = gene_layout(scenario_);
  for (std::size_t i = 0; i < layout.genes.size(); ++i)
    genes.push_back(i < layout.names.size() ? layout.names[i] : "gene_" + std::to_string(i));
  recorder_->open_individuals(genes, individual_metrics(scenario_));
}

// Stage "breed": generation_'s population from the last one's fitness.
void RunLoop::breed() {
  const auto start = Clock::now();
  if (generation_ > 0)
    evolver_->breed(fitness_, rng_);
  breed_seconds_ = seconds_since(start);
}

// Stage "make_tasks": individual i's trial k is task i x trials + k, with
// the seed evaluation_seed gives it.
void RunLoop::make_tasks() {
  if (finished_) {
    tasks_.clear();  // batch() is empty from now on
    in_solve_test_ = false;
    return;
  }
  const auto start = Clock::now();
  breed();
  tasks_.resize(evolver_->size() * trials_);
  for (std::size_t i = 0; i < evolver_->size(); ++i) {
    const auto individual = static_cast<std::uint32_t>(i);
    for (std::uint32_t k = 0; k < trials_; ++k) {
      v1::Task& t = tasks_[i * trials_ + k];
      t.Clear();
      if (run_ != 0)
        t.mutable_id()->set_run(run_);
      t.mutable_id()->set_generation(generation_);
      t.mutable_id()->set_individual(individual);
      t.mutable_id()->set_trial(k);
      if (scenario_hash_ != 0)
        t.set_scenario_hash(scenario_hash_);
      if (k > 0) {
        *t.mutable_genome() = tasks_[i * trials_].genome();
      } else {
        t.mutable_genome()->set_id((static_cast<std::uint64_t>(generation_) << 32) | individual);
        evolver_->genome(i, *t.mutable_genome());
      }
      t.set_seed(evaluation_seed(config_.seed(), generation_, individual, k));
    }
  }
  in_solve_test_ = false;
  take_kept_results();
  master_seconds_ = seconds_since(start);
}

void RunLoop::take_kept_results() {
  partial_ = false;
  if (!provenance_on_)
    return;
  const std::vector<v1::Task>& all = batch_source();
  results_in_hand_.assign(all.size(), std::nullopt);
  sources_in_hand_.assign(all.size(), 0);
  pending_index_.clear();
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (const Provenance::Kept* kept = provenance_.find(all[i])) {
      results_in_hand_[i] = kept->result;
      *results_in_hand_[i]->mutable_id() = all[i].id();
      sources_in_hand_[i] = kept->source;
      partial_ = true;
    } else {
      pending_index_.push_back(i);
    }
  }
  pending_.clear();
  if (partial_) {
    for (const std::size_t i : pending_index_)
      pending_.push_back(all[i]);
  }
}

void RunLoop::submitted(const PoolSample& pool) {
  if (!in_solve_test_) {
    batch_start_ = Clock::now();
    pool_at_submit_ = pool;
  }
}

void RunLoop::deliver(std::vector<v1::Result> results, const PoolSample& pool,
                      std::span<const std::uint64_t> sources) {
  if (finished_)
    throw Error("a finished run was given results");
  if (results.size() != batch().size()) {
    throw Error("generation " + std::to_string(generation_) + " got " +
                std::to_string(results.size()) + " results for " + std::to_string(batch().size()) +
                " tasks");
  }
  const auto source_of = [&](std::size_t j) { return j < sources.size() ? sources[j] : 0; };
  if (partial_) {
    for (std::size_t j = 0; j < results.size(); ++j) {
      results_in_hand_[pending_index_[j]] = std::move(results[j]);
      sources_in_hand_[pending_index_[j]] = source_of(j);
    }
  } else if (provenance_on_) {
    for (std::size_t j = 0; j < results.size(); ++j)
      sources_in_hand_[j] = source_of(j);
  }
  if (partial_) {
    results.clear();
    for (auto& r : results_in_hand_)
      results.push_back(std::move(*r));
  }
  apply(std::move(results), pool);
  // Batches whose results were all kept from before going back need no pool.
  while (!finished_ && batch().empty()) {
    std::vector<v1::Result> kept;
    for (auto& r : results_in_hand_)
      kept.push_back(std::move(*r));
    apply(std::move(kept), pool);
  }
}

void RunLoop::undo(std::uint64_t source) {
  if (!provenance_on_ || finished_)
    return;
  if (const auto first = provenance_.forget_liar(source))
    go_back_to_ = std::min(go_back_to_.value_or(*first), *first);
}

void RunLoop::apply(std::vector<v1::Result> results, const PoolSample& pool) {
  if (provenance_on_) {
    // Before this generation is recorded, recorded_ is the state before it.
    provenance_.note_sources(generation_, sources_in_hand_,
                             recorded_.has_generation() ? &recorded_ : nullptr);
    const std::vector<v1::Task>& all = batch_source();
    for (std::size_t i = 0; i < all.size(); ++i)
      provenance_.keep(generation_, all[i], results[i], sources_in_hand_[i]);
  }
  if (go_back_to_) {
    const std::uint32_t to = *go_back_to_;
    go_back_to_.reset();
    go_back(to);
    return;
  }
  if (in_solve_test_) {
    v1::Result test = std::move(results[0]);
    *test.mutable_id() = solve_test_[0].id();
    record(test);
    return;
  }
  wall_seconds_ = seconds_since(batch_start_);
  batch_busy_seconds_ = pool.busy_seconds - pool_at_submit_.busy_seconds;
  batch_workers_ = std::max(pool.workers, pool_at_submit_.workers);
  combine(results);
  if (champion_tested_) {
    make_solve_test();
    return;
  }
  record(std::nullopt);
}

// Stage "go back": the nearest state kept at or before `generation`
// (before the liar's first result), restored as a resume restores a
// checkpoint; the run's files are cut there as a resumed run's are; then
// that generation's batch again, with the results kept of honest workers.
void RunLoop::go_back(std::uint32_t generation) {
  const std::uint32_t from = generation_;
  const auto [to, state] = provenance_.point_at_or_before(generation);
  restore(state);
  provenance_.went_back_to(to);
  const fs::path& dir = options_.out_dir;
  recorder_.reset();
  recorder_.emplace(dir, config_.has_neat(), to);
  open_individuals();
  std::error_code ec;
  for (std::uint32_t g = to; g <= from; ++g)
    fs::remove(RunFiles(dir).champion(g), ec);
  // champions/solver.json holds the last solver: one found at or after `to`
  // belongs to the history undone.
  if (std::ifstream solver(RunFiles(dir).solver()); solver) {
    std::stringstream text;
    text << solver.rdbuf();
    v1::ChampionRecord record;
    if (!google::protobuf::util::JsonStringToMessage(text.str(), &record).ok() ||
        record.generation() >= to)
      fs::remove(RunFiles(dir).solver(), ec);
  }
  if (state) {
    recorder_->best(best_);
    recorder_->checkpoint(*state);
  } else {
    fs::remove(RunFiles(dir).best(), ec);
    fs::remove(RunFiles(dir).checkpoint(), ec);  // a resume starts from generation 0, as it would
  }
  first_ = std::min(first_, to);
  ++summary_.went_back;
  summary_.generations_redone += from - to;
  log_of(options_).warn(
      "a worker proven to have lied gave results to generation {}: {} goes back from generation "
      "{} to generation {} and goes on without it ({} results of other workers kept for reuse)",
      generation, dir.string(), from, to, provenance_.results_kept());
  for (const auto& observer : options_.observers)
    observer->on_went_back(from, to);
  make_tasks();
}

// The run's state as it was before generation `state`'s next one (or at its
// start), as start() restores a checkpoint.
void RunLoop::restore(const Provenance::State& state) {
  evolver_ = make_evolver(config_, scenario_);
  finished_ = false;
  in_solve_test_ = false;
  summary_.interrupted = false;
  summary_.solved = false;
  if (!state) {
    rng_ = Rng(evolution_seed(config_.seed()));
    evolver_->initialize(rng_);
    recorded_.Clear();
    fitness_.clear();
    generation_ = 0;
    evaluations_ = 0;
    best_.Clear();
    summary_.best_fitness = 0.0;
    summary_.best_generation = 0;
    summary_.generations_done = 0;
    return;
  }
  recorded_ = *state;
  evolver_->restore(recorded_);
  rng_.set_state(recorded_.rng_state());
  fitness_.assign(recorded_.fitness().begin(), recorded_.fitness().end());
  generation_ = recorded_.generation() + 1;
  evaluations_ = recorded_.evaluations();
  best_ = recorded_.best();
  summary_.best_fitness = best_.fitness();
  summary_.best_generation = best_.generation();
  summary_.generations_done = generation_;
}

// Stage "combine": one result per individual from its trials. Failures go
// to failures.csv; a generation in which everything failed stops the run,
// as it would otherwise run on to the end on zero fitness (a scenario every
// worker refuses, or workers that all fail).
void RunLoop::combine(const std::vector<v1::Result>& trial_results) {
  trial_results_ = trial_results.size();
  evaluations_ += trial_results.size();
  for (std::size_t j = 0; j < trial_results.size(); ++j) {
    if (trial_results[j].outcome() != v1::OUTCOME_FAILED)
      continue;
    std::string reason = trial_results[j].error();
    if (trials_ > 1)
      reason = "trial " + std::to_string(j % trials_) + ": " + reason;
    recorder_->failure(generation_, static_cast<std::uint32_t>(j / trials_), reason);
  }
  if (std::all_of(trial_results.begin(), trial_results.end(),
                  [](const v1::Result& r) { return r.outcome() == v1::OUTCOME_FAILED; })) {
    throw Error("generation " + std::to_string(generation_) +
                ": every evaluation failed, so the run stops; the last reason: " +
                trial_results.back().error() + " (all in " +
                RunFiles(options_.out_dir).failures().string() + ")");
  }
  results_.resize(evolver_->size());
  fitness_.resize(evolver_->size());
  for (std::size_t i = 0; i < results_.size(); ++i) {
    results_[i] =
        combine_trials(std::span<const v1::Result>(trial_results).subspan(i * trials_, trials_));
    fitness_[i] = results_[i].fitness();
  }
}

// Stage "solve test" (champion_tested, common/Scenario.hpp): the one
// individual NEAT 1.2.1's rule picks from the evaluated generation runs the
// task's solve test, as task (generation, individual, trial = trials) so no
// result of the generation's batch can answer it. Not counted in the
// evaluations, as NEAT 1.2.1 does not count it.
void RunLoop::make_solve_test() {
  const std::size_t chosen = evolver_->champion_to_test(fitness_);
  v1::Task test = tasks_[chosen * trials_];  // trial 0: its genome and seed
  test.mutable_id()->set_trial(trials_);
  test.set_solve_test(true);
  solve_test_.assign(1, std::move(test));
  in_solve_test_ = true;
  take_kept_results();
}

v1::ChampionRecord RunLoop::champion_record(std::uint32_t individual,
                                            const v1::Result& result) const {
  v1::ChampionRecord record;
  record.set_generation(generation_);
  record.set_individual(individual);
  record.set_seed(tasks_[individual * trials_].seed());  // trial 0's
  record.set_fitness(result.fitness());
  record.set_outcome(result.outcome());
  *record.mutable_metrics() = result.metrics();
  *record.mutable_genome() = tasks_[individual * trials_].genome();
  return record;
}

// Stage "record": the generation's row, species, champions and (every
// checkpoint_every generations, and at the end) checkpoint; then its
// timings and progress line, and the next generation's batch.
void RunLoop::record(const std::optional<v1::Result>& solve_test) {
  const auto start = Clock::now();
  const std::uint32_t gen = generation_;
  const stats::Summary s = stats::summarize(fitness_);
  GenerationRow row;
  row.generation = gen;
  row.evaluations = evaluations_;
  // The first of the fittest.
  row.best_individual = static_cast<std::size_t>(
      std::max_element(fitness_.begin(), fitness_.end()) - fitness_.begin());
  row.best = fitness_[row.best_individual];
  row.mean = s.mean;
  row.median = s.median;
  row.worst = s.min;
  const v1::Result& top = results_[row.best_individual];
  row.best_distance = metric(top, "distance", 0.0);
  row.best_mean_torso_height = metric(top, "mean_torso_height", 0.0);
  double height_sum = 0;
  for (const auto& r : results_) {
    height_sum += metric(r, "mean_torso_height", 0.0);
    row.unstable += r.outcome() == v1::OUTCOME_UNSTABLE;
    row.failed += r.outcome() == v1::OUTCOME_FAILED;
    row.invalid += r.outcome() == v1::OUTCOME_INVALID_GENOME;
    row.solved += metric(r, "solved", 0.0) == 1.0;
  }
  row.mean_torso_height = height_sum / static_cast<double>(results_.size());
  if (config_.has_neat()) {
    row.best_size = evolver_->genome_size(row.best_individual);
    row.species = evolver_->species();
  }
  if (solve_test) {
    if (solve_test->outcome() == v1::OUTCOME_FAILED)
      recorder_->failure(gen, solve_test->id().individual(), "solve test: " + solve_test->error());
    row.solved = metric(*solve_test, "solved", 0.0) == 1.0 ? 1 : 0;
  }
  recorder_->generation(row);
  if (config_.record_individuals()) {
    std::vector<const v1::Genome*> genomes(results_.size());
    for (std::size_t i = 0; i < genomes.size(); ++i)
      genomes[i] = &tasks_[i * trials_].genome();
    recorder_->individuals(gen, genomes, results_);
  }
  recorder_->species(gen, evolver_->species_sizes());

  const v1::ChampionRecord champion =
      champion_record(static_cast<std::uint32_t>(row.best_individual), top);
  const bool new_best = gen == 0 || row.best > summary_.best_fitness;
  recorder_->champion(champion, new_best);
  if (new_best) {
    summary_.best_fitness = row.best;
    summary_.best_generation = gen;
    best_ = champion;
  }
  if (solve_test && row.solved > 0) {
    // The solver of a champion-tested task, with its solve test's metrics.
    recorder_->solver(champion_record(solve_test->id().individual(), *solve_test));
  }
  summary_.generations_done = gen + 1;
  summary_.solved = row.solved > 0;
  finished_ = gen + 1 == total_ || (config_.stop_when_solved() && summary_.solved);

  if (!options_.out_dir.empty())  // else there is nothing to checkpoint into
    keep_state(gen);

  // Breeding and recording: the master's own share of the generation.
  master_seconds_ += seconds_since(start);
  TimingRow timing;
  timing.generation = gen;
  timing.wall_seconds = wall_seconds_;
  timing.evaluations_per_second =
      wall_seconds_ > 0 ? static_cast<double>(trial_results_) / wall_seconds_ : 0.0;
  timing.workers = batch_workers_;
  timing.elapsed_seconds = seconds_since(session_start_);
  timing.master_seconds = master_seconds_;
  timing.utilisation = batch_workers_ > 0 && wall_seconds_ > 0
                           ? batch_busy_seconds_ / (batch_workers_ * wall_seconds_)
                           : 0.0;
  recorder_->timing(timing);
  if (!options_.observers.empty()) {
    const double per_generation = timing.elapsed_seconds / static_cast<double>(gen + 1 - first_);
    GenerationReport report{
        gen,
        total_,
        row.best,
        row.mean,
        timing.evaluations_per_second,
        timing.workers,
        finished_ ? 0.0 : per_generation * static_cast<double>(total_ - gen - 1)};
    if (row.best_size) {
      report.connections = row.best_size->connections;
      report.hidden_nodes = row.best_size->hidden_nodes;
    }
    report.species = row.species;
    report.solved = row.solved;
    const GenerationView view{gen, results_, solve_test ? &*solve_test : nullptr, evolver_.get(),
                              breed_seconds_};
    for (const auto& observer : options_.observers)
      observer->on_generation(report, view);
  }
  ++generation_;
  make_tasks();
}

// The state after generation `gen`, kept for a checkpoint now (every
// checkpoint_every generations, and at the end) or at an interrupt.
void RunLoop::keep_state(std::uint32_t gen) {
  recorded_.Clear();
  recorded_.set_generation(gen);
  evolver_->save(recorded_);
  recorded_.mutable_fitness()->Assign(fitness_.begin(), fitness_.end());
  recorded_.set_rng_state(rng_.state());
  recorded_.set_evaluations(evaluations_);
  *recorded_.mutable_best() = best_;
  recorded_.set_config_hash(config_hash_);
  if ((gen + 1) % static_cast<std::uint32_t>(config_.checkpoint_every()) == 0 || finished_)
    recorder_->checkpoint(recorded_);
}

void RunLoop::interrupt() {
  summary_.interrupted = true;
  if (!finished_ && generation_ > 0)
    recorder_->checkpoint(recorded_);  // the last generation recorded
  finished_ = true;
  tasks_.clear();
  in_solve_test_ = false;
}

std::uint64_t RunLoop::evaluations_left() const {
  if (finished_)
    return 0;
  const std::uint64_t per_generation = evolver_->size() * trials_;
  const std::uint64_t generations = total_ - generation_;
  return generations * per_generation - (in_solve_test_ ? per_generation : 0);
}

}  // namespace sinew::master
