// The command line as a tired user meets it, with the real binaries: every
// number is checked like a number in a config, every binary follows one
// exit-code rule (0 done, 1 failed while running, 2 usage or input error,
// 130 interrupted) and has --version, nothing is overwritten by surprise.
// None of these runs an evolution: each case ends before a run starts.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct BadFlag {
  std::vector<std::string> args;  // after the program
  std::string message;            // what stderr must say
};

// Each must be refused with exit 2 and a message naming the flag and its
// range, before anything is written.
void expect_refused(const std::string& program, const std::vector<BadFlag>& cases,
                    const fs::path& out) {
  for (const auto& c : cases) {
    std::vector<std::string> argv = {program};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const auto r = run_program(argv, std::chrono::seconds(30));
    std::string shown;
    for (const auto& a : c.args)
      shown += a + " ";
    EXPECT_EQ(r.exit_code, 2) << shown << "\n" << r.out << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << shown;
    EXPECT_FALSE(fs::exists(out)) << shown << "wrote " << out;
  }
}

TEST(Cli, RunRefusesNumbersOutsideTheirRange) {
  const fs::path dir = scratch_dir("cli-run-numbers");
  const std::string out = (dir / "run").string();
  const std::string q = quickstart();
  const std::string plan = (source_dir() / "configs" / "chapter6" / "study.plan.yaml").string();
  expect_refused(sinew(),
                 {
                     {{"run", q, "--generations", "0", "--out", out},
                      "--generations: '0' is not an integer from 1 to 100000000"},
                     {{"run", q, "--generations", "-3", "--out", out},
                      "--generations: '-3' is not an integer from 1 to 100000000"},
                     {{"run", q, "--generations", "1e3", "--out", out}, "--generations: '1e3'"},
                     {{"run", q, "--seed", "-5", "--out", out},
                      "--seed: '-5' is not an integer from 0 to 18446744073709551615"},
                     {{"run", q, "--seed", "99999999999999999999999", "--out", out},
                      "--seed: '99999999999999999999999' is not an integer from 0 to"},
                     {{"run", q, "--workers", "-1", "--out", out},
                      "--workers: '-1' is not an integer from 0 to 4096"},
                     {{"experiment", plan, "-r", "0", "-o", out},
                      "--replicates: '0' is not an integer from 1 to 1000000"},
                     {{"experiment", plan, "-r", "-1", "-o", out},
                      "--replicates: '-1' is not an integer from 1 to 1000000"},
                     {{"experiment", plan, "-g", "0", "-o", out},
                      "--generations: '0' is not an integer from 1 to 100000000"},
                     {{"experiment", plan, "--workers", "-1", "-o", out},
                      "--workers: '-1' is not an integer from 0 to 4096"},
                 },
                 dir / "run");
}

