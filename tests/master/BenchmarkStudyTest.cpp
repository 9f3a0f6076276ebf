// sinew-neat-bench's study file (master/study/BenchmarkStudy.hpp): the
// shipped studies load, each is its config with `sinew run --set`
// overrides, the default set is the file's, and a wrong file fails with
// one line naming the file and key.

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "sinew/common/Error.hpp"
#include "sinew/master/study/BenchmarkStudy.hpp"
#include "support/TestPaths.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;
using google::protobuf::util::MessageDifferencer;
using ::testing::HasSubstr;

fs::path shipped() {
  return test::source_dir() / "configs" / "benchmarks" / "studies.yml";
}

v1::ExperimentConfig config(const std::string& name) {
  v1::ExperimentConfig c = load_experiment(test::source_dir() / "configs" / "benchmarks" / name);
  c.set_stop_when_solved(true);
  return c;
}

v1::ExperimentConfig study(const std::string& name, const std::vector<ConfigOverride>& extra = {}) {
  const auto studies = load_benchmark_studies(shipped());
  return benchmark_experiment(shipped(), find_benchmark_study(studies, name), extra);
}

TEST(BenchmarkStudy, EveryShippedStudyLoadsAsABenchmarkTask) {
  const std::vector<v1::BenchmarkStudy> studies = load_benchmark_studies(shipped());
  std::vector<std::string> names;
  for (const v1::BenchmarkStudy& s : studies) {
    names.push_back(s.name());
    v1::ExperimentConfig c;
    ASSERT_NO_THROW(c = benchmark_experiment(shipped(), s)) << s.name();
    EXPECT_TRUE(c.scenario().has_task()) << s.name();
    EXPECT_TRUE(c.stop_when_solved()) << s.name();
    EXPECT_FALSE(s.description().empty()) << s.name();
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"xor-multineat", "xor-multineat-300", "xor-multineat-scored",
                                      "xor-multineat-scored-300", "xor-multineat-earlier",
                                      "xor-multineat-earlier-step03", "xor-table71", "xor-stanley",
                                      "dpv", "dpv-multineat", "dpnv", "pole1"}));
  // The tables, which sinew-neat-bench runs given no study.
  EXPECT_EQ(default_benchmark_studies(studies),
            (std::vector<std::string>{"xor-multineat", "xor-multineat-300", "xor-multineat-scored",
                                      "xor-multineat-scored-300", "xor-multineat-earlier",
                                      "xor-multineat-earlier-step03", "xor-table71", "xor-stanley",
                                      "dpv"}));
  const v1::BenchmarkStudy& dpnv = find_benchmark_study(studies, "dpnv");
  EXPECT_EQ(dpnv.seeds(), 40);
  EXPECT_EQ(dpnv.block(), 20);
  EXPECT_EQ(find_benchmark_study(studies, "xor-stanley").seeds(), 100);  // the default
  EXPECT_EQ(find_benchmark_study(studies, "xor-stanley").block(), 0);
}

// The studies that change their config, against the config changed by hand.
TEST(BenchmarkStudy, OverridesChangeTheConfigAsTheStudySays) {
  v1::ExperimentConfig scored = config("xor_multineat_example.yaml");
  scored.mutable_scenario()->mutable_task()->mutable_network()->set_mode(
      v1::NeatNetworkConfig::SYNCHRONOUS);
  scored.mutable_scenario()->mutable_task()->set_activations(2);
  scored.mutable_scenario()->mutable_task()->set_solve_fitness(15);
  EXPECT_TRUE(MessageDifferencer::Equals(study("xor-multineat-scored"), scored));
  scored.set_generations(300);
  EXPECT_TRUE(MessageDifferencer::Equals(study("xor-multineat-scored-300"), scored));

  v1::ExperimentConfig long_run = config("xor_multineat_example.yaml");
  long_run.set_generations(300);
  EXPECT_TRUE(MessageDifferencer::Equals(study("xor-multineat-300"), long_run));

  v1::ExperimentConfig step = config("xor_multineat_example_earlier.yaml");
  step.mutable_neat()->set_compatibility_modifier(0.3);
  EXPECT_TRUE(MessageDifferencer::Equals(study("xor-multineat-earlier-step03"), step));

  EXPECT_TRUE(MessageDifferencer::Equals(study("xor-stanley"), config("xor_stanley.yaml")));
  EXPECT_TRUE(MessageDifferencer::Equals(study("dpnv"), config("double_pole_no_velocities.yaml")));
}

