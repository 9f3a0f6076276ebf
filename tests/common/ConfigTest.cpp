#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "sinew/common/Config.hpp"
#include "sinew/common/Error.hpp"
#include "support/TestPaths.hpp"

namespace sinew {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& yaml, const std::vector<ConfigOverride>& o = {}) {
  try {
    parse_experiment(yaml, "test.yaml", o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, EmptyFileGivesTheDefaults) {
  const auto c = parse_experiment("", "empty.yaml");
  EXPECT_EQ(c.ga().population(), 100);
  EXPECT_EQ(c.ga().tournament_size(), 2);
  EXPECT_DOUBLE_EQ(c.ga().crossover_rate(), 0.1);
  EXPECT_DOUBLE_EQ(c.ga().mutation_rate(), 0.025);
  EXPECT_DOUBLE_EQ(c.scenario().duration(), 5.0);
  EXPECT_DOUBLE_EQ(c.scenario().control_period(), 0.02);
  EXPECT_TRUE(c.scenario().robot().has_quadruped());
  EXPECT_TRUE(c.scenario().controller().has_dmm());
  EXPECT_EQ(c.scenario().controller().dmm().nodes_per_group(), 4);
  // Defaults are materialised, so the saved config shows them.
  EXPECT_TRUE(c.ga().has_population());
  EXPECT_TRUE(c.scenario().physics().has_friction());
}

TEST(Config, ValuesOverrideDefaults) {
  const auto c = parse_experiment(
      "seed: 7\nga:\n  population: 30\nscenario:\n  physics:\n    stepper: exact\n", "t.yaml");
  EXPECT_EQ(c.seed(), 7u);
  EXPECT_EQ(c.ga().population(), 30);
  EXPECT_EQ(c.scenario().physics().stepper(), v1::PhysicsConfig::EXACT);
}

TEST(Config, UnknownKeyNamesItsPath) {
  EXPECT_EQ(error_of("ga:\n  popsize: 3\n"), "test.yaml: ga.popsize: unknown key");
  EXPECT_EQ(error_of("scenario:\n  physics:\n    frction: 1\n"),
            "test.yaml: scenario.physics.frction: unknown key; did you mean "
            "scenario.physics.friction?");
}

TEST(Config, MisspeltKeysOfferTheNearestKey) {
  EXPECT_EQ(error_of("ga:\n  populaton: 3\n"),
            "test.yaml: ga.populaton: unknown key; did you mean ga.population?");
  EXPECT_EQ(error_of("genrations: 3\n"),
            "test.yaml: genrations: unknown key; did you mean generations?");
  EXPECT_EQ(error_of("scenario:\n  robot:\n    quadrupd: {}\n"),
            "test.yaml: scenario.robot.quadrupd: unknown key; did you mean "
            "scenario.robot.quadruped?");
  // Nothing near: no guess.
  EXPECT_EQ(error_of("ga:\n  colour: 3\n"), "test.yaml: ga.colour: unknown key");
}

TEST(Config, AKeyGivenTwiceIsAnErrorNamingBothLines) {
  EXPECT_EQ(error_of("generations: 2\ngenerations: 5\n"),
            "test.yaml: generations: given twice (lines 1 and 2); keep one");
  EXPECT_EQ(error_of("ga:\n  population: 10\n  elitism: 1\n  population: 12\n"),
            "test.yaml: ga.population: given twice (lines 2 and 4); keep one");
  EXPECT_EQ(error_of("ga: {population: 10, population: 12}\n"),
            "test.yaml: ga.population: given twice (lines 1 and 1); keep one");
  // --set is not a second occurrence: it replaces the file's value.
  const auto c = parse_experiment("generations: 5\n", "t.yaml", {{"generations", "1"}});
  EXPECT_EQ(c.generations(), 1);
}

TEST(Config, AnOverrideWinsOverEverythingInTheFile) {
  // One member of a oneof replaces the file's other member, instead of
  // "cannot be given together".
  const auto robot = parse_experiment("scenario:\n  robot:\n    quadruped: {torso_mass: 2}\n",
                                      "t.yaml", {{"scenario.robot.hexapod.torso_mass", "3"}});
  EXPECT_TRUE(robot.scenario().robot().has_hexapod());
  EXPECT_DOUBLE_EQ(robot.scenario().robot().hexapod().torso_mass(), 3.0);
  const auto algorithm =
      parse_experiment("ga: {population: 10}\nscenario: {controller: {network: {mapping: sc}}}\n",
                       "t.yaml", {{"neat.population", "20"}});
  EXPECT_FALSE(algorithm.has_ga());
  EXPECT_EQ(algorithm.neat().population(), 20);
  const auto later = parse_experiment("ga: {population: 10}\n", "t.yaml",
                                      {{"ga.population", "12"}, {"ga.population", "14"}});
  EXPECT_EQ(later.ga().population(), 14);  // the last --set of a key wins
}

TEST(Config, EmptyFilesAndDirectoriesAreNotConfigs) {
  const auto dir = test::scratch_dir("config-not-files");
  std::ofstream(dir / "empty.yaml").close();
  std::ofstream(dir / "blank.yaml") << "\n# only a comment\n\n";
  for (const char* name : {"empty.yaml", "blank.yaml"}) {
    try {
      load_experiment(dir / name);
      ADD_FAILURE() << name << " loaded";
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), (dir / name).string() +
                                           ": the config file is empty; write {} to take "
                                           "every default");
    }
  }
  try {
    load_experiment(dir);
    ADD_FAILURE() << "a directory loaded";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() + ": is a directory, not a config file");
  }
  std::ofstream(dir / "braces.yaml") << "{}\n";
  EXPECT_EQ(load_experiment(dir / "braces.yaml").ga().population(), 100);
}