TEST(Cli, AnOctalLookingNumberIsDecimal) {
  // CLI11 alone reads "010" as octal 8; the shared range check makes it 10.
  const fs::path dir = scratch_dir("cli-decimal");
  const auto r = run_program({sinew(), "run", quickstart(), "--generations", "010", "--seed",
                              "0x10", "--out", (dir / "run").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("--seed: '0x10' is not an integer"));
}

TEST(Cli, NeatBenchRefusesBadFlagsWithCode2) {
  const fs::path dir = scratch_dir("cli-neat-bench");
  expect_refused(
      neat_bench(),
      {
          {{"--population", "-5"}, "--population: '-5' is not an integer from 2 to"},
          {{"--population", "1"}, "--population: '1' is not an integer from 2 to"},
          {{"--generations", "0"}, "--generations: '0' is not an integer from 1 to 100000000"},
          {{"--seeds", "0"}, "--seeds: '0' is not an integer from 1 to"},
          {{"--jobs", "0"}, "--jobs: '0' is not an integer from 1 to 256"},
          {{"--no-such-flag"}, "--no-such-flag"},  // CLI11 alone: 109
          {{"--jobs"}, "--jobs"},                  // CLI11 alone: 105 or 104
      },
      dir / "nothing");
}

TEST(Cli, EveryBinaryHasVersion) {
  for (const auto& [program, name] :
       std::vector<std::pair<std::string, std::string>>{{sinew(), "sinew"},
                                                        {worker(), "sinew-worker"},
                                                        {evaluator(), "sinew-eval"},
                                                        {neat_bench(), "sinew-neat-bench"}}) {
    const auto r = run_program({program, "--version"});
    EXPECT_EQ(r.exit_code, 0) << program << r.err;
    EXPECT_EQ(r.out, name + " 0.1.0\n") << program;
  }
}

TEST(Cli, HelpIsACommand) {
  const auto all = run_program({sinew(), "help"});
  EXPECT_EQ(all.exit_code, 0) << all.err;
  EXPECT_THAT(all.out, HasSubstr("experiment"));
  EXPECT_THAT(all.out, HasSubstr("keygen"));
  const auto run = run_program({sinew(), "help", "run"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_THAT(run.out, HasSubstr("--generations"));
  EXPECT_THAT(run.out, HasSubstr("--resume"));
  const auto none = run_program({sinew(), "help", "fly"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, HasSubstr("no command 'fly'"));
}

TEST(Cli, KeygenNeverReplacesAKeyWithoutForce) {
  const fs::path dir = scratch_dir("cli-keygen");
  const std::string prefix = (dir / "master").string();
  ASSERT_EQ(run_program({sinew(), "keygen", prefix}).exit_code, 0);
  const std::string secret = read_file(prefix + ".key");
  const std::string pub = read_file(prefix + ".pub");
  ASSERT_FALSE(secret.empty());

  const auto again = run_program({sinew(), "keygen", prefix});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.err, HasSubstr(prefix + ".key: already exists; give --force"));
  EXPECT_EQ(read_file(prefix + ".key"), secret);
  EXPECT_EQ(read_file(prefix + ".pub"), pub);

  const auto forced = run_program({sinew(), "keygen", prefix, "--force"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(read_file(prefix + ".key"), secret);
}

TEST(Cli, ConfigFilesThatAreNotConfigsAreRefused) {
  const fs::path dir = scratch_dir("cli-config-files");
  std::ofstream(dir / "empty.yaml").close();
  std::ofstream(dir / "comments.yaml") << "# nothing but a comment\n";
  std::ofstream(dir / "twice.yaml") << "generations: 2\nseed: 3\ngenerations: 5\n";
  const auto empty = run_program({sinew(), "run", (dir / "empty.yaml").string()});
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_THAT(empty.err, HasSubstr("empty.yaml: the config file is empty"));
  const auto comments = run_program({sinew(), "config", (dir / "comments.yaml").string()});
  EXPECT_EQ(comments.exit_code, 2);
  EXPECT_THAT(comments.err, HasSubstr("the config file is empty"));
  const auto directory = run_program({sinew(), "run", dir.string()});
  EXPECT_EQ(directory.exit_code, 2);
  EXPECT_THAT(directory.err, HasSubstr(dir.string() + ": is a directory, not a config file"));

  const auto twice =
      run_program({sinew(), "config", (dir / "twice.yaml").string(), "--set", "generations=1"});
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_THAT(twice.err, HasSubstr("generations: given twice (lines 1 and 3)"));

  // --set wins over the file.
  std::ofstream(dir / "once.yaml") << "generations: 5\nga: {population: 10}\n";
  const auto once = run_program({sinew(), "config", (dir / "once.yaml").string(), "--set",
                                 "generations=1", "--set", "ga.population=12"});
  EXPECT_EQ(once.exit_code, 0) << once.err;
  EXPECT_THAT(once.out, HasSubstr("generations: 1\n"));
  EXPECT_THAT(once.out, HasSubstr("population: 12\n"));

  // A misspelt --set names the flag and offers the key meant.
  const auto typo =
      run_program({sinew(), "config", (dir / "once.yaml").string(), "--set", "ga.populaton=12"});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_EQ(typo.err, "sinew: --set ga.populaton: unknown key; did you mean ga.population?\n");
}

TEST(Cli, DamagedCheckpointsSayWhatIsWrong) {
  const fs::path dir = scratch_dir("cli-checkpoint") / "run";
  fs::create_directories(dir / "champions");
  const auto config = run_program({sinew(), "config", quickstart()});
  ASSERT_EQ(config.exit_code, 0);
  std::ofstream(dir / "config.yaml") << config.out;
  std::ofstream(dir / "checkpoint.pb").close();
  const std::vector<std::string> resume = {sinew(),     "run", "--resume", dir.string(),
                                           "--workers", "0",   "--quiet"};
  const auto empty = run_program(resume, std::chrono::seconds(30));
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_THAT(empty.err, HasSubstr("checkpoint.pb: is empty (0 bytes)"));
  std::ofstream(dir / "checkpoint.pb") << "\x08\x05\x12\x40garbage";
  const auto cut = run_program(resume, std::chrono::seconds(30));
  EXPECT_EQ(cut.exit_code, 1);
  EXPECT_THAT(cut.err, HasSubstr("checkpoint.pb: is truncated or damaged"));
}

TEST(Cli, OutRefusesADirectoryOfOtherFiles) {
  const fs::path dir = scratch_dir("cli-out");
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "my notes\n";
  const auto r = run_program(
      {sinew(), "run", quickstart(), "--out", (dir / "mine").string(), "--workers", "0", "--quiet"},
      std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("is not empty and holds no run"));
  EXPECT_EQ(read_file(dir / "mine" / "notes.txt"), "my notes\n");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir / "mine"))
    left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"notes.txt"});
}

}  // namespace
}  // namespace sinew::test
