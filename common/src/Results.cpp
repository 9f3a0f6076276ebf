#include "sinew/common/Results.hpp"

#include <string>
#include <vector>

namespace sinew {

void add_metric(v1::Result& result, const char* name, double value) {
  auto* m = result.add_metrics();
  m->set_name(name);
  m->set_value(value);
}

double metric(const v1::Result& result, const std::string& name, double missing) {
  for (const auto& m : result.metrics()) {
    if (m.name() == name)
      return m.value();
  }
  return missing;
}

v1::Result combine_trials(std::span<const v1::Result> trials) {
  if (trials.empty())
    return {};
  if (trials.size() == 1)
    return trials.front();
  v1::Result out = trials.front();
  out.clear_metrics();
  out.clear_error();
  out.set_outcome(v1::OUTCOME_OK);
  double fitness = 0.0;
  std::vector<std::string> names;
  std::vector<double> sums;
  for (const auto& m : trials.front().metrics()) {
    names.push_back(m.name());
    sums.push_back(0.0);
  }
  double wall = 0.0;
  for (const v1::Result& t : trials) {
    fitness += t.fitness();
    wall += t.wall_seconds();
    if (out.outcome() == v1::OUTCOME_OK && t.outcome() != v1::OUTCOME_OK) {
      out.set_outcome(t.outcome());
      out.set_error(t.error());
    }
    for (std::size_t k = 0; k < names.size(); ++k)
      sums[k] += metric(t, names[k], 0.0);
  }
  const auto n = static_cast<double>(trials.size());
  out.set_fitness(fitness / n);
  out.set_wall_seconds(wall);
  for (std::size_t k = 0; k < names.size(); ++k) {
    auto* m = out.add_metrics();
    m->set_name(names[k]);
    m->set_value(sums[k] / n);
  }
  return out;
}

}  // namespace sinew
