#include "Evaluator.hpp"

#include <pthread.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <cstring>
#include <limits>

#include "Watchdog.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/worker/Simulation.hpp"

namespace sinew::worker {
namespace {

// What fault_injection.crash_worker compares with crash_gene_above: the
// first link's weight of a NEAT genome, else the first gene (-inf if none).
double crash_value(const v1::Genome& genome) {
  if (genome.has_neat())
    return genome.neat().links_size() > 0 ? genome.neat().links(0).weight()
                                          : -std::numeric_limits<double>::infinity();
  return genome.genes_size() > 0 ? genome.genes(0) : -std::numeric_limits<double>::infinity();
}

// WorkerOptions::test_flip_fitness_bit: the neighbouring double.
double flip_lowest_bit(double x) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  bits ^= 1;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

}  // namespace

Evaluator::Evaluator(const WorkerOptions& options, std::function<void()> wake)
    : options_(options), wake_(std::move(wake)), cpu_limit_(options.evaluation_cpu_limit) {
  thread_ = std::thread([this] { loop(); });
}

Evaluator::~Evaluator() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
    queue_.clear();
  }
  work_.notify_all();
  thread_.join();
}

void Evaluator::push(std::uint64_t session, v1::Task task) {
  bool was_idle = false;
  {
    std::lock_guard lock(mu_);
    was_idle = queue_.empty() && !current_;
    queue_.push_back({session, std::move(task)});
  }
  if (was_idle)
    work_.notify_one();
}

void Evaluator::drop_queued(std::uint64_t session) {
  std::lock_guard lock(mu_);
  std::erase_if(queue_, [session](const Item& i) { return i.session == session; });
}

bool Evaluator::due(Clock::time_point now) const {
  return !ready_.empty() && (ready_.size() >= queue_.size() || now - held_since_ >= kHoldResults);
}

std::vector<Evaluated> Evaluator::take_due(bool all) {
  std::vector<Evaluated> out;
  std::lock_guard lock(mu_);
  woken_ = false;  // looked: the next result that finds them due wakes it again
  if (all || due(Clock::now()))
    out.swap(ready_);
  return out;
}

std::optional<v1::TaskId> Evaluator::evaluating(std::uint64_t session) const {
  std::lock_guard lock(mu_);
  if (current_ && current_->session == session)
    return current_->task.id();
  return std::nullopt;
}

std::size_t Evaluator::outstanding(std::uint64_t session) const {
  std::lock_guard lock(mu_);
  std::size_t n = current_ && current_->session == session ? 1 : 0;
  for (const Item& i : queue_)
    n += i.session == session;
  for (const Evaluated& e : ready_)
    n += e.session == session;
  return n;
}

void Evaluator::set_cpu_limit(std::chrono::milliseconds limit) {
  std::lock_guard lock(mu_);
  cpu_limit_ = limit;
}

std::optional<v1::TaskId> Evaluator::hung() const {
  std::lock_guard lock(mu_);
  return hung_;
}

void Evaluator::loop() {
  ::pthread_setname_np(::pthread_self(), "sinew-evaluate");  // as top -H and gdb show it
  clockid_t clock{};
  if (::pthread_getcpuclockid(::pthread_self(), &clock) != 0) {
    spdlog::error("cannot read the evaluation thread's CPU clock");
    std::_Exit(kExitFailure);
  }
  Watchdog watchdog(clock, [this](const v1::TaskId& id, std::chrono::milliseconds) {
    {
      std::lock_guard lock(mu_);
      hung_ = id;
    }
    wake_();
  });
  std::chrono::milliseconds limit = cpu_limit_;
  watchdog.set_limit(limit);
  std::unique_lock lock(mu_);
  while (true) {
    work_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (stop_)
      return;
    current_ = std::move(queue_.front());
    queue_.pop_front();
    const bool new_limit = cpu_limit_ != limit;  // a welcome changed it: no wake-up per task
    limit = cpu_limit_;
    lock.unlock();
    if (new_limit)
      watchdog.set_limit(limit);
    const auto start = Clock::now();
    std::string body = evaluate_task(current_->task, current_->session, watchdog);
    lock.lock();
    if (ready_.empty())
      held_since_ = start;
    ready_.push_back({current_->session, std::move(body)});
    current_.reset();
    if (!woken_ && due(Clock::now())) {
      woken_ = true;  // once per burst: the socket thread takes them all
      lock.unlock();
      wake_();
      lock.lock();
    }
  }
}

void Evaluator::wait_unless_stopped(std::chrono::milliseconds d) {
  std::unique_lock lock(mu_);
  work_.wait_for(lock, d, [this] { return stop_; });
}

std::string Evaluator::evaluate_task(const v1::Task& task, std::uint64_t session,
                                     Watchdog& watchdog) {
  const auto start = Clock::now();
  watchdog.begin(task.id());
  v1::Envelope env;
  v1::Result* result = env.mutable_result();
  try {
    const CachedScenario* scenario = cache_.find(task.scenario_hash(), session);
    if (scenario == nullptr && task.has_scenario()) {
      if (scenario_hash(task.scenario()) != task.scenario_hash())
        throw Error("the scenario does not match its hash");
      scenario = cache_.put(task.scenario_hash(),
                            {compile(task.scenario()), task.scenario().fault_injection(), session},
                            session);
    }
    if (scenario == nullptr)
      throw Error("unknown scenario " + std::to_string(task.scenario_hash()));
    const v1::FaultInjectionConfig& faults = scenario->faults;
    if ((faults.crash_worker() || faults.hang_worker()) &&
        crash_value(task.genome()) > faults.crash_gene_above()) {
      if (faults.crash_worker())
        std::abort();  // fault injection: a genome that kills its worker every time
      // one whose simulation never ends: it burns CPU time, as a hung solver would
      volatile std::uint64_t spin = 0;
      while (faults.hang_worker())
        spin = spin + 1;
    }
    if (faults.slow_evaluation_ms() > 0)
      wait_unless_stopped(std::chrono::milliseconds(faults.slow_evaluation_ms()));
    EvaluationOptions evaluation;
    evaluation.solve_test = task.solve_test();
    *result = evaluate(*scenario->compiled, task.genome(), task.seed(), evaluation);
    if (options_.test_flip_fitness_bit)
      result->set_fitness(flip_lowest_bit(result->fitness()));
    if (options_.test_lie_every > 0 &&
        ++evaluations_ > static_cast<std::uint64_t>(options_.test_lie_after) &&
        evaluations_ % static_cast<std::uint64_t>(options_.test_lie_every) == 0)
      result->set_fitness(result->fitness() * 1.3);
  } catch (const std::exception& e) {
    result->Clear();
    result->set_outcome(v1::OUTCOME_INTERNAL_ERROR);
    result->set_fitness(0.0);
    result->set_error(e.what());
  }
  watchdog.end();
  *result->mutable_id() = task.id();
  result->set_wall_seconds(std::chrono::duration<double>(Clock::now() - start).count());
  return encode_envelope(env);
}

}  // namespace sinew::worker
