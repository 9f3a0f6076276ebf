#include "sinew/master/study/Study.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <type_traits>

#include "sinew/common/Error.hpp"
#include "sinew/master/run/Csv.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/master/run/RunRecorder.hpp"
#include "sinew/master/stats/Stats.hpp"
#include "sinew/master/study/StudyFiles.hpp"
#include "sinew/v1/checkpoint.pb.h"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string fmt(double v, int digits = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string last_part(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

struct RunRow {
  std::string treatment;
  int replicate = 0;
  std::uint64_t seed = 0;
  double best = 0, mean_last = 0, height = 0;
  int best_generation = 0, connections = 0, hidden = 0;
  bool network = false;  // a NEAT champion: connections and hidden nodes mean something
  std::vector<double> best_curve, mean_curve;
};

// The pairwise Wilcoxon rank-sum tests of comparison.md: treatments of the
// same group (sweep value) against each other, all pairs without a sweep.
// `sample(name, measure)` gives a treatment's finished runs' values of
// measure 0 (best fitness), 1 (connections) or 2 (hidden nodes); the last
// two only for `networks` (a GA's genomes have none). Each column's
// p-values are Holm-adjusted over the tests of the table.
std::string comparison_table(
    const std::vector<std::string>& order, const std::map<std::string, std::string>& group_of,
    const std::function<std::vector<double>(const std::string&, int)>& sample, bool networks) {
  const int measures = networks ? 3 : 1;
  struct Test {
    std::string a, b;
    std::size_t na = 0, nb = 0;
    double p[3] = {1, 1, 1};
  };
  std::vector<Test> tests;
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (std::size_t j = i + 1; j < order.size(); ++j) {
      if (group_of.at(order[i]) != group_of.at(order[j]))
        continue;
      Test t{order[i], order[j], sample(order[i], 0).size(), sample(order[j], 0).size(), {}};
      for (int m = 0; m < measures; ++m)
        t.p[m] = stats::rank_sum_p(sample(t.a, m), sample(t.b, m));
      tests.push_back(t);
    }
  }
  // A group's tests together, groups in the order they first appear.
  std::stable_sort(tests.begin(), tests.end(), [&](const Test& x, const Test& y) {
    const auto first = [&](const std::string& g) {
      for (std::size_t k = 0; k < order.size(); ++k)
        if (group_of.at(order[k]) == g)
          return k;
      return order.size();
    };
    return first(group_of.at(x.a)) < first(group_of.at(y.a));
  });
  // Tests that cannot tell anything (a side with under 2 runs) are left out of the family.
  std::vector<double> family[3];
  for (const auto& t : tests)
    for (int m = 0; m < measures && t.na >= 2 && t.nb >= 2; ++m)
      family[m].push_back(t.p[m]);
  std::vector<double> adjusted[3];
  for (int m = 0; m < measures; ++m)
    adjusted[m] = stats::holm(family[m]);
  if (tests.empty())
    return "";
  const bool grouped = !group_of.at(order.front()).empty();
  std::string md = "\nWilcoxon rank-sum tests (two-sided; exact without ties), " +
                   std::string(grouped ? "between treatments of the same sweep value, " : "") +
                   "p-values Holm-adjusted over the " + std::to_string(family[0].size()) + " test" +
                   (family[0].size() == 1 ? "" : "s") +
                   " of each column. n/a: a treatment with fewer than 2 finished runs. "
                   "Smallest p: the lowest p-value the test can reach with these runs (before "
                   "adjustment).\n\n| treatments | runs | best fitness" +
                   std::string(networks ? " | connections | hidden nodes" : "") +
                   " | smallest p |\n| --- | --- | --- " +
                   std::string(networks ? "| --- | --- " : "") + "| --- |\n";
  std::size_t k = 0;
  for (const auto& t : tests) {
    const bool testable = t.na >= 2 && t.nb >= 2;
    md += "| " + t.a + " vs " + t.b + " | " + std::to_string(t.na) + " vs " + std::to_string(t.nb) +
          " | ";
    for (int m = 0; m < measures; ++m)
      md += (testable ? fmt(adjusted[m][k], 3) : std::string("n/a")) + " | ";
    md += (testable ? fmt(stats::rank_sum_min_p(t.na, t.nb), 3) : std::string("n/a")) + " |\n";
    k += testable;
  }
  return md;
}

}  // namespace