TEST(Config, WrongTypesAreNamed) {
  EXPECT_EQ(error_of("ga:\n  population: many\n"),
            "test.yaml: ga.population: expected an integer, got 'many'");
  EXPECT_EQ(error_of("ga:\n  population: 2.5\n"),
            "test.yaml: ga.population: expected an integer, got '2.5'");
  EXPECT_EQ(error_of("ga: 5\n"), "test.yaml: ga: expected a mapping of keys to values");
  EXPECT_EQ(error_of("ga:\n  crossover_rate: [1]\n"),
            "test.yaml: ga.crossover_rate: expected a number, got a list");
  EXPECT_THAT(error_of("scenario:\n  physics:\n    stepper: fast\n"),
              HasSubstr("scenario.physics.stepper: 'fast' is not one of: quick, exact"));
  EXPECT_EQ(error_of("seed: -1\n"), "test.yaml: seed: -1 is below the minimum 0");
  EXPECT_EQ(error_of("seed: -x\n"), "test.yaml: seed: expected an integer, got '-x'");
  EXPECT_EQ(error_of("ga:\n  population: 99999999999\n"),
            "test.yaml: ga.population: '99999999999' does not fit the field's integer type");
  EXPECT_EQ(error_of("scenario:\n  duration: nan\n"),
            "test.yaml: scenario.duration: expected a number, got 'nan'");
  EXPECT_EQ(error_of("name:\n"), "test.yaml: name: has no value");
}

TEST(Config, OutOfRangeValuesAreNamed) {
  EXPECT_EQ(error_of("ga:\n  crossover_rate: 1.5\n"),
            "test.yaml: ga.crossover_rate: 1.5 is above the maximum 1");
  EXPECT_EQ(error_of("ga:\n  population: 1\n"),
            "test.yaml: ga.population: 1 is below the minimum 2");
  EXPECT_EQ(error_of("scenario:\n  timestep: 0\n"),
            "test.yaml: scenario.timestep: 0 is below the minimum 1e-05");
}

