// sinew tails and sinew fins: the dissertation's analyses of finished runs
// (sections 5.3.7 and 4.3).

#include <filesystem>
#include <iostream>
#include <memory>

#include "app/Commands.hpp"
#include "sinew/master/analysis/FinAnalysis.hpp"
#include "sinew/master/analysis/TailAnalysis.hpp"

namespace sinew::app {
namespace {

namespace fs = std::filesystem;

struct TailsArgs {
  std::string dir, out;
  double top = 0.1;
};

int command_tails(const TailsArgs& a) {
  const auto rows = master::analyse_tails(a.dir, a.top);
  const fs::path csv = a.out.empty() ? fs::path(a.dir) / "tails.csv" : fs::path(a.out);
  master::write_tail_csv(csv, rows);
  std::cout << master::tail_summary(rows) << "\nwrote " << csv.string() << " (" << rows.size()
            << " individuals)\n";
  return 0;
}

struct FinsArgs {
  std::string dir, out;
  double amphibious = master::kDefaultAmphibiousShare;
};

int command_fins(const FinsArgs& a) {
  const auto rows = master::analyse_fins(a.dir);
  const fs::path csv = a.out.empty() ? fs::path(a.dir) / "fins.csv" : fs::path(a.out);
  master::write_fin_csv(csv, rows);
  std::cout << master::fin_summary(rows, a.amphibious) << "\nwrote " << csv.string() << " ("
            << rows.size() << " individuals)\n";
  return 0;
}

}  // namespace

void add_analysis_commands(CLI::App& app, Action& action) {
  auto t = std::make_shared<TailsArgs>();
  auto* tails = app.add_subcommand(
      "tails",
      "The hopper's tails, as the dissertation's section 5.3.7 analyses them: tail against leg "
      "frequency, tail mass share and moment of inertia in each run's final generation, the top "
      "fraction against the rest (docs/study-hopper.md)");
  tails
      ->add_option("dir", t->dir,
                   "A hopper run with a driven tail, or a directory of runs of one treatment "
                   "(e.g. STUDY/evolved-tail)")
      ->required();
  tails->add_option("-o,--out", t->out, "CSV file of every individual (default: DIR/tails.csv)");
  tails->add_option("--top", t->top,
                    "Fraction of the individuals, by fitness, that is the top (default 0.1)");
  tails->final_callback([&action, t] { action = [t] { return command_tails(*t); }; });

  auto f = std::make_shared<FinsArgs>();
  auto* fins = app.add_subcommand(
      "fins",
      "The amphibian's fins and strokes, as the dissertation's section 4.3 analyses them: each "
      "treatment's champions, water against land fins, the paired test of the water against the "
      "land frequency, and the water frequency's regression on fin area (docs/study-amphibian.md)");
  fins->add_option("dir", f->dir,
                   "An amphibian run, or a study directory holding its treatments' runs (e.g. "
                   "studies/amphibian-reduced)")
      ->required();
  fins->add_option("-o,--out", f->out,
                   "CSV file of every final individual (default: DIR/fins.csv)");
  fins->add_option("--amphibious", f->amphibious,
                   "Share of each reference (terr and aqua) a treatment 3 champion must reach to "
                   "count as amphibious in the second paired test (default 0.5)")
      ->check(CLI::Range(0.0, 1.0));
  fins->final_callback([&action, f] { action = [f] { return command_fins(*f); }; });
}

}  // namespace sinew::app
