#include "sinew/master/analysis/TailAnalysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>

#include "sinew/common/Error.hpp"
#include "sinew/common/robots/Hopper.hpp"
#include "sinew/master/run/Csv.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/master/stats/Stats.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

const char* kTailHeader =
    "run,generation,individual,fitness,top,leg_frequency_hz,tail_frequency_hz,frequency_ratio,"
    "coupling,tail_length_body_lengths,tail_length_m,tail_mass_share,tail_inertia_kg_m2";

// The hopper's config of a run with a driven tail, or ConfigError naming it.
const v1::HopperConfig& driven_tail_hopper(const v1::ExperimentConfig& config,
                                           const fs::path& run) {
  const auto& robot = config.scenario().robot();
  if (!robot.has_hopper())
    throw ConfigError(run.string() + ": not a hopper run (scenario.robot.hopper)");
  const auto t = robot.hopper().treatment();
  if (t == v1::HopperConfig::NO_TAIL || t == v1::HopperConfig::FIXED_TAIL) {
    throw ConfigError(run.string() + ": treatment " + v1::HopperConfig::Treatment_Name(t) +
                      " has no driven tail; the analysis needs actuated_tail, ghost_tail or "
                      "evolved_tail");
  }
  return robot.hopper();
}

// One run's final generation, from its checkpoint.
void add_run(const fs::path& run, const v1::ExperimentConfig& config, const std::string& name,
             std::vector<TailRow>& rows) {
  const v1::HopperConfig& hopper = driven_tail_hopper(config, run);
  const v1::RunCheckpoint checkpoint = read_final_generation(run);
  const auto& sine = config.scenario().controller().sinusoid();
  for (int i = 0; i < checkpoint.population_size(); ++i) {
    const auto& genes = checkpoint.population(i).genes();
    HopperGenes g;
    std::string error;
    if (!decode_hopper(hopper, sine, {genes.data(), static_cast<std::size_t>(genes.size())}, g,
                       error)) {
      throw Error(run.string() + "/checkpoint.pb: individual " + std::to_string(i) + ": " + error);
    }
    TailRow r;
    r.run = name;
    r.generation = static_cast<int>(checkpoint.generation());
    r.individual = i;
    r.fitness = i < checkpoint.fitness_size() ? checkpoint.fitness(i) : 0.0;
    r.leg_frequency = g.leg_frequency;
    r.tail_frequency = g.tail_frequency;
    r.ratio = g.leg_frequency > 0 ? g.tail_frequency / g.leg_frequency : 0.0;
    r.coupling = tail_coupling(g.leg_frequency, g.tail_frequency);
    r.tail_length = g.tail_length;
    r.tail_length_m = g.tail_length * hopper.body_length();
    r.tail_mass_share = g.tail_mass / (1.0 + g.tail_mass);
    r.tail_inertia =
        tail_inertia(g.tail_mass * hopper.body_mass(), r.tail_length_m, hopper.tail_radius());
    rows.push_back(r);
  }
}

// Marks the best `fraction` of rows (at least one) as top, by fitness, ties
// in row order.
void mark_top(std::vector<TailRow>& rows, double fraction) {
  std::vector<std::size_t> order(rows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return rows[a].fitness > rows[b].fitness; });
  const auto n = static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(rows.size())));
  for (std::size_t k = 0; k < std::max<std::size_t>(n, 1) && k < order.size(); ++k)
    rows[order[k]].top = true;
}

std::string percent(int count, int of) {
  std::ostringstream s;
  s << count << " (" << (of > 0 ? std::lround(100.0 * count / of) : 0) << "%)";
  return s.str();
}

std::string fixed(double v, int digits) {
  return fmt::format("{:.{}f}", v, digits);
}

struct Group {
  std::vector<double> mass_share, inertia, leg_frequency;
  std::map<std::string, int> coupling;
};

}  // namespace

std::string tail_coupling(double leg_frequency, double tail_frequency) {
  if (!(leg_frequency > 0))
    return "none";
  const double r = tail_frequency / leg_frequency;
  if (r < kSlowRatio)
    return "slow";
  for (const auto& [h, name] : {std::pair{0.5, "0.5x"}, {1.0, "1x"}, {2.0, "2x"}}) {
    if (std::abs(r / h - 1.0) <= kHarmonicTolerance)
      return name;
  }
  return "none";
}

double tail_inertia(double mass, double length, double radius) {
  return mass * (radius * radius / 4.0 + length * length / 3.0);
}

