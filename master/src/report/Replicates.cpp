#include "report/Replicates.hpp"

#include <algorithm>
#include <regex>

namespace sinew::master::report {

const Metric kMetrics[4] = {{"best_fitness", "best fitness"},
                            {"best_mean_torso_height", "torso height (m)"},
                            {"best_connections", "connections"},
                            {"best_hidden_nodes", "hidden nodes"}};

Replicates replicates(const CsvTable& summary) {
  Replicates r;
  bool network = false;
  for (std::size_t row = 0; row < summary.rows.size(); ++row) {
    const std::string& t = summary.rows[row][0];
    if (!r.values.contains(t))
      r.order.push_back(t);
    for (const auto& m : kMetrics) {
      const double v = summary.number(row, m.column);
      r.values[t][m.column].push_back(v);
      network = network || (m.column == std::string("best_connections") && v > 0);
    }
  }
  for (const auto& m : kMetrics) {
    if (network || m.column == std::string("best_fitness") ||
        m.column == std::string("best_mean_torso_height"))
      r.metrics.push_back(&m);
  }
  return r;
}

Json with_summary(Json row, const stats::Summary& s) {
  row["runs"] = s.n;
  row["mean"] = s.mean;
  row["ci95"] = s.ci95;
  row["low"] = s.mean - s.ci95;
  row["high"] = s.mean + s.ci95;
  return row;
}

std::optional<Sweep> find_sweep(const std::vector<std::string>& treatments) {
  static const std::regex kName(R"(^(.+)-([A-Za-z_]+)(-?[0-9]+(?:\.[0-9]+)?)$)");
  Sweep sweep;
  std::vector<double> values;
  for (const auto& t : treatments) {
    std::smatch m;
    if (!std::regex_match(t, m, kName))
      return std::nullopt;
    if (!sweep.label.empty() && sweep.label != m[2].str())
      return std::nullopt;
    sweep.label = m[2].str();
    sweep.of[t] = {m[1].str(), std::stod(m[3].str())};
    values.push_back(std::stod(m[3].str()));
  }
  std::sort(values.begin(), values.end());
  if (std::unique(values.begin(), values.end()) - values.begin() < 2)
    return std::nullopt;
  return sweep;
}

std::vector<std::pair<std::string, std::string>> compared_pairs(const Replicates& r,
                                                                const std::optional<Sweep>& sweep) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (std::size_t i = 0; i < r.order.size(); ++i) {
    for (std::size_t j = i + 1; j < r.order.size(); ++j) {
      if (!sweep || sweep->of.at(r.order[i]).second == sweep->of.at(r.order[j]).second)
        pairs.emplace_back(r.order[i], r.order[j]);
    }
  }
  return pairs;
}

}  // namespace sinew::master::report
