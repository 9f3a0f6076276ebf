#include "sinew/master/analysis/FinAnalysis.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "sinew/common/Error.hpp"
#include "sinew/master/run/Csv.hpp"
#include "sinew/master/run/Run.hpp"
#include "sinew/master/run/RunDirectory.hpp"
#include "sinew/master/stats/Stats.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;

const char* kFinHeader =
    "run,medium,generation,individual,fitness,champion,fin_height_m,fin_width_m,fin_area_m2,"
    "body_width_m,arm_width_m,fin_friction,land_frequency_hz,land_high_deg,land_low_deg,"
    "water_frequency_hz,water_high_deg,water_low_deg,terr,aqua";

std::string medium_name(v1::ScenarioConfig::Medium medium) {
  std::string name = v1::ScenarioConfig::Medium_Name(medium);
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return name;
}

double fin_area(const AmphibianGenes& g) {
  return g.fin_height * g.fin_width;
}

// A treatment 3 champion's terr and aqua, from the run's best record when
// that record is the champion's genome (under elitism it is).
void add_references(const v1::RunCheckpoint& checkpoint, FinRow& champion) {
  if (!checkpoint.has_best())
    return;
  const auto& best = checkpoint.best();
  const auto& genes = checkpoint.population(champion.individual).genes();
  if (!std::equal(best.genome().genes().begin(), best.genome().genes().end(), genes.begin(),
                  genes.end()))
    return;
  for (const auto& m : best.metrics()) {
    if (m.name() == "terr")
      champion.terr = m.value();
    if (m.name() == "aqua")
      champion.aqua = m.value();
  }
}

// One run's final generation, from its checkpoint, its fittest marked.
void add_run(const fs::path& run, const std::string& name, std::vector<FinRow>& rows) {
  const v1::ExperimentConfig config = load_run_config(run);
  if (!config.scenario().robot().has_amphibian())
    throw ConfigError(run.string() + ": not an amphibian run (scenario.robot.amphibian)");
  const v1::RunCheckpoint checkpoint = read_final_generation(run);
  const std::size_t first = rows.size();
  for (int i = 0; i < checkpoint.population_size(); ++i) {
    const auto& genes = checkpoint.population(i).genes();
    FinRow r;
    std::string error;
    if (!decode_amphibian(config.scenario().robot().amphibian(),
                          {genes.data(), static_cast<std::size_t>(genes.size())}, r.genes, error)) {
      throw Error(run.string() + "/checkpoint.pb: individual " + std::to_string(i) + ": " + error);
    }
    r.run = name;
    r.medium = medium_name(config.scenario().medium());
    r.generation = static_cast<int>(checkpoint.generation());
    r.individual = i;
    r.fitness = i < checkpoint.fitness_size() ? checkpoint.fitness(i) : 0.0;
    rows.push_back(r);
  }
  if (rows.size() == first)
    throw Error(run.string() + "/checkpoint.pb: holds no individual");
  const auto best =
      std::max_element(rows.begin() + static_cast<std::ptrdiff_t>(first), rows.end(),
                       [](const FinRow& a, const FinRow& b) { return a.fitness < b.fitness; });
  best->champion = true;
  if (config.scenario().medium() == v1::ScenarioConfig::BOTH)
    add_references(checkpoint, *best);
}

// A p-value as a reader scans it: "p = " and 3 significant digits, or
// "p < 1e-16".
std::string p_text(double p) {
  return p < 1e-16 ? "p < 1e-16" : fmt::format("p = {:.3g}", p);
}

std::string fixed(double v, int digits) {
  return fmt::format("{:.{}f}", v, digits);
}

std::string mean_sd(const std::vector<double>& v, int digits) {
  if (v.empty())
    return "";
  const stats::Summary s = stats::summarize(v);
  return fixed(s.mean, digits) + " (" + fixed(s.sd, digits) + ")";
}

std::string mean_of(const std::vector<double>& v, int digits) {
  return v.empty() ? "" : fixed(stats::summarize(v).mean, digits);
}

// A gene (or quantity) of the champions of one medium, in display units.
using Quantity = std::function<double(const AmphibianGenes&)>;

std::vector<double> champions_of(const std::vector<FinRow>& rows, const std::string& medium,
                                 const Quantity& q) {
  std::vector<double> v;
  for (const FinRow& r : rows) {
    if (r.champion && r.medium == medium)
      v.push_back(q(r.genes));
  }
  return v;
}

double cm(double m) {
  return 100.0 * m;
}

const Quantity kFinHeightCm = [](const AmphibianGenes& g) { return cm(g.fin_height); };
const Quantity kFinAreaCm2 = [](const AmphibianGenes& g) { return 1e4 * fin_area(g); };
const Quantity kBodyWidthCm = [](const AmphibianGenes& g) { return cm(g.body_width); };
const Quantity kWaterHz = [](const AmphibianGenes& g) { return g.water.frequency; };
const Quantity kLandHz = [](const AmphibianGenes& g) { return g.land.frequency; };