std::vector<StudyRun> plan_study(const fs::path& plan_file, const StudyOverrides& overrides,
                                 const fs::path& out_dir, v1::ExperimentPlan* plan_out) {
  const YAML::Node root = load_yaml_file(plan_file, "plan");
  v1::ExperimentPlan plan;
  const std::string where = plan_file.string();
  yaml_to_message(root, plan, where);
  materialize_defaults(plan);
  validate_ranges(plan, where);
  if (overrides.replicates > 0)
    plan.set_replicates(overrides.replicates);
  if (plan.treatments_size() == 0)
    throw ConfigError(where + ": treatments: a plan needs at least one treatment");

  struct Treatment {
    std::string name;
    fs::path config;
    std::vector<ConfigOverride> sets;
    std::string group;  // the sweep value
  };
  std::vector<Treatment> treatments;
  for (int i = 0; i < plan.treatments_size(); ++i) {
    const auto& t = plan.treatments(i);
    const std::string p = where + ": treatments[" + std::to_string(i) + "]";
    if (t.name().empty() || t.name().find_first_of("/\\ ") != std::string::npos ||
        t.name() == "." || t.name() == "..") {
      throw ConfigError(p + ".name: give each treatment a name without '/', '\\' or spaces");
    }
    if (t.config().empty())
      throw ConfigError(p + ".config: give the treatment's experiment config file");
    Treatment out{t.name(), plan_file.parent_path() / t.config(), {}, {}};
    for (const auto& s : t.set()) {
      out.sets.push_back(parse_override(s));
      out.sets.back().source = "treatments[" + std::to_string(i) + "].set";
    }
    if (plan.has_sweep() && !plan.sweep().key().empty()) {
      const auto& sw = plan.sweep();
      if (sw.values_size() == 0)
        throw ConfigError(where + ": sweep.values: give the values of " + sw.key());
      const std::string label = sw.has_label() ? sw.label() : last_part(sw.key());
      for (const auto& v : sw.values()) {
        Treatment swept = out;
        swept.name += "-" + label + v;
        swept.sets.push_back({sw.key(), v, "sweep.key"});
        swept.group = label + v;
        treatments.push_back(std::move(swept));
      }
    } else {
      treatments.push_back(std::move(out));
    }
  }
  std::set<std::string> names;
  for (const auto& t : treatments) {
    if (!names.insert(t.name).second)
      throw ConfigError(where + ": treatments: '" + t.name + "' is used twice");
  }

  std::vector<StudyRun> runs;
  for (const auto& t : treatments) {
    for (int r = 0; r < plan.replicates(); ++r) {
      const std::uint64_t seed = plan.first_seed() + static_cast<std::uint64_t>(r);
      std::vector<ConfigOverride> sets = t.sets;
      sets.insert(sets.end(), overrides.sets.begin(), overrides.sets.end());
      sets.push_back({"seed", std::to_string(seed)});
      sets.push_back({"name", plan.name() + "-" + t.name});
      StudyRun run;
      run.treatment = t.name;
      run.group = t.group;
      run.replicate = r;
      try {
        run.config = load_experiment(t.config, sets);
      } catch (const ConfigError& e) {
        throw ConfigError(where + ": treatment " + t.name + ": " + e.what());
      }
      run.dir = out_dir / t.name / ("seed_" + std::to_string(seed));
      runs.push_back(std::move(run));
    }
  }
  if (plan_out != nullptr)
    *plan_out = plan;
  return runs;
}

