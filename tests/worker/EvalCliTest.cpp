// sinew-eval as a user runs it: replays a champion exactly as evaluate()
// scores it, and fails with one line naming the bad file and exit code 2.

#include <gmock/gmock.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sinew/common/Error.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/worker/Simulation.hpp"
#include "support/TestPaths.hpp"
#include "worker/Fixtures.hpp"

namespace sinew::worker {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::StartsWith;

struct Output {
  int code = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class EvalCli : public ::testing::Test {
 protected:
  void SetUp() override {
    binary_ = test::binary_dir() / "worker" / "sinew-eval";
    ASSERT_TRUE(fs::exists(binary_)) << binary_ << " is missing (test_worker depends on it)";
    dir_ = test::scratch_dir("eval_cli");
    std::ofstream(dir_ / "config.yaml") << "name: cli\nscenario: {duration: 1}\n";
  }

  Output run(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt";
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = "cd '" + dir_.string() + "' && '" + binary_.string() + "' " + args +
                            " >'" + out.string() + "' 2>'" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    Output o;
    o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    o.out = slurp(out);
    o.err = slurp(err);
    return o;
  }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
  }

  fs::path binary_;
  fs::path dir_;
};

// The champion file exactly as the master writes it.
std::string champion_json(const v1::Genome& g, std::uint64_t seed, double fitness = 0.0) {
  v1::ChampionRecord record;
  record.set_generation(3);
  record.set_seed(seed);
  record.set_fitness(fitness);
  *record.mutable_genome() = g;
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  opts.always_print_primitive_fields = true;
  std::string json;
  EXPECT_TRUE(google::protobuf::util::MessageToJsonString(record, &json, opts).ok());
  return json;
}

TEST_F(EvalCli, ReplaysAChampionBitForBit) {
  const auto scenario = test::scenario_from_yaml("scenario: {duration: 1}");
  const v1::Genome g = test::random_genome(scenario, 11);
  write("champion.json", champion_json(g, 12345));
  const v1::Result expected = evaluate(*compile(scenario), g, 12345);

  const Output o = run("--config config.yaml --champion champion.json");
  ASSERT_EQ(o.code, 0) << o.err;
  char line[64];
  std::snprintf(line, sizeof line, "fitness %.17g\n", expected.fitness());
  EXPECT_THAT(o.out, StartsWith(std::string(line) + "outcome OUTCOME_OK\n"));
  for (const auto& m : expected.metrics()) {
    std::snprintf(line, sizeof line, "%s %.17g\n", m.name().c_str(), m.value());
    EXPECT_THAT(o.out, HasSubstr(line));
  }

  // --seed overrides the champion's seed; --json prints the Result.
  const Output other = run("--config config.yaml --champion champion.json --seed 1 --json");
  ASSERT_EQ(other.code, 0) << other.err;
  v1::Result parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(other.out, &parsed).ok()) << other.out;
  const v1::Result seed1 = evaluate(*compile(scenario), g, 1);
  EXPECT_TRUE(test::identical(parsed, seed1));
}

TEST_F(EvalCli, EvaluatesABareGenome) {
  const auto scenario = test::scenario_from_yaml("scenario: {duration: 1}");
  const v1::Genome g = test::random_genome(scenario, 4);
  std::string json;
  ASSERT_TRUE(google::protobuf::util::MessageToJsonString(g, &json).ok());
  write("genome.json", json);
  const Output o = run("--config config.yaml --genome genome.json --seed 9");
  ASSERT_EQ(o.code, 0) << o.err;
  char line[64];
  std::snprintf(line, sizeof line, "fitness %.17g\n", evaluate(*compile(scenario), g, 9).fitness());
  EXPECT_THAT(o.out, StartsWith(line));
}

TEST_F(EvalCli, BadInputExitsWithUsageNamingTheFile) {
  write("broken.json", "{\"genome\": ");
  write("short.json", "{\"genes\": [1, 2, 3]}");
  write("bad.yaml", "ga: {population: -5}\n");

  Output o = run("--config missing.yaml --genome short.json");
  EXPECT_EQ(o.code, kExitUsage);
  EXPECT_THAT(o.err, HasSubstr("missing.yaml"));

  o = run("--config config.yaml --champion broken.json");
  EXPECT_EQ(o.code, kExitUsage);
  EXPECT_THAT(o.err, HasSubstr("broken.json"));

  o = run("--config config.yaml --champion nowhere.json");
  EXPECT_EQ(o.code, kExitUsage);
  EXPECT_THAT(o.err, HasSubstr("nowhere.json"));

  o = run("--config bad.yaml --genome short.json");
  EXPECT_EQ(o.code, kExitUsage);
  EXPECT_THAT(o.err, HasSubstr("bad.yaml"));
  EXPECT_THAT(o.err, HasSubstr("ga.population"));

  o = run("--config config.yaml");  // neither --champion nor --genome
  EXPECT_EQ(o.code, kExitUsage);

  // A genome that does not fit is printed as a result, and the exit status
  // says the evaluation did not succeed.
  o = run("--config config.yaml --genome short.json");
  EXPECT_EQ(o.code, kExitFailure) << o.err;
  EXPECT_THAT(o.out, HasSubstr("outcome OUTCOME_INVALID_GENOME"));
  EXPECT_THAT(o.err, HasSubstr("the evaluation ended OUTCOME_INVALID_GENOME"));
  o = run("--config config.yaml --genome short.json --json");
  EXPECT_EQ(o.code, kExitFailure) << o.err;

  o = run("--version");
  EXPECT_EQ(o.code, 0);
  EXPECT_EQ(o.out, "sinew-eval 0.1.0\n");
}