// A line of the champions' table; `controller` says which media have it
// (a land controller: land and both; a water one: water and both).
struct TableLine {
  const char* label;
  Quantity quantity;
  int digits;
  const char* controller = nullptr;  // "land", "water", or nullptr: every medium
};

// The per-medium table of the champions' genes.
void gene_table(std::ostringstream& s, const std::vector<FinRow>& rows) {
  const std::vector<std::string> media{"land", "water", "both"};
  const std::vector<TableLine> lines{
      {"fin height (cm)", kFinHeightCm, 2},
      {"fin width (cm)", [](const AmphibianGenes& g) { return cm(g.fin_width); }, 2},
      {"fin area (cm^2)", kFinAreaCm2, 2},
      {"body width (cm)", kBodyWidthCm, 2},
      {"arm width (cm)", [](const AmphibianGenes& g) { return cm(g.arm_width); }, 2},
      {"fin friction", [](const AmphibianGenes& g) { return g.fin_friction; }, 2},
      {"land frequency (Hz)", kLandHz, 2, "land"},
      {"land stroke, high - low (deg)",
       [](const AmphibianGenes& g) { return g.land.high_deg - g.land.low_deg; }, 0, "land"},
      {"water frequency (Hz)", kWaterHz, 2, "water"},
      {"water stroke, high - low (deg)",
       [](const AmphibianGenes& g) { return g.water.high_deg - g.water.low_deg; }, 0, "water"},
  };
  s << "| champions' mean (sd) | land | water | both |\n| --- | --- | --- | --- |\n| runs |";
  for (const auto& m : media)
    s << ' ' << std::count_if(rows.begin(), rows.end(), [&](const FinRow& r) {
      return r.champion && r.medium == m;
    }) << " |";
  s << '\n';
  for (const TableLine& line : lines) {
    s << "| " << line.label << " |";
    for (const auto& m : media) {
      const bool has = !line.controller || m == line.controller || m == "both";
      s << ' ' << (has ? mean_sd(champions_of(rows, m, line.quantity), line.digits) : "") << " |";
    }
    s << '\n';
  }
}

// "needs at least N ... runs" naming the media with fewer champions than
// `least`, or "" if both have enough.
std::string missing(const std::vector<double>& a, const char* an, const std::vector<double>& b,
                    const char* bn, std::size_t least) {
  std::string m;
  if (a.size() < least)
    m += an;
  if (b.size() < least)
    m += std::string(m.empty() ? "" : " and ") + bn;
  return m.empty() ? "" : "needs at least " + std::to_string(least) + " " + m + " runs";
}

// A finding on one quantity of two media's champions, by the rank-sum test;
// with `share`, the first's mean as a percentage of the second's leads.
void rank_sum_finding(std::ostringstream& s, const std::vector<FinRow>& rows, const char* label,
                      const char* dissertation, const Quantity& q, const char* a, const char* b,
                      const char* unit, bool share = false) {
  const auto x = champions_of(rows, a, q), y = champions_of(rows, b, q);
  s << "| " << label << " | " << dissertation << " | ";
  if (const auto m = missing(x, a, y, b, 1); !m.empty()) {
    s << m << " | |\n";
    return;
  }
  if (share)
    s << std::lround(100 * stats::summarize(x).mean / stats::summarize(y).mean) << "% (";
  s << mean_of(x, 2) << " against " << mean_of(y, 2) << ' ' << unit << (share ? ")" : "")
    << " | rank-sum " << p_text(stats::rank_sum_p(x, y)) << " |\n";
}

// Treatment 3's paired test of the water against the land frequency over
// its champions that pass `keep` (all if null).
void paired_finding(std::ostringstream& s, const std::vector<FinRow>& rows, const char* label,
                    const std::function<bool(const FinRow&)>& keep) {
  std::vector<double> water, land;
  int runs = 0;
  for (const FinRow& r : rows) {
    if (r.champion && r.medium == "both") {
      ++runs;
      if (!keep || keep(r)) {
        water.push_back(r.genes.water.frequency);
        land.push_back(r.genes.land.frequency);
      }
    }
  }
  s << "| " << label << " | 0.6 against about 1 Hz, paired t-test p < 0.001 | ";
  if (keep)
    s << water.size() << " of " << runs << " runs: ";
  if (water.size() < 2) {
    s << (keep ? "needs at least 2 such runs" : "needs at least 2 both runs") << " | |\n";
    return;
  }
  const stats::PairedT t = stats::paired_t(water, land);
  s << mean_of(water, 2) << " against " << mean_of(land, 2) << " Hz | paired t(" << t.df
    << ") = " << fixed(t.t, 2) << ", " << p_text(t.p) << "; signed-rank "
    << p_text(stats::signed_rank_p(water, land)) << " |\n";
}

