// The report of a study followed with budget (scripts/budget-studies.sh):
// a folder holding the study's outputs at each budget, g<N>/ the summary.csv
// of its runs evolved to N generations. Each treatment's mean best fitness
// at each budget, and for each pair the study tests the gap between their
// means and the rank-sum p, against generations: whether a finding
// converges, holds or turns as the budget grows.

#include <algorithm>
#include <map>
#include <regex>

#include "report/Page.hpp"
#include "report/Replicates.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/stats/Stats.hpp"
#include "sinew/master/study/StudyFiles.hpp"

namespace sinew::master::report {
namespace {

namespace fs = std::filesystem;

struct Budget {
  long generations = 0;
  Replicates r;
};

struct Pair {
  std::string first, second;
  std::string name() const { return first + " vs " + second; }
};

// Every budget's treatments, and the pairs of the first budget's study.
struct Budgets {
  std::vector<Budget> at;  // by generations
  std::vector<std::string> order;
  std::vector<Pair> pairs;
};

Budgets read_budgets(const fs::path& dir) {
  Budgets b;
  for (const fs::path& sub : budget_folders(dir)) {
    const CsvTable summary = read_csv(StudyFiles(sub).summary());
    if (summary.column("treatment") != 0 || summary.column("best_fitness") < 0)
      throw Error(StudyFiles(sub).summary().string() +
                  ": not a study summary (no treatment column)");
    Budget budget{std::stol(sub.filename().string().substr(1)), replicates(summary)};
    for (const auto& t : budget.r.order) {
      if (std::find(b.order.begin(), b.order.end(), t) == b.order.end())
        b.order.push_back(t);
    }
    b.at.push_back(std::move(budget));
  }
  if (b.at.empty())
    throw ConfigError(dir.string() + ": no budget folders (g<N>/summary.csv)");
  Replicates all;
  all.order = b.order;
  for (const auto& [first, second] : compared_pairs(all, find_sweep(b.order)))
    b.pairs.push_back({first, second});
  return b;
}

bool has(const Budget& b, const std::string& treatment) {
  return b.r.values.contains(treatment);
}

// One row per treatment and budget: the mean of its runs' best fitness.
Json mean_rows(const Budgets& b) {
  Json rows = Json::array();
  for (const auto& budget : b.at) {
    for (std::size_t t = 0; t < b.order.size(); ++t) {
      if (!has(budget, b.order[t]))
        continue;
      const auto s = stats::summarize(budget.r.of(b.order[t], kBestFitness));
      rows.push_back(with_summary(
          {{"generations", budget.generations}, {"treatment", b.order[t]}, {"order", t}}, s));
    }
  }
  return rows;
}

// One row per pair and budget with both treatments: the gap between their
// means and the rank-sum p, Holm-adjusted over that budget's pairs.
Json pair_rows(const Budgets& b) {
  Json rows = Json::array();
  for (const auto& budget : b.at) {
    std::vector<std::size_t> tested;
    std::vector<double> p;
    for (std::size_t k = 0; k < b.pairs.size(); ++k) {
      if (!has(budget, b.pairs[k].first) || !has(budget, b.pairs[k].second))
        continue;
      tested.push_back(k);
      p.push_back(stats::rank_sum_p(budget.r.of(b.pairs[k].first, kBestFitness),
                                    budget.r.of(b.pairs[k].second, kBestFitness)));
    }
    const auto adjusted = stats::holm(p);
    for (std::size_t i = 0; i < tested.size(); ++i) {
      const Pair& pair = b.pairs[tested[i]];
      const double gap = stats::summarize(budget.r.of(pair.first, kBestFitness)).mean -
                         stats::summarize(budget.r.of(pair.second, kBestFitness)).mean;
      rows.push_back({{"generations", budget.generations},
                      {"pair", pair.name()},
                      {"order", tested[i]},
                      {"gap", gap},
                      {"p", p[i]},
                      {"holm", adjusted[i]}});
    }
  }
  return rows;
}

std::string mean_table(const Budgets& b, const Json& means) {
  std::vector<std::string> header = {"generations"};
  header.insert(header.end(), b.order.begin(), b.order.end());
  std::map<long, std::vector<std::string>> rows;
  for (const auto& budget : b.at) {
    rows[budget.generations] = std::vector<std::string>(header.size(), "");
    rows[budget.generations][0] = std::to_string(budget.generations);
  }
  for (const auto& m : means) {
    auto& row = rows[m["generations"].get<long>()];
    row[1 + m["order"].get<std::size_t>()] = format_number(m["mean"].get<double>()) + " +-" +
                                             format_number(m["ci95"].get<double>(), 3) + " (" +
                                             std::to_string(m["runs"].get<long>()) + ")";
  }
  std::vector<std::vector<std::string>> table;
  for (auto& [g, row] : rows)
    table.push_back(std::move(row));
  return html_table(header, table);
}

std::string pair_table(const Budgets& b, const Json& pairs) {
  std::vector<std::string> header = {"generations"};
  for (const auto& pair : b.pairs)
    header.push_back(pair.name());
  std::map<long, std::vector<std::string>> rows;
  std::map<long, std::vector<bool>> bold;
  for (const auto& budget : b.at) {
    rows[budget.generations] = std::vector<std::string>(header.size(), "");
    rows[budget.generations][0] = std::to_string(budget.generations);
    bold[budget.generations] = std::vector<bool>(header.size(), false);
  }
  for (const auto& p : pairs) {
    const long g = p["generations"].get<long>();
    const std::size_t c = 1 + p["order"].get<std::size_t>();
    rows[g][c] =
        format_number(p["gap"].get<double>()) + ", p " + format_number(p["holm"].get<double>(), 3);
    bold[g][c] = p["holm"].get<double>() < 0.05;
  }
  std::vector<std::vector<std::string>> table;
  std::vector<std::vector<bool>> emphasis;
  for (auto& [g, row] : rows) {
    table.push_back(std::move(row));
    emphasis.push_back(bold[g]);
  }
  return html_table(header, table, emphasis);
}

}  // namespace

std::vector<fs::path> budget_folders(const fs::path& dir) {
  static const std::regex kBudget(R"(^g[1-9][0-9]{0,8}$)");
  std::vector<std::pair<long, fs::path>> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && std::regex_match(name, kBudget) &&
        fs::exists(StudyFiles(entry.path()).summary()))
      found.emplace_back(std::stol(name.substr(1)), entry.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<fs::path> out;
  for (auto& [g, path] : found)
    out.push_back(std::move(path));
  return out;
}

Page budget_page(const fs::path& dir) {
  const Budgets b = read_budgets(dir);
  Page page;
  page.title = "Study " + directory_name(dir) + " by budget";
  page.subtitle = std::to_string(b.at.size()) + " budgets, " +
                  std::to_string(b.at.front().generations) + " to " +
                  std::to_string(b.at.back().generations) + " generations";
  page.datasets["budget_means"] = mean_rows(b);
  page.datasets["budget_pairs"] = pair_rows(b);

  Section means{"budgets", "Each treatment at each budget", "", "", {}};
  means.text = "From " + dir.string() +
               ": the summary.csv of each budget folder (g<N>/: the study's runs evolved to N "
               "generations, the same runs continued). Mean best fitness of the finished runs "
               "+- its 95% confidence interval (Student's t), and the number of runs.";
  means.html = mean_table(b, page.datasets["budget_means"]);
  means.charts.push_back(chart("budget_means", "budget_means", "Mean best fitness by budget",
                               "Each treatment's mean best fitness at each budget, with its 95% "
                               "confidence band."));
  page.sections.push_back(std::move(means));

  Section pairs{"gaps", "The gap between treatments by budget", "", "", {}};
  pairs.text =
      "For each pair the study tests (in a sweep: the treatments at the same swept "
      "value), the first treatment's mean best fitness minus the second's, and the "
      "two-sided Wilcoxon rank-sum p of their best fitness, Holm-adjusted over the " +
      std::to_string(b.pairs.size()) +
      " pairs of each budget; bold: below 0.05 after the correction.";
  pairs.html = pair_table(b, page.datasets["budget_pairs"]);
  pairs.charts.push_back(chart("budget_gap", "budget_gap", "Gap against generations",
                               "The gap in mean best fitness of each pair at each budget; "
                               "dashed: no gap."));
  pairs.charts.push_back(chart("budget_p", "budget_p", "p against generations",
                               "The Holm-adjusted rank-sum p of each pair at each budget; "
                               "dashed: 0.05."));
  page.sections.push_back(std::move(pairs));
  return page;
}

}  // namespace sinew::master::report