// A NEAT champion (genome.neat beside the hybrid's DMM genes) and a
// benchmark task replay exactly as evaluate() scores them.
TEST_F(EvalCli, ReplaysNeatChampionsAndTasks) {
  const char* const kSc =
      "name: cli\nscenario: {duration: 1, controller: {network: {mapping: sc}}}\n";
  write("sc.yaml", kSc);
  const auto scenario = test::scenario_from_yaml(kSc);
  v1::Genome g = test::random_genome(scenario, 3);
  *g.mutable_neat() = neat::to_proto(test::random_network(21, 8, 5, 20, 4.0, 3));
  write("sc_champion.json", champion_json(g, 77));
  const v1::Result expected = evaluate(*compile(scenario), g, 77);
  ASSERT_EQ(expected.outcome(), v1::OUTCOME_OK) << expected.error();
  Output o = run("--config sc.yaml --champion sc_champion.json");
  ASSERT_EQ(o.code, 0) << o.err;
  char line[64];
  std::snprintf(line, sizeof line, "fitness %.17g\n", expected.fitness());
  EXPECT_THAT(o.out, StartsWith(std::string(line) + "outcome OUTCOME_OK\n"));

  write("pole.yaml", "name: cli\nscenario: {task: {kind: single_pole, max_steps: 1000}}\n");
  const auto pole =
      test::scenario_from_yaml("scenario: {task: {kind: single_pole, max_steps: 1000}}");
  v1::Genome net;
  *net.mutable_neat() = neat::to_proto(test::random_network(4, 2, 1, 2, 3.0, 9));
  write("pole_champion.json", champion_json(net, 5));
  const v1::Result task = evaluate(*compile(pole), net, 5);
  o = run("--config pole.yaml --champion pole_champion.json");
  ASSERT_EQ(o.code, 0) << o.err;
  std::snprintf(line, sizeof line, "fitness %.17g\n", task.fitness());
  EXPECT_THAT(o.out, StartsWith(line));
  EXPECT_THAT(o.out, HasSubstr("\nsolved "));

  o = run("--config pole.yaml --champion pole_champion.json --physics-only");
  EXPECT_EQ(o.code, kExitUsage);
  EXPECT_THAT(o.err, HasSubstr("benchmark task"));
}

// --replay writes one self-contained page and --record the recording, of a
// champion whose recorded fitness the re-simulation gives bit for bit;
// anything else is refused before a file is written.
TEST_F(EvalCli, WritesReplaysOnlyOfTheRecordedFitness) {
  const auto scenario = test::scenario_from_yaml("scenario: {duration: 1}");
  const v1::Genome g = test::random_genome(scenario, 11);
  const v1::Result expected = evaluate(*compile(scenario), g, 12345);
  write("champion.json", champion_json(g, 12345, expected.fitness()));
  const std::string champion = "--config config.yaml --champion champion.json ";
  Output o = run(champion + "--replay replay.html --record replay.json --replay-rate 25");
  ASSERT_EQ(o.code, 0) << o.err;
  const std::string page = slurp(dir_ / "replay.html");
  EXPECT_THAT(page, HasSubstr("<meta name=\"generator\" content=\"sinew-eval replay\">"));
  EXPECT_THAT(page, HasSubstr("\"three\": \"data:text/javascript;base64,"));
  EXPECT_THAT(page, HasSubstr("\"format\": \"sinew recording 1\""));  // the recording, inline
  v1::Recording rec;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(slurp(dir_ / "replay.json"), &rec).ok());
  EXPECT_TRUE(rec.fitness_checked());
  EXPECT_TRUE(test::same_bits(rec.result().fitness(), expected.fitness()));
  EXPECT_EQ(rec.generation(), 3u);
  EXPECT_EQ(rec.champion_file(), "champion.json");
  EXPECT_EQ(rec.time_size(), 26);  // 1 s at 25 Hz, both ends
  // Written again over its own files.
  EXPECT_EQ(run(champion + "--replay replay.html --record replay.json").code, 0);

  // A champion whose recorded fitness is not this evaluation's: exit 1.
  write("wrong.json", champion_json(g, 12345, std::nextafter(expected.fitness(), 1.0)));
  o = run("--config config.yaml --champion wrong.json --replay wrong.html --record wrong.json.out");
  EXPECT_EQ(o.code, kExitFailure);
  EXPECT_THAT(o.err, HasSubstr("not the champion's evaluation"));
  EXPECT_THAT(o.err, HasSubstr("wrong.json"));
  EXPECT_FALSE(fs::exists(dir_ / "wrong.html"));
  EXPECT_FALSE(fs::exists(dir_ / "wrong.json.out"));

  // Another seed is another evaluation: written, and marked not compared.
  o = run(champion + "--seed 3 --record seed3.json");
  ASSERT_EQ(o.code, 0) << o.err;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(slurp(dir_ / "seed3.json"), &rec).ok());
  EXPECT_FALSE(rec.fitness_checked());
  EXPECT_THAT(rec.fitness_note(), HasSubstr("seed"));

  // A file sinew-eval did not write is not replaced.
  write("notes.txt", "keep me");
  o = run(champion + "--replay notes.txt");
  EXPECT_EQ(o.code, kExitUsage);
  EXPECT_THAT(o.err, HasSubstr("notes.txt"));
  EXPECT_EQ(slurp(dir_ / "notes.txt"), "keep me");
  o = run(champion + "--record replay.html");  // a page is not a recording
  EXPECT_EQ(o.code, kExitUsage);

  EXPECT_EQ(run(champion + "--replay r.html --replay-rate 0").code, kExitUsage);
  EXPECT_EQ(run(champion + "--replay r.html --replay-rate -5").code, kExitUsage);
  write("pole.yaml", "name: cli\nscenario: {task: {kind: single_pole, max_steps: 10}}\n");
  v1::Genome net;
  *net.mutable_neat() = neat::to_proto(test::random_network(4, 2, 0, 0, 3.0, 9));
  write("pole_champion.json", champion_json(net, 5));
  o = run("--config pole.yaml --champion pole_champion.json --replay pole.html");
  EXPECT_EQ(o.code, kExitUsage);
  EXPECT_THAT(o.err, HasSubstr("benchmark task"));
  EXPECT_FALSE(fs::exists(dir_ / "pole.html"));
}

