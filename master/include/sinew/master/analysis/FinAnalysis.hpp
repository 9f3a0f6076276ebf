#pragma once

// The analysis of the dissertation's section 4.3 for the chapter 4
// amphibian: in the final generation of each run, the fins, bodies and
// strokes each treatment (land, water, both) evolved, and the tests the
// dissertation reports on them: water fins against land fins, the paired
// test of the water against the land frequency within treatment 3, the
// water frequency and fin area of treatment 2 against treatment 3, and the
// quadratic regression of the water frequency on the fin area (fig. 4.7)
// (docs/study-amphibian.md).

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "sinew/common/robots/Amphibian.hpp"

namespace sinew::master {

// One individual of a run's final generation.
struct FinRow {
  std::string run;     // the run directory, as found under the given one
  std::string medium;  // its treatment's scenario.medium: land, water or both
  int generation = 0;
  int individual = 0;
  double fitness = 0.0;
  bool champion = false;  // the fittest of its run's final generation (the first of equals)
  AmphibianGenes genes;
  // Treatment 3's champion: its land and water distances over the references
  // (the terr and aqua metrics of the run's best record, when that is this
  // genome, as it is under elitism); NaN otherwise.
  double terr = std::numeric_limits<double>::quiet_NaN();
  double aqua = std::numeric_limits<double>::quiet_NaN();
};

// A treatment 3 champion counts as amphibious when both its terr and its
// aqua reach this share of their references.
inline constexpr double kDefaultAmphibiousShare = 0.5;

// Reads `dir` (one run, or a study: every run directory below it, each
// the amphibian) and returns the final generation of each from its
// checkpoint.pb. Throws ConfigError if `dir` holds no run or a run of
// another robot, sinew::Error if a run has no checkpoint yet, a damaged one,
// or a genome that does not decode.
std::vector<FinRow> analyse_fins(const std::filesystem::path& dir);

// The rows as CSV (a header, then one line per row, full precision; lengths
// in metres, fin area in m^2, limits in degrees).
void write_fin_csv(const std::filesystem::path& file, const std::vector<FinRow>& rows);

// A Markdown summary of the runs' champions: per medium the mean (sd) of
// every gene and of the fin area, then each of section 4.3's findings
// beside the dissertation's figure, with its test; treatment 3's paired test
// once over all its runs and once over those whose champion is amphibious
// (terr and aqua at least `amphibious_share`). A finding whose treatments
// are missing says so.
std::string fin_summary(const std::vector<FinRow>& rows,
                        double amphibious_share = kDefaultAmphibiousShare);

}  // namespace sinew::master