RunState run_state(const StudyRun& run) {
  if (!fs::exists(RunFiles(run.dir).config()))
    return RunState::kNew;
  if (read_text(RunFiles(run.dir).config()) != message_to_yaml(run.config)) {
    // Other text: another config, a shorter run, or one written before a
    // key was added (at its default: the same config).
    const v1::ExperimentConfig stored = load_run_config(run.dir);
    if (config_identity(stored) != config_identity(run.config)) {
      throw Error(run.dir.string() +
                  ": holds a run of another config (the plan or an override changed); give "
                  "another --out or remove it");
    }
    if (stored.generations() > run.config.generations()) {
      throw ConfigError(run.dir.string() + ": has " + std::to_string(stored.generations()) +
                        " generations; --generations can only extend it (give " +
                        std::to_string(stored.generations()) + " or more)");
    }
    if (stored.generations() < run.config.generations())
      return RunState::kShorter;
  }
  // A run directory is resumable from the moment it has its config.yaml:
  // from its checkpoint, or from generation 0 if it has none yet.
  const auto cp = read_checkpoint(RunFiles(run.dir).checkpoint());
  if (!cp)
    return RunState::kPartial;
  const bool done = cp->generation() + 1 >= static_cast<std::uint32_t>(run.config.generations());
  if (done)
    return RunState::kDone;
  // A run that stopped when solved is finished too.
  if (run.config.stop_when_solved()) {
    const std::vector<GenerationRow> gens = RunRecorder::read_generations(run.dir);
    if (!gens.empty() && gens.back().solved > 0)
      return RunState::kDone;
  }
  return RunState::kPartial;
}

void extend_study_run(const StudyRun& run) {
  extend_run(run.dir, load_run_config(run.dir), run.config.generations());
}

void check_study_directory(const fs::path& dir, const std::vector<StudyRun>& runs) {
  std::error_code ec;
  if (!fs::exists(dir, ec))
    return;
  if (!fs::is_directory(dir, ec))
    throw ConfigError(dir.string() + ": is a file, not a study directory; give another --out");
  if (fs::exists(StudyFiles(dir).plan(), ec))
    return;
  // Empty, or holding only the cut-short plan of a study killed while
  // writing it: a study that has not begun.
  bool only_plan_tmp = true;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    only_plan_tmp = only_plan_tmp &&
                    entry.path().filename() == atomic_temporary(StudyFiles(dir).plan()).filename();
  if (only_plan_tmp)
    return;
  for (const StudyRun& run : runs) {
    if (fs::exists(RunFiles(run.dir).config(), ec))
      return;  // a study of this plan, from before plan.yaml was written
  }
  throw ConfigError(dir.string() +
                    ": holds other files and no study (no plan.yaml); give a new or empty --out");
}

void write_study_plan(const fs::path& dir, const v1::ExperimentPlan& plan) {
  write_file_atomically(StudyFiles(dir).plan(), message_to_yaml(plan));
}