TEST(Config, CrossFieldRulesAreChecked) {
  EXPECT_THAT(error_of("ga:\n  population: 4\n  tournament_size: 5\n"),
              HasSubstr("ga.tournament_size: must not exceed ga.population"));
  EXPECT_THAT(error_of("scenario:\n  timestep: 0.01\n  control_period: 0.005\n"),
              HasSubstr("scenario.control_period: must be at least scenario.timestep"));
  EXPECT_THAT(error_of("scenario:\n  controller:\n    dmm:\n      mu_min: 1\n      mu_max: 0\n"),
              HasSubstr("scenario.controller.dmm.mu_min: 1 must be below"));
  EXPECT_THAT(error_of("scenario:\n  task: {kind: double_pole, activations: 2}\n"),
              HasSubstr("scenario.task.activations: only the xor task uses it"));
  EXPECT_THAT(error_of("scenario:\n  task: {kind: single_pole, solve_fitness: 15}\n"),
              HasSubstr("scenario.task.solve_fitness: only the xor task uses it"));
  EXPECT_EQ(error_of("scenario:\n  task: {kind: xor, activations: 2, solve_fitness: 15}\n"), "");
}

TEST(Config, OneofMembersExcludeEachOther) {
  EXPECT_THAT(error_of("scenario:\n  robot:\n    quadruped: {}\n    description: {}\n"),
              HasSubstr("scenario.robot.description: cannot be given together with 'quadruped'"));
}

TEST(Config, RobotDescriptionReferencesAreChecked) {
  const std::string yaml =
      "scenario:\n  robot:\n    description:\n      torso: body\n      bodies:\n"
      "        - {name: body, size: {x: 0.1, y: 0.1, z: 0.1}}\n      joints:\n"
      "        - {name: j, parent: body, child: leg}\n";
  EXPECT_THAT(
      error_of(yaml),
      HasSubstr("scenario.robot.description.joints[0]: body 'leg' is not one of the bodies"));
}

TEST(Config, OverridesAreCheckedLikeKeys) {
  const auto c = parse_experiment("", "t.yaml", {parse_override("ga.population=12")});
  EXPECT_EQ(c.ga().population(), 12);
  // A misspelt override is blamed on the flag, not on the file.
  EXPECT_EQ(error_of("", {parse_override("ga.populaton=12")}),
            "--set ga.populaton: unknown key; did you mean ga.population?");
  EXPECT_EQ(error_of("", {parse_override("seed.x=1")}), "--set seed.x: 'seed' is not a section");
  EXPECT_EQ(error_of("", {{"ga.popsize", "3", "treatments[0].set"}}),
            "treatments[0].set ga.popsize: unknown key");
  EXPECT_EQ(error_of("", {parse_override("ga.population=x")}),
            "test.yaml: ga.population: expected an integer, got 'x'");
  EXPECT_THROW(parse_override("ga.population"), ConfigError);
}

TEST(Config, MissingFileIsNamed) {
  try {
    load_experiment("/nonexistent/x.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.yaml: cannot open the config file");
  }
}

TEST(Config, YamlSyntaxErrorsGiveTheLine) {
  EXPECT_THAT(error_of("ga:\n  population: [1, 2\n"), HasSubstr("test.yaml: line"));
}

TEST(Config, ResolvedYamlParsesBackToTheSameConfig) {
  const auto c = parse_experiment("seed: 3\nscenario:\n  physics:\n    cfm: 1.25e-7\n", "t.yaml");
  const std::string text = message_to_yaml(c);
  const auto again = parse_experiment(text, "resolved.yaml");
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(c, again)) << text;
  EXPECT_EQ(message_to_yaml(again), text);
}

TEST(Config, EveryShippedConfigLoads) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator(test::source_dir() / "configs")) {
    if (entry.path().extension() != ".yaml")
      continue;
    if (entry.path().string().ends_with(".plan.yaml"))
      continue;  // a study plan (tests/master/StudyTest.cpp loads those)
    EXPECT_NO_THROW(load_experiment(entry.path())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 2);
}

}  // namespace
}  // namespace sinew

namespace sinew {
namespace {

TEST(Config, ReferenceDocMatchesTheSchema) {
  std::ifstream in(test::source_dir() / "docs" / "configuration.md");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(config_reference_markdown()), std::string::npos)
      << "docs/configuration.md is out of date: regenerate its table with `sinew keys`";
  EXPECT_NE(config_reference_markdown().find("| `ga.crossover_rate` | number | 0.1 | 0 .. 1 |"),
            std::string::npos);
}

}  // namespace
}  // namespace sinew
