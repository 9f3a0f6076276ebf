#include "sinew/master/study/BenchmarkCount.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>

#include "sinew/common/Results.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/master/run/RunOptions.hpp"
#include "sinew/master/stats/Stats.hpp"

namespace sinew::master {
namespace {

// printf onto the end of `out`.
__attribute__((format(printf, 2, 3))) void appendf(std::string& out, const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list again;
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  if (n > 0) {
    const std::size_t at = out.size();
    out.resize(at + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(out.data() + at, static_cast<std::size_t>(n) + 1, format, again);
    out.resize(at + static_cast<std::size_t>(n));
  }
  va_end(again);
}

bool solved(const v1::Result& result) {
  return metric(result, "solved", 0.0) == 1.0;
}

}  // namespace

BenchmarkSolvers find_solvers(v1::BenchmarkTaskConfig::Kind kind, const BenchmarkGeneration& g) {
  BenchmarkSolvers s;
  if (g.solve_test != nullptr) {  // one champion a generation, NEAT 1.2.1's rule
    if (solved(*g.solve_test))
      s.first = s.winner = g.solve_test->id().individual();
    return s;
  }
  // NEAT 1.2.1's genome ids: its experiments walk the population in this
  // order, so its first and last solvers are those of the lowest and highest id.
  const auto id_of = [&](std::size_t i) { return g.neat_ids.empty() ? i : g.neat_ids[i]; };
  std::ptrdiff_t neat_first = -1;
  std::ptrdiff_t neat_last = -1;
  for (std::size_t i = 0; i < g.results.size(); ++i) {
    if (!solved(g.results[i]))
      continue;
    const auto at = static_cast<std::ptrdiff_t>(i);
    s.first = s.first < 0 ? at : s.first;
    if (neat_first < 0 || id_of(i) < id_of(static_cast<std::size_t>(neat_first)))
      neat_first = at;
    if (neat_last < 0 || id_of(i) > id_of(static_cast<std::size_t>(neat_last)))
      neat_last = at;
  }
  // pole2_epoch with velocities keeps its champion, the first of the top
  // fitness; xor_epoch and pole1_epoch overwrite theirs with every solver.
  s.winner = kind == v1::BenchmarkTaskConfig::DOUBLE_POLE ? neat_first : neat_last;
  return s;
}

void count_generation(v1::BenchmarkTaskConfig::Kind kind, const BenchmarkGeneration& g,
                      const std::function<GenomeSize(std::size_t)>& size_of, BenchmarkRun& r) {
  const std::size_t n = g.results.size();
  r.generations = g.generation + 1;
  r.evaluations += n;
  r.epoch_seconds += g.breed_seconds;
  r.species = static_cast<std::size_t>(g.species);
  if (g.solve_test != nullptr) {
    ++r.solve_tests;
    if (solved(*g.solve_test))
      r.generalization = static_cast<std::uint32_t>(metric(*g.solve_test, "generalization", 0.0));
  }
  const BenchmarkSolvers s = find_solvers(kind, g);
  if (s.first < 0)
    return;
  const GenomeSize size = size_of(static_cast<std::size_t>(s.first));
  r.solved = true;
  r.hidden = static_cast<std::size_t>(size.hidden_nodes);
  r.links = static_cast<std::size_t>(size.connections);
  const auto winner = static_cast<std::size_t>(s.winner);
  const std::uint64_t id = g.neat_ids.empty() ? winner : g.neat_ids[winner];
  r.neat_evaluations = static_cast<std::uint64_t>(n) * g.generation + id;
}

void count_generation(v1::BenchmarkTaskConfig::Kind kind, const GenerationView& g,
                      BenchmarkRun& r) {
  const std::vector<std::uint64_t> ids = g.evolver->neat_genome_ids();
  BenchmarkGeneration facts;
  facts.generation = g.generation;
  facts.results = g.results;
  facts.solve_test = g.solve_test;
  facts.neat_ids = ids;
  facts.species = g.evolver->species();
  facts.breed_seconds = g.breed_seconds;
  count_generation(
      kind, facts, [&](std::size_t i) { return g.evolver->genome_size(i); }, r);
}

BenchmarkRows collect_runs(std::span<const BenchmarkRun> runs, std::size_t begin, std::size_t end,
                           std::uint64_t first_seed) {
  BenchmarkRows r;
  for (std::size_t i = begin; i < end; ++i) {
    const BenchmarkRun& x = runs[i];
    ++r.runs;
    if (!x.solved) {
      ++r.failures;
      r.failed_seeds += " " + std::to_string(first_seed + i);
      continue;
    }
    r.evals.push_back(static_cast<double>(x.evaluations));
    r.neat_evals.push_back(static_cast<double>(x.neat_evaluations));
    r.gens.push_back(static_cast<double>(x.generations));
    r.hidden.push_back(static_cast<double>(x.hidden));
    r.links.push_back(static_cast<double>(x.links));
    r.generalization.push_back(static_cast<double>(x.generalization));
  }
  return r;
}

std::string benchmark_row(const std::string& label, const BenchmarkRows& r,
                          const std::string& reference) {
  // Mean, sd, median, min and max: the one summary the master computes.
  const stats::Summary e = stats::summarize(r.evals);
  const stats::Summary g = stats::summarize(r.gens);
  const stats::Summary h = stats::summarize(r.hidden);
  const stats::Summary l = stats::summarize(r.links);
  const stats::Summary n = stats::summarize(r.neat_evals);
  std::string out;
  appendf(out,
          "|%s %zu/%u | %u | %.0f (%.0f) | %.0f | %.0f | %.0f | %.1f | %.2f (%.2f) | %.2f | "
          "%.0f | %s |\n",
          label.empty() ? "" : (" " + label + " |").c_str(), r.evals.size(), r.runs, r.failures,
          e.mean, e.sd, e.median, e.min, e.max, g.mean, h.mean, h.sd, l.mean, n.mean,
          reference.empty() ? "-" : reference.c_str());
  return out;
}

std::string benchmark_table(const BenchmarkTableHead& head, std::span<const BenchmarkRun> runs,
                            std::uint64_t first_seed, double wall_seconds, unsigned jobs) {
  double epoch_seconds = 0.0;
  std::uint64_t epochs = 0;
  std::uint64_t solve_tests = 0;
  for (const BenchmarkRun& r : runs) {
    epoch_seconds += r.epoch_seconds;
    epochs += r.generations - 1;  // the last generation is not bred from
    solve_tests += r.solve_tests;
  }
  const BenchmarkRows all = collect_runs(runs, 0, runs.size(), first_seed);
  const char* header =
      "| solved | failures | evaluations mean (sd) | median | min | max | generations mean |"
      " hidden neurons mean (sd) | enabled links mean | NEAT 1.2.1 count mean | compare with |\n";
  const char* rule = "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  std::string out;
  appendf(out, "\n%s: %s\n", head.name.c_str(), head.description.c_str());
  appendf(out, "population %d, %zu seeds from %llu, at most %d generations\n", head.population,
          runs.size(), static_cast<unsigned long long>(first_seed), head.generations);
  out += header;
  out += rule;
  out += benchmark_row("", all, head.reference);
  if (head.block > 0 && head.block < runs.size()) {
    appendf(out, "\n| seeds |%s| --- |%s", header + 1, rule + 1);
    for (std::size_t b = 0; b < runs.size(); b += head.block) {
      const std::size_t e = std::min<std::size_t>(b + head.block, runs.size());
      out +=
          benchmark_row(std::to_string(first_seed + b) + "-" + std::to_string(first_seed + e - 1),
                        collect_runs(runs, b, e, first_seed), head.reference);
    }
  }
  out +=
      "evaluations: every genome of every generation up to the solving one; NEAT 1.2.1's "
      "count: population x (generation - 1) + the winner's genome id\n";
  if (champion_tested(head.kind) && !all.generalization.empty()) {
    const stats::Summary s = stats::summarize(all.generalization);
    appendf(out,
            "generalisation of the solvers (of 625): mean %.1f, min %.0f, max %.0f; %llu solve "
            "tests (one champion a generation, NEAT 1.2.1's rule)\n",
            s.mean, s.min, s.max, static_cast<unsigned long long>(solve_tests));
  }
  if (all.failures > 0)
    appendf(out, "failed seeds:%s\n", all.failed_seeds.c_str());
  appendf(out, "wall %.1f s with %u job(s); epoch() mean %.3f ms over %llu epochs\n", wall_seconds,
          jobs, epochs > 0 ? 1e3 * epoch_seconds / static_cast<double>(epochs) : 0.0,
          static_cast<unsigned long long>(epochs));
  return out;
}

}  // namespace sinew::master
