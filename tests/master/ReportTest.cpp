// sinew report: the page's data and tables from run and study directories,
// and the files it refuses. The browser test (tests/report/) checks what a
// browser draws from them.

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "sinew/common/Error.hpp"
#include "sinew/master/report/Report.hpp"
#include "sinew/v1/replay.pb.h"
#include "sinew/v1/wire.pb.h"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string read(const fs::path& file) {
  return test::read_file(file);
}

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

// The page's embedded data (the JSON the template's script reads).
Json page_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"sinew-data\">";
  const auto from = html.find(open);
  EXPECT_NE(from, std::string::npos);
  const auto begin = from + open.size();
  return Json::parse(html.substr(begin, html.find("</script>", begin) - begin));
}

std::set<std::string> chart_ids(const Json& data) {
  std::set<std::string> ids;
  for (const auto& s : data["sections"])
    for (const auto& c : s["charts"])
      ids.insert(c["id"].get<std::string>());
  return ids;
}

const char* kGenerationsHeader =
    "generation,evaluations,best_fitness,mean_fitness,median_fitness,worst_fitness,"
    "best_individual,best_distance,best_mean_torso_height,mean_torso_height,unstable,invalid,"
    "failed,best_connections,best_hidden_nodes,species,solved\n";

void write_champion(const fs::path& file, const v1::Genome& genome) {
  v1::ChampionRecord r;
  r.set_generation(1);
  r.set_fitness(2.5);
  *r.mutable_genome() = genome;
  auto* m = r.add_metrics();
  m->set_name("distance");
  m->set_value(2.5);
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(r, &json).ok());
  write(file, json);
}

// A GA run of the default DMM quadruped: 8 groups of 4 nodes.
fs::path dmm_run(const std::string& name) {
  const fs::path dir = test::scratch_dir(name);
  write(dir / "config.yaml", "name: t\ngenerations: 3\n");
  write(dir / "generations.csv", std::string(kGenerationsHeader) +
                                     "0,10,1.5,0.5,0.4,0,3,1.5,0.2,0.18,1,0,0,0,0,0,0\n" +
                                     "1,10,2.5,0.9,0.8,0,1,2.5,0.21,0.19,0,0,0,0,0,0,0\n");
  write(dir / "timings.csv",
        "generation,wall_seconds,evaluations_per_second,workers,elapsed_seconds,master_seconds\n"
        "0,1.0,10,2,1.0,0.01\n1,1.1,9.1,2,2.1,0.01\n");
  v1::Genome g;
  for (int i = 0; i < 8 * 4; ++i) {
    for (const double v : {0.1, 0.2, 0.5, 0.25 * i})
      g.add_genes(v);
  }
  write_champion(dir / "champions" / "best.json", g);
  return dir;
}

TEST(Report, RunPageHoldsItsGenerationsAndTheMuscleGroups) {
  const fs::path dir = dmm_run("report-dmm-run");
  const auto r = write_report(dir, {});
  EXPECT_EQ(r.kind, "run");
  EXPECT_EQ(r.file, dir / "report.html");
  const std::string html = read(r.file);
  EXPECT_NE(html.find("vegaEmbed"), std::string::npos);  // the libraries are inline
  EXPECT_EQ(html.find("sourceMappingURL"), std::string::npos);
  const Json data = page_data(html);
  EXPECT_EQ(chart_ids(data), (std::set<std::string>{"fitness", "outcomes", "height", "muscles",
                                                    "muscle_curves", "throughput"}));
  EXPECT_EQ(r.charts, 6);
  ASSERT_EQ(data["datasets"]["generations"].size(), 2u);
  EXPECT_EQ(data["datasets"]["generations"][1]["best_fitness"], 2.5);
  EXPECT_EQ(data["datasets"]["timings"][0]["workers"], 2);
  int nodes = 0;
  std::set<int> groups;
  for (const auto& p : data["datasets"]["muscle_nodes"]) {
    if (p["kind"] == "node") {
      ++nodes;
      groups.insert(p["group"].get<int>());
      EXPECT_NEAR(p["sigma"].get<double>(), std::sqrt(0.2), 1e-12);
    }
  }
  EXPECT_EQ(nodes, 32);
  EXPECT_EQ(groups.size(), 8u);
}

