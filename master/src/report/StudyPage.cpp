// The report of a study directory (`sinew experiment`): its curves with
// confidence bands (curves.csv), each replicate's best (summary.csv) and the
// Wilcoxon rank-sum tests between treatments, Holm-corrected.

#include <algorithm>
#include <map>
#include <optional>
#include <regex>

#include "report/Page.hpp"
#include "report/Replicates.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/stats/Stats.hpp"
#include "sinew/master/study/StudyFiles.hpp"

namespace sinew::master::report {
namespace {

namespace fs = std::filesystem;

std::string treatment_table(const Replicates& r) {
  std::vector<std::string> header = {"treatment", "runs",   "best fitness mean",
                                     "95% CI",    "median", "max"};
  for (const auto* m : r.metrics) {
    if (m != &kMetrics[0])
      header.push_back(std::string(m->title) + " (mean)");
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& t : r.order) {
    const auto& best = r.of(t, kMetrics[0]);
    const auto s = stats::summarize(best);
    std::vector<std::string> row = {t,
                                    std::to_string(s.n),
                                    format_number(s.mean),
                                    "+-" + format_number(s.ci95, 3),
                                    format_number(s.median),
                                    format_number(*std::max_element(best.begin(), best.end()))};
    for (const auto* m : r.metrics) {
      if (m != &kMetrics[0])
        row.push_back(format_number(stats::summarize(r.of(t, *m)).mean));
    }
    rows.push_back(std::move(row));
  }
  return html_table(header, rows);
}

// Two-sided Wilcoxon rank-sum p-values of every pair (in a sweep: the
// treatments at the same swept value), and Holm's correction of each
// metric's family of them.
std::string p_value_table(const Replicates& r, const std::optional<Sweep>& sweep,
                          std::size_t* pairs_out) {
  const auto pairs = compared_pairs(r, sweep);
  *pairs_out = pairs.size();
  std::vector<std::string> header = {"treatments"};
  std::vector<std::vector<std::string>> rows(pairs.size());
  std::vector<std::vector<bool>> bold(pairs.size(), std::vector<bool>(1, false));
  for (std::size_t k = 0; k < pairs.size(); ++k)
    rows[k].push_back(pairs[k].first + " vs " + pairs[k].second);
  for (const auto* m : r.metrics) {
    header.push_back(std::string(m->title) + " p");
    header.push_back("Holm");
    std::vector<double> p;
    for (const auto& [a, b] : pairs)
      p.push_back(stats::rank_sum_p(r.of(a, *m), r.of(b, *m)));
    const auto adjusted = stats::holm(p);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      rows[k].push_back(format_number(p[k], 3));
      rows[k].push_back(format_number(adjusted[k], 3));
      bold[k].push_back(false);
      bold[k].push_back(adjusted[k] < 0.05);
    }
  }
  return html_table(header, rows, bold);
}

Json replicate_rows(const CsvTable& summary, const Replicates& r) {
  Json rows = Json::array();
  for (std::size_t row = 0; row < summary.rows.size(); ++row) {
    const std::string& t = summary.rows[row][0];
    const auto order = std::find(r.order.begin(), r.order.end(), t) - r.order.begin();
    for (std::size_t k = 0; k < r.metrics.size(); ++k) {
      rows.push_back({{"treatment", t},
                      {"order", order},
                      {"seed", summary.number(row, "seed")},
                      {"metric", r.metrics[k]->title},
                      {"metric_order", k},
                      {"value", summary.number(row, r.metrics[k]->column)}});
    }
  }
  return rows;
}

Json sweep_rows(const Replicates& r, const Sweep& sweep) {
  Json rows = Json::array();
  for (const auto& t : r.order) {
    const auto& [group, value] = sweep.of.at(t);
    for (std::size_t k = 0; k < r.metrics.size(); ++k) {
      const auto s = stats::summarize(r.of(t, *r.metrics[k]));
      rows.push_back(with_summary({{"group", group},
                                   {"value", value},
                                   {"metric", r.metrics[k]->title},
                                   {"metric_order", k}},
                                  s));
    }
  }
  return rows;
}

Json curve_rows(const CsvTable& curves, const Replicates& r) {
  Json rows = csv_rows(curves);
  for (auto& row : rows) {
    const std::string t = row.value("treatment", "");
    row["treatment"] = t;  // a treatment named like a number stays a name
    row["order"] = std::find(r.order.begin(), r.order.end(), t) - r.order.begin();
  }
  return rows;
}

}  // namespace