std::vector<TailRow> analyse_tails(const fs::path& dir, double top_fraction) {
  if (!(top_fraction > 0 && top_fraction <= 1))
    throw ConfigError("--top: must be within (0, 1], e.g. 0.1 for the top 10%");
  std::vector<TailRow> rows;
  std::string treatment;
  for (const fs::path& run : find_runs(dir)) {
    const v1::ExperimentConfig config = load_run_config(run);
    const auto t = config.scenario().robot().hopper().treatment();
    const std::string name = v1::HopperConfig::Treatment_Name(t);
    if (!treatment.empty() && name != treatment) {
      throw ConfigError(dir.string() + ": runs of two treatments (" + treatment + " and " + name +
                        " in " + run.string() + "); give one treatment's directory");
    }
    treatment = name;
    const fs::path rel = run == dir ? run.filename() : fs::relative(run, dir);
    add_run(run, config, rel.generic_string(), rows);
  }
  mark_top(rows, top_fraction);
  return rows;
}

void write_tail_csv(const fs::path& file, const std::vector<TailRow>& rows) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out)
    throw ConfigError(file.string() + ": cannot write the CSV file");
  out << kTailHeader << "\n";
  for (const TailRow& r : rows) {
    out << r.run << ',' << r.generation << ',' << r.individual << ',' << csv_number(r.fitness)
        << ',' << (r.top ? 1 : 0) << ',' << csv_number(r.leg_frequency) << ','
        << csv_number(r.tail_frequency) << ',' << csv_number(r.ratio) << ',' << r.coupling << ','
        << csv_number(r.tail_length) << ',' << csv_number(r.tail_length_m) << ','
        << csv_number(r.tail_mass_share) << ',' << csv_number(r.tail_inertia) << "\n";
  }
  if (!out.flush())
    throw Error(file.string() + ": write failed");
}

std::string tail_summary(const std::vector<TailRow>& rows) {
  Group top, rest;
  for (const TailRow& r : rows) {
    Group& g = r.top ? top : rest;
    g.mass_share.push_back(r.tail_mass_share);
    g.inertia.push_back(r.tail_inertia);
    g.leg_frequency.push_back(r.leg_frequency);
    ++g.coupling[r.coupling];
  }
  std::ostringstream s;
  s << "| | top | rest |\n| --- | --- | --- |\n";
  const int nt = static_cast<int>(top.inertia.size()), nr = static_cast<int>(rest.inertia.size());
  s << "| individuals | " << nt << " | " << nr << " |\n";
  for (const char* c : {"0.5x", "1x", "2x", "slow", "none"}) {
    s << "| tail frequency "
      << (std::string(c) == "slow"   ? "slow (passively flexible)"
          : std::string(c) == "none" ? "at no harmonic"
                                     : std::string("near ") + c + " legs")
      << " | " << percent(top.coupling[c], nt) << " | " << percent(rest.coupling[c], nr) << " |\n";
  }
  const auto under = [](const std::vector<double>& v, double limit) {
    return static_cast<int>(std::count_if(v.begin(), v.end(), [&](double x) { return x < limit; }));
  };
  s << "| tail mass share, median | " << fixed(stats::summarize(top.mass_share).median, 3) << " | "
    << fixed(stats::summarize(rest.mass_share).median, 3) << " |\n";
  s << "| tail mass share under 15% | " << percent(under(top.mass_share, 0.15), nt) << " | "
    << percent(under(rest.mass_share, 0.15), nr) << " |\n";
  s << "| tail mass share under 5% | " << percent(under(top.mass_share, 0.05), nt) << " | "
    << percent(under(rest.mass_share, 0.05), nr) << " |\n";
  s << "| tail moment of inertia, median (kg m^2) | "
    << fmt::format("{:.2e}", stats::summarize(top.inertia).median) << " | "
    << fmt::format("{:.2e}", stats::summarize(rest.inertia).median) << " |\n";
  s << "| Spearman's rho, inertia against leg frequency | "
    << fixed(stats::spearman(top.inertia, top.leg_frequency), 2) << " | "
    << fixed(stats::spearman(rest.inertia, rest.leg_frequency), 2) << " |\n\n";
  s << "Wilcoxon rank-sum p, top against rest: tail mass share "
    << fixed(stats::rank_sum_p(top.mass_share, rest.mass_share), 4) << ", moment of inertia "
    << fixed(stats::rank_sum_p(top.inertia, rest.inertia), 4) << ".\n";
  return s.str();
}

}  // namespace sinew::master
