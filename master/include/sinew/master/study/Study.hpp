#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sinew/common/Config.hpp"
#include "sinew/v1/config.pb.h"

namespace sinew::master {

// One run of a study: a treatment's config with one replicate's seed.
struct StudyRun {
  std::string treatment;
  int replicate = 0;  // 0-based
  v1::ExperimentConfig config;
  std::filesystem::path dir;  // out_dir/treatment/seed_N
  // The sweep value of its treatment ("" without a sweep): treatments are
  // compared with those of the same value (chapter 8: the same joint count).
  std::string group;
};

// Changes to a plan from the command line, for a quick look.
struct StudyOverrides {
  int replicates = 0;                // > 0 replaces the plan's
  std::vector<ConfigOverride> sets;  // applied to every treatment, after its own
};

// Loads a plan file (v1::ExperimentPlan in YAML) and every run it names, in
// order: treatment by treatment (sweep values inside), replicate by
// replicate. Treatment configs are resolved relative to the plan file.
// Throws ConfigError naming the file and key if the plan or a config is
// wrong (unknown key, no treatments, a name used twice, ...), so a bad plan
// fails before any run starts.
std::vector<StudyRun> plan_study(const std::filesystem::path& plan_file,
                                 const StudyOverrides& overrides,
                                 const std::filesystem::path& out_dir, v1::ExperimentPlan* plan);

enum class RunState { kNew, kPartial, kDone, kShorter };
// Whether a study run's directory holds nothing yet, an unfinished run (it
// resumes from its checkpoint), a finished one, or a run of the same config
// with fewer generations (`sinew experiment -g N` with a larger N:
// extend_study_run makes it partial). Throws sinew::Error if it holds a run
// of another config (a changed plan or override), ConfigError if of more
// generations.
RunState run_state(const StudyRun& run);
// A kShorter run continued to run.config's generations, as `sinew run
// --resume DIR --generations N` continues one: its config.yaml rewritten.
void extend_study_run(const StudyRun& run);

// Refuses (ConfigError naming it) a study directory that exists, is not
// empty and holds no study: neither a plan.yaml nor any of `runs`' run
// directories. A study never writes beside a user's files.
void check_study_directory(const std::filesystem::path& dir, const std::vector<StudyRun>& runs);
// The plan as resolved (command-line overrides applied) into dir/plan.yaml:
// the record of what the study is, and the mark of a study directory.
void write_study_plan(const std::filesystem::path& dir, const v1::ExperimentPlan& plan);

// Reads every finished run's generations.csv (runs not finished are left
// out) and writes, into out_dir:
//   summary.csv    one row per run: treatment, replicate, seed, best fitness,
//                  its generation, champion connections and hidden nodes,
//                  mean torso height, last generation's mean fitness
//   curves.csv     per treatment and generation: mean of the replicates'
//                  best and mean fitness, with 95% confidence half-widths
//   comparison.md  per treatment summaries and pairwise Wilcoxon rank-sum
//                  p-values of best fitness, connections, hidden nodes,
//                  between treatments of the same sweep value (all pairs
//                  without a sweep), Holm-adjusted per column; "n/a" where a
//                  treatment has fewer than 2 finished runs, and the
//                  smallest p the test can reach with the runs there are
// Returns the comparison text.
std::string write_study_summary(const std::filesystem::path& out_dir,
                                const std::vector<StudyRun>& runs);

}  // namespace sinew::master