TEST_F(EvalCli, HelpSaysWhatItDoes) {
  const Output o = run("--help");
  EXPECT_EQ(o.code, 0);
  EXPECT_THAT(o.out, HasSubstr("--champion"));
  EXPECT_THAT(o.out, HasSubstr("--genome"));
  EXPECT_THAT(o.out, HasSubstr("--seed"));
  EXPECT_THAT(o.out, HasSubstr("genome.neat"));
  EXPECT_THAT(o.out, HasSubstr("benchmark task"));
}

// The swap test of section 4.3.5 as one command: --body-from takes the
// amphibian's body genes (0-4) from one champion, the controllers from the
// other; --set scenario.medium=water puts a land champion in water.
TEST_F(EvalCli, SwapTestPutsOneChampionsBodyUnderTheOthersControllers) {
  std::ofstream(dir_ / "amph.yaml")
      << "name: swap\nscenario:\n  duration: 0.5\n  physics: {stepper: exact}\n"
         "  medium: water\n  water: {depth: 1}\n  robot: {amphibian: {}}\n"
         "  controller: {sinusoid: {}}\n";
  auto champion = [&](const char* file, const char* genes) {
    std::ofstream(dir_ / file) << "{\"generation\": 3, \"seed\": \"9\", \"genome\": {\"genes\": ["
                               << genes << "]}}";
  };
  //                 fin h  fin w  body   arm   fric  f    hi  lo   f     hi  lo
  champion("land.json", "0.05, 0.02, 0.045, 0.03, 1.0, 1.0, 70, -70, 0.3, 10, -10");
  champion("water.json", "0.015, 0.015, 0.05, 0.02, 0.8, 0.5, 20, -20, 0.6, 65, -65");
  std::ofstream(dir_ / "swapped.json")
      << "{\"genes\": [0.05, 0.02, 0.045, 0.03, 1.0, 0.5, 20, -20, 0.6, 65, -65]}";
  const auto swapped = run("--config amph.yaml --champion water.json --body-from land.json");
  ASSERT_EQ(swapped.code, 0) << swapped.err;
  const auto by_hand = run("--config amph.yaml --genome swapped.json --seed 9");
  ASSERT_EQ(by_hand.code, 0) << by_hand.err;
  EXPECT_EQ(swapped.out, by_hand.out);
  EXPECT_THAT(swapped.out, HasSubstr("water_distance "));
  const auto own = run("--config amph.yaml --champion water.json");
  ASSERT_EQ(own.code, 0) << own.err;
  EXPECT_NE(swapped.out, own.out);  // the body matters
  // A land champion in water, with its own water genes.
  const auto moved = run("--config amph.yaml --champion land.json --set scenario.medium=land");
  ASSERT_EQ(moved.code, 0) << moved.err;
  EXPECT_THAT(moved.out, HasSubstr("land_distance "));
  // Mistakes: another robot, a genome of another size.
  const auto other = run("--config config.yaml --champion land.json --body-from land.json");
  EXPECT_EQ(other.code, 2);
  EXPECT_THAT(other.err, HasSubstr("--body-from: only the amphibian"));
  std::ofstream(dir_ / "short.json") << "{\"genome\": {\"genes\": [0.05, 0.02]}}";
  const auto bad = run("--config amph.yaml --champion water.json --body-from short.json");
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("11 genes"));
}

}  // namespace
}  // namespace sinew::worker
