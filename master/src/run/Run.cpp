#include "sinew/master/run/Run.hpp"

#include "sinew/master/run/RunLoop.hpp"

namespace sinew::master {

namespace {

class GenerationsObserver final : public RunObserver {
 public:
  explicit GenerationsObserver(
      std::function<void(const GenerationReport&, const GenerationView&)> f)
      : f_(std::move(f)) {}
  void on_generation(const GenerationReport& report, const GenerationView& view) override {
    f_(report, view);
  }

 private:
  std::function<void(const GenerationReport&, const GenerationView&)> f_;
};

}  // namespace

std::shared_ptr<RunObserver> observe_generations(
    std::function<void(const GenerationReport&, const GenerationView&)> f) {
  return std::make_shared<GenerationsObserver>(std::move(f));
}

RunSummary run_experiment(const v1::ExperimentConfig& config, BatchEvaluator& evaluator,
                          const RunOptions& options) {
  RunLoop run(config, options);
  const auto sample = [&evaluator] {
    return PoolSample{evaluator.busy_seconds(), evaluator.workers()};
  };
  while (!run.finished()) {
    run.submitted(sample());
    std::vector<v1::Result> results;
    try {
      results = evaluator.evaluate(run.batch());
    } catch (const Interrupted&) {
      run.interrupt();
      break;
    }
    for (const std::uint64_t liar : evaluator.take_liars())
      run.undo(liar);
    run.deliver(std::move(results), sample(), evaluator.last_sources());
  }
  return run.summary();
}

}  // namespace sinew::master