Page study_page(const fs::path& dir) {
  const CsvTable summary = read_csv(StudyFiles(dir).summary());
  const CsvTable curves = read_csv(StudyFiles(dir).curves());
  if (summary.column("treatment") != 0 || summary.column("best_fitness") < 0)
    throw Error(StudyFiles(dir).summary().string() + ": not a study summary (no treatment column)");
  const Replicates r = replicates(summary);
  if (r.order.empty())
    throw Error(StudyFiles(dir).summary().string() + ": no finished runs to report");
  const auto sweep = find_sweep(r.order);

  Page page;
  page.title = "Study " + directory_name(dir);
  page.subtitle = std::to_string(r.order.size()) + " treatments, " +
                  std::to_string(summary.rows.size()) + " finished runs";
  page.datasets["curves"] = curve_rows(curves, r);
  page.datasets["replicates"] = replicate_rows(summary, r);

  Section overview{"treatments", "Treatments", "", "", {}};
  overview.text = "From " + dir.string() +
                  ": summary.csv (one row per finished run) and curves.csv. Each run's own "
                  "report: sinew report " +
                  (dir / "TREATMENT" / "seed_N").string() + ".";
  overview.html = treatment_table(r);
  page.sections.push_back(std::move(overview));

  Section curves_section{"curves", "Fitness over generations", "", "", {}};
  curves_section.charts.push_back(
      chart("best_curve", "study_best_curve", "Mean best fitness per generation",
            "Each generation's best fitness, averaged over the replicates, with the 95% "
            "confidence band of that mean (Student's t)."));
  curves_section.charts.push_back(
      chart("mean_curve", "study_mean_curve", "Mean fitness per generation",
            "Each generation's mean fitness, averaged over the replicates, with its 95% band."));
  page.sections.push_back(std::move(curves_section));

  Section box{"replicates", "Each replicate's best", "", "", {}};
  box.charts.push_back(chart("box", "study_box", "Per treatment",
                             "The best individual of each run (of any generation): its fitness, "
                             "mean torso height and, for networks, its enabled connections and "
                             "hidden nodes. Boxes: quartiles and median; whiskers: minimum to "
                             "maximum; dots: the replicates."));
  page.sections.push_back(std::move(box));

  Section tests{"tests", "Wilcoxon rank-sum tests", "", "", {}};
  std::size_t pairs = 0;
  tests.html = p_value_table(r, sweep, &pairs);
  tests.text = "Two-sided p-values (exact without ties, as R's wilcox.test) of " +
               std::to_string(pairs) + (sweep ? " pairs at the same " + sweep->label : " pairs") +
               ", and each metric's p-values after Holm's correction for the " +
               std::to_string(pairs) + " tests; bold: below 0.05 after the correction.";
  page.sections.push_back(std::move(tests));

  if (sweep) {
    page.datasets["sweep"] = sweep_rows(r, *sweep);
    Section s{"sweep", "Against the swept value", "", "", {}};
    Chart c = chart("sweep", "study_sweep", "Each metric against " + sweep->label,
                    "Mean over the replicates at each value of " + sweep->label +
                        ", per treatment, with 95% confidence bands.");
    c.spec["spec"]["encoding"]["x"]["title"] = sweep->label;
    s.charts.push_back(std::move(c));
    page.sections.push_back(std::move(s));
  }
  return page;
}

}  // namespace sinew::master::report