// A recording as sinew-eval --record writes it: a torso and a foot on a
// hinge, 5 samples 0.1 s apart; the foot down in samples 1, 2 and 4.
v1::Recording recording(std::uint32_t generation, double fitness) {
  v1::Recording r;
  r.set_format("sinew recording 1");
  r.set_generation(generation);
  r.set_fitness_checked(true);
  r.mutable_result()->set_fitness(fitness);
  r.set_sample_period(0.1);
  r.set_duration(0.4);
  r.add_bodies()->set_name("torso");
  v1::Body* foot = r.add_bodies();
  foot->set_name("foot");
  foot->set_touch_sensor(true);
  r.add_axes("knee");
  const int down[] = {0, 1, 1, 0, 1};
  for (int k = 0; k < 5; ++k) {
    r.add_time(0.1 * k);
    for (int b = 0; b < 2; ++b) {
      for (const double v : {0.5 * k, -0.25 * k, 0.2, 1.0, 0.0, 0.0, 0.0})
        r.add_poses(v);
      r.add_ground(b == 1 ? down[k] : 0);
    }
    r.add_angles(0.1 * k);
  }
  return r;
}

void write_recording(const fs::path& file, const v1::Recording& r) {
  std::string json;
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(r, &json, opts).ok());
  write(file, json);
}

const Json* section(const Json& data, const std::string& id) {
  for (const auto& s : data["sections"]) {
    if (s["id"] == id)
      return &s;
  }
  return nullptr;
}