// Section 4.3's findings, each beside the dissertation's figure.
void findings(std::ostringstream& s, const std::vector<FinRow>& rows, double amphibious_share) {
  s << "| section 4.3 | dissertation | here | test |\n| --- | --- | --- | --- |\n";
  rank_sum_finding(s, rows, "water fins' height, share of land fins'", "29%", kFinHeightCm, "water",
                   "land", "cm", true);
  rank_sum_finding(s, rows, "water bodies against land bodies",
                   "water narrower, near the 4.5 cm least", kBodyWidthCm, "water", "land", "cm");

  paired_finding(s, rows, "treatment 3, water against land frequency", nullptr);
  paired_finding(
      s, rows,
      ("treatment 3's amphibious runs (terr and aqua at least " + fixed(amphibious_share, 2) +
       "), water against land frequency")
          .c_str(),
      [&](const FinRow& r) { return r.terr >= amphibious_share && r.aqua >= amphibious_share; });
  rank_sum_finding(s, rows, "water frequency, treatment 2 against 3",
                   "0.89 Hz (treatment 2's best) against 0.6; distributions differ, p < 0.001",
                   kWaterHz, "water", "both", "Hz");
  rank_sum_finding(s, rows, "fin area, treatment 2 against 3", "differ, p < 0.001", kFinAreaCm2,
                   "water", "both", "cm^2");

  // Fig. 4.7: the water frequency on the fin area, over treatments 2 and 3.
  const auto regression = [&](const char* label, bool champions_only) {
    std::vector<double> area, hz;
    for (const FinRow& r : rows) {
      if ((r.champion || !champions_only) && (r.medium == "water" || r.medium == "both")) {
        area.push_back(kFinAreaCm2(r.genes));
        hz.push_back(r.genes.water.frequency);
      }
    }
    const stats::QuadraticFit fit = stats::quadratic_fit(area, hz);
    s << "| water frequency on fin area A (cm^2), quadratic, " << label
      << " | R^2 = 0.90, p < 2e-16; larger fins slower | ";
    if (!fit.fitted) {
      s << "cannot be fitted (" << fit.n << " points; needs 4, with 3 distinct areas) | |\n";
      return;
    }
    s << "f = " << fixed(fit.c0, 3) << (fit.c1 < 0 ? " - " : " + ") << fixed(std::abs(fit.c1), 4)
      << " A" << (fit.c2 < 0 ? " - " : " + ") << fixed(std::abs(fit.c2), 5)
      << " A^2, R^2 = " << fixed(fit.r2, 2) << " (" << fit.n << " points) | F(2, " << fit.n - 3
      << ") = " << fixed(fit.f, 1) << ", " << p_text(fit.p) << " |\n";
  };
  regression("treatments 2 and 3, champions", true);
  regression("treatments 2 and 3, every final individual", false);
}

}  // namespace

std::vector<FinRow> analyse_fins(const fs::path& dir) {
  std::vector<FinRow> rows;
  for (const fs::path& run : find_runs(dir)) {
    const fs::path rel = run == dir ? run.filename() : fs::relative(run, dir);
    add_run(run, rel.generic_string(), rows);
  }
  return rows;
}

void write_fin_csv(const fs::path& file, const std::vector<FinRow>& rows) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out)
    throw ConfigError(file.string() + ": cannot write the CSV file");
  out << kFinHeader << "\n";
  for (const FinRow& r : rows) {
    const AmphibianGenes& g = r.genes;
    out << r.run << ',' << r.medium << ',' << r.generation << ',' << r.individual << ','
        << csv_number(r.fitness) << ',' << (r.champion ? 1 : 0);
    for (double v : {g.fin_height, g.fin_width, fin_area(g), g.body_width, g.arm_width,
                     g.fin_friction, g.land.frequency, g.land.high_deg, g.land.low_deg,
                     g.water.frequency, g.water.high_deg, g.water.low_deg})
      out << ',' << csv_number(v);
    for (double v : {r.terr, r.aqua})
      out << ',' << (std::isnan(v) ? "" : csv_number(v));
    out << "\n";
  }
  if (!out.flush())
    throw Error(file.string() + ": write failed");
}

std::string fin_summary(const std::vector<FinRow>& rows, double amphibious_share) {
  if (!(amphibious_share >= 0 && amphibious_share <= 1))
    throw ConfigError("--amphibious: must be within [0, 1], a share of each reference");
  std::ostringstream s;
  gene_table(s, rows);
  s << '\n';
  findings(s, rows, amphibious_share);
  return s.str();
}

}  // namespace sinew::master