// dpv-multineat's override is the whole neat section of the earlier
// example's config: if that config changes, so must the study.
TEST(BenchmarkStudy, DpvMultineatRunsTheEarlierExamplesNeatSection) {
  v1::ExperimentConfig expected = config("double_pole.yaml");
  *expected.mutable_neat() = config("xor_multineat_example_earlier.yaml").neat();
  std::string diff;
  MessageDifferencer d;
  d.ReportDifferencesToString(&diff);
  EXPECT_TRUE(d.Compare(study("dpv-multineat"), expected)) << diff;
}

TEST(BenchmarkStudy, TheCommandLinesOverridesComeAfterTheStudys) {
  const v1::ExperimentConfig c =
      study("xor-multineat-300", {{"generations", "7"}, {"neat.multineat.survival_rate", "0.3"}});
  EXPECT_EQ(c.generations(), 7);
  EXPECT_DOUBLE_EQ(c.neat().multineat().survival_rate(), 0.3);
  try {
    study("xor-stanley", {{"neat.bogus", "1"}});
    FAIL() << "an unknown key was taken";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("study xor-stanley: --set neat.bogus: "));
    EXPECT_THAT(e.what(), HasSubstr("bogus"));
  }
}

std::string error_of(const std::string& text, const std::string& run = "") {
  const fs::path dir = test::scratch_dir("benchmark-study-errors");
  std::ofstream(dir / "double_pole.yaml")
      << "scenario: {task: {kind: double_pole}}\nneat: {population: 20}\n";
  std::ofstream(dir / "robot.yaml") << "generations: 3\n";
  std::ofstream(dir / "studies.yml") << text;
  try {
    const auto studies = load_benchmark_studies(dir / "studies.yml");
    if (!run.empty())
      benchmark_experiment(dir / "studies.yml", find_benchmark_study(studies, run));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(BenchmarkStudy, AWrongFileNamesTheFileAndTheKey) {
  EXPECT_THAT(error_of("studies: [{name: a, config: double_pole.yaml, sed: 3}]"),
              HasSubstr("studies.yml: studies[0].sed"));
  EXPECT_THAT(error_of("studies: [{name: a, config: double_pole.yaml, seeds: 0}]"),
              HasSubstr("studies[0].seeds"));
  EXPECT_THAT(error_of("studies: [{config: double_pole.yaml}]"), HasSubstr("studies[0].name"));
  EXPECT_THAT(error_of("studies: [{name: a}]"), HasSubstr("studies[0].config"));
  EXPECT_THAT(error_of("studies: [{name: a, config: double_pole.yaml},\n"
                       "          {name: a, config: double_pole.yaml}]"),
              HasSubstr("studies[1].name: 'a' is used twice"));
  EXPECT_THAT(error_of("studies: [{name: a, config: double_pole.yaml, set: [generations]}]"),
              HasSubstr("studies[0].set[0]: --set 'generations': expected KEY=VALUE"));
  EXPECT_THAT(error_of("studies: []"), HasSubstr("at least one study"));
  EXPECT_THAT(error_of("studies: [{name: a, config: double_pole.yaml, set: [neat.bogus=1]}]", "a"),
              HasSubstr("studies.yml: study a: set[0] neat.bogus: "));
  EXPECT_THAT(error_of("studies: [{name: a, config: robot.yaml}]", "a"),
              HasSubstr("robot.yaml: not a benchmark task config"));
  EXPECT_THAT(error_of("studies: [{name: a, config: missing.yaml}]", "a"),
              HasSubstr("missing.yaml: cannot open the config file"));
  EXPECT_EQ(error_of("studies: [{name: a, config: double_pole.yaml}]", "a"), "");
  EXPECT_THAT(error_of("studies: [{name: a, config: double_pole.yaml}]", "b"),
              HasSubstr("unknown study 'b' (see --list)"));
}

}  // namespace
}  // namespace sinew::master