TEST(Report, RunPageDrawsTheChampionsGaitFromItsRecording) {
  const fs::path dir = dmm_run("report-gait");
  // Without a recording: how to make one.
  Json data = page_data(read(write_report(dir, {}).file));
  ASSERT_NE(section(data, "gait"), nullptr);
  EXPECT_NE((*section(data, "gait"))["text"].get<std::string>().find("--replay"),
            std::string::npos);
  EXPECT_EQ(chart_ids(data).count("gait_angles"), 0u);

  write_recording(dir / "replay.json", recording(1, 2.5));  // best.json's champion
  write(dir / "replay.html", "<html></html>");
  const auto r = write_report(dir, {});
  data = page_data(read(r.file));
  EXPECT_EQ(r.charts, 9);
  EXPECT_EQ(chart_ids(data).count("gait_footfall"), 1u);
  const Json& sets = data["datasets"];
  ASSERT_EQ(sets["gait_angles"].size(), 5u);
  EXPECT_NEAR(sets["gait_angles"][1]["angle"].get<double>(), 0.1 * 180 / M_PI, 1e-9);
  ASSERT_EQ(sets["gait_footfall"].size(), 2u);  // samples 1-2 and 4
  EXPECT_EQ(sets["gait_footfall"][0]["body"], "foot");
  EXPECT_DOUBLE_EQ(sets["gait_footfall"][0]["start"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(sets["gait_footfall"][0]["end"].get<double>(), 0.3);
  EXPECT_DOUBLE_EQ(sets["gait_footfall"][1]["end"].get<double>(), 0.4);  // not past the end
  ASSERT_EQ(sets["gait_path"].size(), 5u);
  EXPECT_DOUBLE_EQ(sets["gait_path"][4]["x"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(sets["gait_path"][4]["y"].get<double>(), -1.0);
  EXPECT_NE((*section(data, "gait"))["html"].get<std::string>().find("href=\"replay.html\""),
            std::string::npos);
  // Written elsewhere, the link still finds the replay.
  fs::create_directories(dir / "sub");
  data = page_data(read(write_report(dir, dir / "sub" / "r.html").file));
  EXPECT_NE((*section(data, "gait"))["html"].get<std::string>().find("href=\"../replay.html\""),
            std::string::npos);

  // The recording of another champion (the run went on) is not drawn.
  write_recording(dir / "replay.json", recording(0, 1.5));
  data = page_data(read(write_report(dir, {}).file));
  EXPECT_EQ(chart_ids(data).count("gait_angles"), 0u);
  EXPECT_NE((*section(data, "gait"))["text"].get<std::string>().find("records generation 0"),
            std::string::npos);
  // Nor one whose fitness differs by a bit.
  write_recording(dir / "replay.json", recording(1, std::nextafter(2.5, 3.0)));
  EXPECT_EQ(chart_ids(page_data(read(write_report(dir, {}).file))).count("gait_angles"), 0u);
  // A broken one is an error naming it.
  write(dir / "replay.json", "{\"format\": \"sinew recording 1\", \"time\": [0]}");
  try {
    write_report(dir, {});
    ADD_FAILURE() << "a recording without its bodies was drawn";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("replay.json"), std::string::npos) << e.what();
  }
}

TEST(Report, RunWithNoGenerationYetHasNoEmptyCharts) {
  const fs::path dir = dmm_run("report-no-generation");
  write(dir / "generations.csv", kGenerationsHeader);
  fs::remove(dir / "champions" / "best.json");
  const auto r = write_report(dir, {});
  EXPECT_EQ(r.charts, 0);
  EXPECT_NE(read(r.file).find("No generation is recorded yet"), std::string::npos);
}

TEST(Report, NetworkDrawingKeepsRecurrentLinksAndLeavesOutDisabledOnes) {
  const fs::path dir = test::scratch_dir("report-neat-run");
  write(dir / "config.yaml",
        "name: t\ngenerations: 2\nneat: {population: 10}\n"
        "scenario: {task: {kind: xor}}\n");
  write(dir / "generations.csv",
        std::string(kGenerationsHeader) + "0,10,1.5,0.5,0.4,0,3,0,0,0,0,0,0,3,1,2,0\n");
  // Inputs 0, 1; bias 2; output 3; hidden 4 and 5 (5 deeper than 4).
  v1::Genome g;
  auto* n = g.mutable_neat();
  n->set_inputs(2);
  n->set_outputs(1);
  const v1::NeatNeuronGene::Type types[] = {v1::NeatNeuronGene::INPUT,  v1::NeatNeuronGene::INPUT,
                                            v1::NeatNeuronGene::BIAS,   v1::NeatNeuronGene::OUTPUT,
                                            v1::NeatNeuronGene::HIDDEN, v1::NeatNeuronGene::HIDDEN};
  for (std::uint32_t id = 0; id < 6; ++id) {
    auto* neuron = n->add_neurons();
    neuron->set_id(id);
    neuron->set_type(types[id]);
  }
  struct L {
    std::uint32_t from, to;
    double w;
    bool recurrent, enabled;
  };
  for (const L& l :
       {L{0, 4, 1.0, false, true}, L{4, 5, -2.0, false, true}, L{5, 3, 0.5, false, true},
        L{3, 4, 0.3, true, true}, L{5, 5, 0.7, true, true}, L{1, 3, 0.9, false, false}}) {
    auto* link = n->add_links();
    link->set_from(l.from);
    link->set_to(l.to);
    link->set_weight(l.w);
    link->set_recurrent(l.recurrent);
    link->set_enabled(l.enabled);
  }
  write_champion(dir / "champions" / "best.json", g);
  const Json data = page_data(read(write_report(dir, dir / "page.html").file));
  EXPECT_EQ(chart_ids(data),
            (std::set<std::string>{"fitness", "outcomes", "species", "network_size", "network"}));
  std::map<int, double> x;
  for (const auto& node : data["datasets"]["network_nodes"])
    x[node["id"].get<int>()] = node["x"].get<double>();
  ASSERT_EQ(x.size(), 6u);
  EXPECT_EQ(x[0], 0.0);
  EXPECT_EQ(x[2], 0.0);
  EXPECT_EQ(x[3], 1.0);
  EXPECT_GT(x[4], 0.0);
  EXPECT_GT(x[5], x[4]);  // by depth, not fooled by the recurrent 3 -> 4
  EXPECT_LT(x[5], 1.0);
  std::map<int, std::string> kind;
  for (const auto& p : data["datasets"]["network_edges"])
    kind[p["link"].get<int>()] = p["kind"].get<std::string>();
  ASSERT_EQ(kind.size(), 5u);  // the disabled 1 -> 3 is not drawn
  EXPECT_EQ(kind[3], "recurrent");
  EXPECT_EQ(kind[4], "self-loop");
  EXPECT_EQ(kind[0], "forward");
}

fs::path study(const std::string& name, const std::vector<std::string>& treatments) {
  const fs::path dir = test::scratch_dir(name);
  std::string summary =
      "treatment,replicate,seed,best_fitness,best_generation,best_connections,best_hidden_nodes,"
      "best_mean_torso_height,last_mean_fitness,generations\n";
  std::string curves =
      "treatment,generation,replicates,best_fitness_mean,best_fitness_ci95,mean_fitness_mean,"
      "mean_fitness_ci95\n";
  for (std::size_t t = 0; t < treatments.size(); ++t) {
    for (int r = 0; r < 4; ++r) {
      summary += treatments[t] + "," + std::to_string(r) + "," + std::to_string(r + 1) + "," +
                 std::to_string(t * 10 + r) + ",1," + std::to_string(5 + t) + ",1,0.2,1,2\n";
    }
    for (int g = 0; g < 2; ++g)
      curves += treatments[t] + "," + std::to_string(g) + ",4,1,0.1,0.5,0.05\n";
  }
  write(dir / "summary.csv", summary);
  write(dir / "curves.csv", curves);
  return dir;
}

TEST(Report, StudyPageTestsEveryPairWithHolmsCorrection) {
  const fs::path dir = study("report-study", {"dmm", "ann", "ic"});
  const auto r = write_report(dir, {});
  EXPECT_EQ(r.kind, "study");
  const std::string html = read(r.file);
  const Json data = page_data(html);
  EXPECT_EQ(chart_ids(data), (std::set<std::string>{"best_curve", "mean_curve", "box"}));
  EXPECT_EQ(data["datasets"]["replicates"].size(), 3u * 4 * 4);  // runs x metrics
  std::string tests;
  for (const auto& s : data["sections"])
    if (s["id"] == "tests")
      tests = s["html"];
  // 3 pairs; R: wilcox.test(0:3, 10:13)$p.value = 0.02857, x 3 pairs = 0.08571.
  EXPECT_NE(tests.find("dmm vs ann"), std::string::npos);
  EXPECT_NE(tests.find("ann vs ic"), std::string::npos);
  EXPECT_NE(tests.find("<td>0.0286</td><td>0.0857</td>"), std::string::npos) << tests;
}

TEST(Report, StudyOfASweepPlotsTheMetricAgainstTheSweptValue) {
  const fs::path dir = study("report-sweep", {"sc-j2", "sc-j10", "ic-j2", "ic-j10"});
  const Json data = page_data(read(write_report(dir, {}).file));
  ASSERT_TRUE(chart_ids(data).contains("sweep"));
  std::set<std::pair<std::string, double>> points;
  for (const auto& row : data["datasets"]["sweep"])
    points.insert({row["group"].get<std::string>(), row["value"].get<double>()});
  EXPECT_EQ(points, (std::set<std::pair<std::string, double>>{
                        {"sc", 2}, {"sc", 10}, {"ic", 2}, {"ic", 10}}));
  std::string tests;
  for (const auto& s : data["sections"])
    if (s["id"] == "tests")
      tests = s["html"];
  // Only treatments at the same joint count are compared.
  EXPECT_NE(tests.find("sc-j2 vs ic-j2"), std::string::npos);
  EXPECT_EQ(tests.find("sc-j2 vs sc-j10"), std::string::npos);
}

TEST(Report, NamesAreEscapedInThePage) {
  const fs::path dir = study("report-escape", {"<b>x</b>", "a&b"});
  const std::string html = read(write_report(dir, {}).file);
  EXPECT_EQ(html.find("<b>x</b>"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;x&lt;/b&gt;"), std::string::npos);  // in the tables
}

// A study's summary.csv whose runs of each treatment score `best[t] + r`.
void write_summary(const fs::path& dir, const std::vector<std::string>& treatments,
                   const std::vector<double>& best) {
  std::string summary =
      "treatment,replicate,seed,best_fitness,best_generation,best_connections,best_hidden_nodes,"
      "best_mean_torso_height,last_mean_fitness,generations\n";
  for (std::size_t t = 0; t < treatments.size(); ++t) {
    for (int r = 0; r < 4; ++r)
      summary += treatments[t] + "," + std::to_string(r) + "," + std::to_string(r + 1) + "," +
                 std::to_string(best[t] + r) + ",1,0,0,0.2,1,2\n";
  }
  fs::create_directories(dir);
  write(dir / "summary.csv", summary);
}

// The gap (first minus second) and Holm-adjusted p of each pair at each
// budget, from the page's data.
std::map<std::pair<long, std::string>, std::pair<double, double>> gaps(const Json& data) {
  std::map<std::pair<long, std::string>, std::pair<double, double>> out;
  for (const auto& row : data["datasets"]["budget_pairs"])
    out[{row["generations"].get<long>(), row["pair"].get<std::string>()}] = {
        row["gap"].get<double>(), row["holm"].get<double>()};
  return out;
}

TEST(Report, BudgetPageFollowsEachPairsGapAndPAcrossBudgets) {
  const fs::path dir = test::scratch_dir("report-budget");
  // Budgets out of name order; a folder without a summary and one not
  // named g<N> are not budgets.
  write_summary(dir / "g120", {"dmm", "ann"}, {20, 10});
  write_summary(dir / "g30", {"dmm", "ann"}, {0, 10});
  fs::create_directories(dir / "g60");
  write_summary(dir / "latest", {"dmm", "ann"}, {99, 0});
  const auto r = write_report(dir, {});
  EXPECT_EQ(r.kind, "budget");
  const Json data = page_data(read(r.file));
  EXPECT_EQ(chart_ids(data), (std::set<std::string>{"budget_means", "budget_gap", "budget_p"}));
  // R: wilcox.test(0:3, 10:13)$p.value = 0.02857; one pair, so Holm leaves it.
  const auto g = gaps(data);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_DOUBLE_EQ(g.at({30, "dmm vs ann"}).first, -10.0);
  EXPECT_DOUBLE_EQ(g.at({120, "dmm vs ann"}).first, 10.0);
  EXPECT_NEAR(g.at({30, "dmm vs ann"}).second, 0.028571, 1e-5);
  EXPECT_NEAR(g.at({120, "dmm vs ann"}).second, 0.028571, 1e-5);
  std::vector<long> order;
  for (const auto& row : data["datasets"]["budget_means"])
    if (row["treatment"] == "dmm")
      order.push_back(row["generations"].get<long>());
  EXPECT_EQ(order, (std::vector<long>{30, 120}));
}

TEST(Report, BudgetPageComparesASweepAtTheSameValueAndHolmsEachBudget) {
  const fs::path dir = test::scratch_dir("report-budget-sweep");
  const std::vector<std::string> t = {"sc-j3", "ic-j3", "ann-j3", "sc-j12", "ic-j12", "ann-j12"};
  write_summary(dir / "g50", t, {0, 10, 20, 0, 10, 20});
  // A treatment that has not finished a run at the longer budget yet.
  write_summary(dir / "g200", {"sc-j3", "ic-j3", "ann-j3", "sc-j12", "ic-j12"}, {0, 10, 20, 0, 10});
  const auto g = gaps(page_data(read(write_report(dir, {}).file)));
  EXPECT_EQ(g.size(), 6u + 4u);
  EXPECT_FALSE(g.contains({50, "sc-j3 vs sc-j12"}));
  EXPECT_FALSE(g.contains({200, "sc-j12 vs ann-j12"}));
  // Six pairs at 50 generations: the smallest of six equal p's times 6.
  EXPECT_NEAR(g.at({50, "sc-j3 vs ic-j3"}).second, std::min(1.0, 6 * 0.028571), 1e-4);
  EXPECT_NEAR(g.at({200, "sc-j3 vs ic-j3"}).second, 4 * 0.028571, 1e-4);
  EXPECT_DOUBLE_EQ(g.at({200, "sc-j12 vs ic-j12"}).first, -10.0);
}

TEST(Report, BudgetFolderWithABrokenSummaryNamesTheFile) {
  const fs::path dir = test::scratch_dir("report-budget-broken");
  write_summary(dir / "g10", {"a", "b"}, {0, 1});
  fs::create_directories(dir / "g20");
  write(dir / "g20" / "summary.csv", "seed,best_fitness\n1,2\n");
  try {
    write_report(dir, {});
    FAIL() << "a summary without treatments was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("g20/summary.csv: not a study summary"), std::string::npos)
        << e.what();
  }
}

TEST(Report, RefusesWhatIsNotARunOrAStudyAndNeverOverwritesOtherFiles) {
  const fs::path empty = test::scratch_dir("report-empty");
  EXPECT_THROW(write_report(empty, {}), ConfigError);
  EXPECT_THROW(write_report(empty / "missing", {}), ConfigError);
  const fs::path dir = dmm_run("report-no-overwrite");
  const std::string csv = read(dir / "generations.csv");
  EXPECT_THROW(write_report(dir, dir / "generations.csv"), ConfigError);
  EXPECT_EQ(read(dir / "generations.csv"), csv);
  // A report is replaced.
  write_report(dir, dir / "r.html");
  EXPECT_NO_THROW(write_report(dir, dir / "r.html"));
  // A broken file is an error naming it, not a crash.
  write(dir / "generations.csv", std::string(kGenerationsHeader) + "0,ten,1\n");
  try {
    write_report(dir, {});
    FAIL() << "a non-number was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("generations.csv: row 1, column evaluations"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sinew::master
