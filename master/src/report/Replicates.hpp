#pragma once

// A study's summary.csv by treatment: what the study page and the budget
// page read of it.

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "report/Page.hpp"
#include "sinew/master/run/Csv.hpp"
#include "sinew/master/stats/Stats.hpp"

namespace sinew::master::report {

struct Metric {
  const char* column;  // in summary.csv
  const char* title;
};
// best fitness first, then the champion's torso height and network size.
extern const Metric kMetrics[4];
inline const Metric& kBestFitness = kMetrics[0];

// summary.csv by treatment, in the study's order.
struct Replicates {
  std::vector<std::string> order;
  std::vector<const Metric*> metrics;  // network sizes only when some run has a network
  std::map<std::string, std::map<std::string, std::vector<double>>> values;  // treatment, column

  const std::vector<double>& of(const std::string& treatment, const Metric& m) const {
    return values.at(treatment).at(m.column);
  }
};

// Throws sinew::Error naming the file's row and column of a cell that is
// not a number.
Replicates replicates(const CsvTable& summary);

// `row` with the runs, mean, 95% CI and the band's low and high of `s`, as
// the study's and the budget's charts read them.
Json with_summary(Json row, const stats::Summary& s);

// A sweep's treatments are named GROUP-LABELVALUE (sc-j3, ic-j12): the
// study's plan writes them so.
struct Sweep {
  std::string label;
  std::map<std::string, std::pair<std::string, double>> of;  // treatment -> (group, value)
};

// The sweep of these treatments, if every one fits, with one label and at
// least two values.
std::optional<Sweep> find_sweep(const std::vector<std::string>& treatments);

// The pairs of treatments the study tests, in its order: every pair, or
// in a sweep the treatments at the same swept value.
std::vector<std::pair<std::string, std::string>> compared_pairs(const Replicates& r,
                                                                const std::optional<Sweep>& sweep);

}  // namespace sinew::master::report
