#pragma once

// The analysis of the dissertation's section 5.3.7 for the hopper's tail
// treatments: in the final generation of each run, how the tail's
// oscillation frequency relates to the legs' (near a harmonic, or so slow
// the tail acts as a passively flexible joint), the tail's share of the
// total mass and its moment of inertia, for the top fraction of all those
// individuals against the rest (docs/study-hopper.md).

#include <filesystem>
#include <string>
#include <vector>

namespace sinew::master {

// One individual of a run's final generation.
struct TailRow {
  std::string run;  // the run directory, as found under the given one
  int generation = 0;
  int individual = 0;
  double fitness = 0.0;
  bool top = false;              // in the top fraction of all rows by fitness
  double leg_frequency = 0.0;    // Hz
  double tail_frequency = 0.0;   // Hz
  double ratio = 0.0;            // tail / leg frequency (0 if the legs do not move)
  std::string coupling;          // "0.5x", "1x", "2x", "slow" or "none"
  double tail_length = 0.0;      // body lengths
  double tail_length_m = 0.0;    // m
  double tail_mass_share = 0.0;  // of the whole animat's mass
  double tail_inertia = 0.0;     // kg m^2 about the tail's hinge
};

// Within kHarmonicTolerance (relative) of 0.5, 1 or 2 times the leg
// frequency is that harmonic; below kSlowRatio times it the tail is "slow"
// (the dissertation's passively flexible joint).
inline constexpr double kHarmonicTolerance = 0.1;
inline constexpr double kSlowRatio = 0.1;
std::string tail_coupling(double leg_frequency, double tail_frequency);

// The tail capsule's moment of inertia about its hinge, taken as a solid
// cylinder of the capsule's length and radius pivoting at one end:
// m (r^2 / 4 + l^2 / 3), kg m^2.
double tail_inertia(double mass, double length, double radius);

// Reads `dir` (one run, or a study: every run directory below it whose
// robot is the hopper with a driven tail, treatments 3 to 5) and returns the
// final generation of each from its checkpoint.pb, `top_fraction` of all of
// them (at least one) marked top. Throws ConfigError if `dir` holds no such
// run or a run of it another robot or treatment, sinew::Error if a run has
// no checkpoint yet or a damaged one.
std::vector<TailRow> analyse_tails(const std::filesystem::path& dir, double top_fraction);

// The rows as CSV (a header, then one line per row, full precision).
void write_tail_csv(const std::filesystem::path& file, const std::vector<TailRow>& rows);

// A Markdown summary: per group (top, rest) the count, how many tails sit
// near each harmonic or are slow, the tail mass share (median, and how many
// under 15% and 5%), the moment of inertia (median), the Wilcoxon p of
// top against rest for mass share and inertia, and Spearman's rank
// correlation of inertia with leg frequency.
std::string tail_summary(const std::vector<TailRow>& rows);

}  // namespace sinew::master