std::string write_study_summary(const fs::path& out_dir, const std::vector<StudyRun>& runs) {
  std::vector<RunRow> rows;
  std::vector<std::string> order;
  for (const auto& run : runs) {
    if (std::find(order.begin(), order.end(), run.treatment) == order.end())
      order.push_back(run.treatment);
    // Finished runs only: a run still going (or stopped) would bias the
    // comparison towards fewer generations.
    if (!fs::exists(RunFiles(run.dir).generations()) || run_state(run) != RunState::kDone)
      continue;
    const std::vector<GenerationRow> gens = RunRecorder::read_generations(run.dir);
    if (gens.empty())
      continue;
    RunRow r;
    r.treatment = run.treatment;
    r.replicate = run.replicate;
    r.seed = run.config.seed();
    std::size_t best_row = 0;
    for (std::size_t i = 0; i < gens.size(); ++i) {
      r.best_curve.push_back(gens[i].best);
      r.mean_curve.push_back(gens[i].mean);
      if (gens[i].best > gens[best_row].best)
        best_row = i;
    }
    const GenerationRow& top = gens[best_row];
    r.best = top.best;
    r.best_generation = static_cast<int>(top.generation);
    r.connections = top.best_size ? top.best_size->connections : 0;
    r.hidden = top.best_size ? top.best_size->hidden_nodes : 0;
    r.network = top.best_size.has_value();
    r.height = top.best_mean_torso_height;
    r.mean_last = r.mean_curve.back();
    rows.push_back(std::move(r));
  }

  std::string summary =
      "treatment,replicate,seed,best_fitness,best_generation,best_connections,best_hidden_nodes,"
      "best_mean_torso_height,last_mean_fitness,generations\n";
  for (const auto& r : rows) {
    summary += r.treatment + "," + std::to_string(r.replicate) + "," + std::to_string(r.seed) +
               "," + fmt(r.best, 10) + "," + std::to_string(r.best_generation) + "," +
               std::to_string(r.connections) + "," + std::to_string(r.hidden) + "," +
               fmt(r.height, 10) + "," + fmt(r.mean_last, 10) + "," +
               std::to_string(r.best_curve.size()) + "\n";
  }
  std::ofstream(StudyFiles(out_dir).summary(), std::ios::binary) << summary;

  std::map<std::string, std::vector<const RunRow*>> by;
  for (const auto& r : rows)
    by[r.treatment].push_back(&r);

  std::string curves =
      "treatment,generation,replicates,best_fitness_mean,best_fitness_ci95,mean_fitness_mean,"
      "mean_fitness_ci95\n";
  for (const auto& name : order) {
    const auto& members = by[name];
    std::size_t gens = 0;
    for (const auto* r : members)
      gens = std::max(gens, r->best_curve.size());
    for (std::size_t g = 0; g < gens; ++g) {
      std::vector<double> b, m;
      for (const auto* r : members) {
        if (g < r->best_curve.size()) {
          b.push_back(r->best_curve[g]);
          m.push_back(r->mean_curve[g]);
        }
      }
      const auto sb = stats::summarize(b), sm = stats::summarize(m);
      curves += name + "," + std::to_string(g) + "," + std::to_string(sb.n) + "," +
                fmt(sb.mean, 8) + "," + fmt(sb.ci95, 8) + "," + fmt(sm.mean, 8) + "," +
                fmt(sm.ci95, 8) + "\n";
    }
  }
  std::ofstream(StudyFiles(out_dir).curves(), std::ios::binary) << curves;

  auto values = [&](const std::string& name, auto field) {
    std::vector<double> v;
    for (const auto* r : by[name])
      v.push_back(field(*r));
    return v;
  };
  const auto best_of = [](const RunRow& r) { return r.best; };
  const auto links_of = [](const RunRow& r) { return static_cast<double>(r.connections); };
  const auto hidden_of = [](const RunRow& r) { return static_cast<double>(r.hidden); };
  const auto height_of = [](const RunRow& r) { return r.height; };
  static_assert(std::is_same_v<decltype(+best_of), decltype(+links_of)>);

  // Connections and hidden nodes only where some champion is a network.
  const bool networks =
      std::any_of(rows.begin(), rows.end(), [](const RunRow& r) { return r.network; });
  std::string md = "# Study summary\n\n";
  md +=
      "Finished runs only. Best fitness of each run (the best individual of any generation), "
      "by treatment; the champion's " +
      std::string(networks ? "enabled connections, hidden nodes and " : "") +
      "mean torso height (m).\n\n";
  md += "| treatment | runs | best fitness mean | 95% CI | median | max" +
        std::string(networks ? " | connections | hidden nodes" : "") +
        " | torso height |\n| --- | --- | --- | --- | --- | --- " +
        std::string(networks ? "| --- | --- " : "") + "| --- |\n";
  for (const auto& name : order) {
    const auto b = values(name, best_of);
    if (b.empty()) {
      md += "| " + name + " | 0 | | | | " + std::string(networks ? "| | " : "") + "| |\n";
      continue;
    }
    const auto s = stats::summarize(b);
    // One run has no spread to speak of: no interval rather than "+-0".
    md += "| " + name + " | " + std::to_string(s.n) + " | " + fmt(s.mean) + " | " +
          (s.n < 2 ? std::string("n/a") : "+-" + fmt(s.ci95, 3)) + " | " + fmt(s.median) + " | " +
          fmt(*std::max_element(b.begin(), b.end())) + " | " +
          (networks ? fmt(stats::summarize(values(name, links_of)).mean) + " | " +
                          fmt(stats::summarize(values(name, hidden_of)).mean) + " | "
                    : std::string()) +
          fmt(stats::summarize(values(name, height_of)).mean, 3) + " |\n";
  }
  std::map<std::string, std::string> group_of;
  for (const auto& run : runs)
    group_of[run.treatment] = run.group;
  md += comparison_table(
      order, group_of,
      [&](const std::string& name, int measure) {
        return values(name, measure == 0 ? +best_of : measure == 1 ? +links_of : +hidden_of);
      },
      networks);
  std::ofstream(StudyFiles(out_dir).comparison(), std::ios::binary) << md;
  return md;
}

}  // namespace sinew::master
