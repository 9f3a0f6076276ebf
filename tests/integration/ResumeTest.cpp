// Checkpoints and --resume with real processes: a run stopped by SIGINT, or
// killed with SIGKILL, and resumed, ends byte-identical to one never stopped.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <thread>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

std::vector<std::string> run_args(const fs::path& out) {
  return {sinew(),
          "run",
          (source_dir() / "configs" / "quickstart.yaml").string(),
          "--generations",
          "8",
          "--set",
          "ga.population=16",
          "--set",
          "checkpoint_every=2",
          "--workers",
          "2",
          "--out",
          out.string(),
          "--quiet"};
}

// Waits until the run has recorded at least `n` generations.
bool wait_for_rows(const fs::path& csv, int n, std::chrono::seconds limit = 60s) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (fs::exists(csv) && csv_rows(csv) >= n)
      return true;
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

class Resume : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    reference_ = new fs::path(scratch_dir("resume-reference") / "run");
    const auto r = run_program(run_args(*reference_));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(csv_rows(*reference_ / "generations.csv"), 8);
  }
  static void TearDownTestSuite() { delete reference_; }
  static fs::path* reference_;
};
fs::path* Resume::reference_ = nullptr;

TEST_F(Resume, AfterSigintContinuesExactly) {
  const fs::path dir = scratch_dir("resume-sigint") / "run";
  Background master(run_args(dir), dir.parent_path() / "master.log");
  ASSERT_TRUE(wait_for_rows(dir / "generations.csv", 3));
  master.signal(SIGINT);
  EXPECT_EQ(master.wait(30s), 130) << read_file(dir.parent_path() / "master.log");
  ASSERT_TRUE(fs::exists(dir / "checkpoint.pb"));
  EXPECT_LT(csv_rows(dir / "generations.csv"), 8);

  const auto resumed = run_program({sinew(), "run", "--resume", dir.string(), "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(expect_same_outputs(*reference_, dir), 2 + 9);
  EXPECT_EQ(read_file(*reference_ / "checkpoint.pb"), read_file(dir / "checkpoint.pb"));
}

TEST_F(Resume, AfterSigkillContinuesExactly) {
  const fs::path dir = scratch_dir("resume-sigkill") / "run";
  {
    Background master(run_args(dir), dir.parent_path() / "master.log");
    // Past a checkpoint (every 2 generations), before the end.
    ASSERT_TRUE(wait_for_rows(dir / "generations.csv", 5));
    master.signal(SIGKILL);
    EXPECT_EQ(master.wait(10s), 128 + SIGKILL);
  }
  ASSERT_TRUE(fs::exists(dir / "checkpoint.pb"));
  const auto resumed = run_program({sinew(), "run", "--resume", dir.string(), "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(expect_same_outputs(*reference_, dir), 2 + 9);
}

TEST_F(Resume, ExternalWorkerServesTheRestartedMaster) {
  const fs::path dir = scratch_dir("resume-external") / "run";
  const std::string endpoint = loopback_endpoint(__LINE__);
  auto args = run_args(dir);
  args[std::find(args.begin(), args.end(), "--workers") - args.begin() + 1] = "0";
  args.insert(args.end(), {"--bind", endpoint});
  // One worker for both masters: it must notice the first is gone and say
  // hello to the second.
  Background w({worker(), "--connect", endpoint, "--id", "survivor", "--heartbeat-ms", "100"},
               dir.parent_path() / "worker.log");
  {
    Background master(args, dir.parent_path() / "master1.log");
    ASSERT_TRUE(wait_for_rows(dir / "generations.csv", 3));
    master.signal(SIGKILL);
    EXPECT_EQ(master.wait(10s), 128 + SIGKILL);
  }
  std::vector<std::string> resume = {sinew(), "run",    "--resume", dir.string(), "--workers",
                                     "0",     "--bind", endpoint,   "--quiet"};
  const auto resumed = run_program(resume, 120s);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err << read_file(dir.parent_path() / "worker.log");
  expect_same_outputs(*reference_, dir);
  const std::string log = read_file(dir / "log.txt");
  ASSERT_NE(log.find("worker survivor joined"), std::string::npos);
  EXPECT_NE(log.find("worker survivor joined"), log.rfind("worker survivor joined"))
      << "the worker should have joined both masters";
  w.signal(SIGTERM);
  EXPECT_EQ(w.wait(10s), 0);
}

TEST_F(Resume, ARunStoppedBeforeItsFirstCheckpointStartsAgain) {
  // SIGKILL in generation 0 (the directory exists, nothing recorded), then
  // SIGINT in generation 1 (a row recorded, no checkpoint yet): each time
  // --resume, as the message at Ctrl-C says, continues to the same end.
  const fs::path dir = scratch_dir("resume-early") / "run";
  {
    Background master(run_args(dir), dir.parent_path() / "master1.log");
    const auto end = std::chrono::steady_clock::now() + 60s;
    while (!fs::exists(dir / "config.yaml") && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(1ms);
    master.signal(SIGKILL);
    EXPECT_EQ(master.wait(10s), 128 + SIGKILL);
  }
  ASSERT_TRUE(fs::exists(dir / "config.yaml"));
  ASSERT_FALSE(fs::exists(dir / "checkpoint.pb"));
  auto resume = std::vector<std::string>{sinew(), "run", "--resume", dir.string(), "--quiet"};
  {
    Background again(resume, dir.parent_path() / "master2.log");
    ASSERT_TRUE(wait_for_rows(dir / "generations.csv", 1));
    again.signal(SIGINT);
    EXPECT_EQ(again.wait(30s), 130);
  }
  const std::string log = read_file(dir.parent_path() / "master2.log");
  EXPECT_THAT(log, HasSubstr("no checkpoint yet; starting again from generation 0"));
  EXPECT_THAT(log, HasSubstr("interrupted after generation "));
  EXPECT_THAT(log, HasSubstr("continue with: sinew run --resume " + dir.string()));
  const auto resumed = run_program(resume);
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(expect_same_outputs(*reference_, dir), 2 + 9);
  EXPECT_EQ(read_file(*reference_ / "checkpoint.pb"), read_file(dir / "checkpoint.pb"));
}

TEST_F(Resume, ExtendsAFinishedRunAsIfStartedLonger) {
  const fs::path dir = scratch_dir("resume-extend") / "run";
  auto args = run_args(dir);
  args[std::find(args.begin(), args.end(), "--generations") - args.begin() + 1] = "5";
  ASSERT_EQ(run_program(args).exit_code, 0);
  ASSERT_EQ(csv_rows(dir / "generations.csv"), 5);

  const auto shorter =
      run_program({sinew(), "run", "--resume", dir.string(), "--generations", "3", "--quiet"});
  EXPECT_EQ(shorter.exit_code, 2);
  EXPECT_THAT(shorter.err, HasSubstr("has 5 generations; a resumed run can be extended, not "
                                     "shortened"));
  EXPECT_EQ(csv_rows(dir / "generations.csv"), 5);

  const auto longer =
      run_program({sinew(), "run", "--resume", dir.string(), "--generations", "8", "--quiet"});
  ASSERT_EQ(longer.exit_code, 0) << longer.err;
  // config.yaml (now 8 generations), every row, every champion, the checkpoint.
  EXPECT_EQ(expect_same_outputs(*reference_, dir), 2 + 9);
  EXPECT_EQ(read_file(*reference_ / "checkpoint.pb"), read_file(dir / "checkpoint.pb"));
}

// Runs 5 of the reference's 8 generations into `dir`, then rewrites one line
// of its config.yaml.
void run_five_and_edit(const fs::path& dir, const std::string& line, const std::string& by) {
  auto args = run_args(dir);
  args[std::find(args.begin(), args.end(), "--generations") - args.begin() + 1] = "5";
  ASSERT_EQ(run_program(args).exit_code, 0);
  std::string yaml = read_file(dir / "config.yaml");
  const auto at = yaml.find(line);
  ASSERT_NE(at, std::string::npos) << yaml;
  yaml.replace(at, line.size(), by);
  std::ofstream(dir / "config.yaml") << yaml;
}

TEST_F(Resume, AConfigWrittenBeforeAKeyExistedResumes) {
  // An earlier version's config.yaml lacks the keys added since; read back,
  // they take their defaults, and the run is the same run (that its
  // checkpoint's hash does not see them: ConfigIdentity tests).
  const fs::path dir = scratch_dir("resume-older-config") / "run";
  run_five_and_edit(dir, "  tournament_size: 2\n", "");  // 2 is the default
  const auto r =
      run_program({sinew(), "run", "--resume", dir.string(), "--generations", "8", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(expect_same_outputs(*reference_, dir), 2 + 9);
  EXPECT_EQ(read_file(*reference_ / "checkpoint.pb"), read_file(dir / "checkpoint.pb"));
}

TEST_F(Resume, AChangedValueIsRefusedAndNothingIsWritten) {
  const fs::path dir = scratch_dir("resume-changed-config") / "run";
  run_five_and_edit(dir, "  mutation_rate: 0.025\n", "  mutation_rate: 0.03\n");
  const std::string yaml = read_file(dir / "config.yaml");
  const std::string checkpoint = read_file(dir / "checkpoint.pb");
  for (const char* generations : {"5", "8"}) {
    SCOPED_TRACE(generations);
    const auto r = run_program(
        {sinew(), "run", "--resume", dir.string(), "--generations", generations, "--quiet"});
    EXPECT_NE(r.exit_code, 0);
    EXPECT_THAT(r.err, HasSubstr("checkpoint.pb: belongs to another config than"));
    EXPECT_EQ(read_file(dir / "config.yaml"), yaml);  // not extended to 8
    EXPECT_EQ(read_file(dir / "checkpoint.pb"), checkpoint);
    EXPECT_EQ(csv_rows(dir / "generations.csv"), 5);
  }
}

TEST_F(Resume, RefusesWhatItCannotResume) {
  const fs::path dir = scratch_dir("resume-bad");
  const auto none = run_program({sinew(), "run", "--resume", (dir / "missing").string()});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.err, HasSubstr("not a run directory (no config.yaml to resume from)"));
  const auto mixed = run_program({sinew(), "run", "--resume", reference_->string(), "--seed", "4"});
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_THAT(mixed.err, HasSubstr("--resume takes the run's own config"));
}

// A small study: 1 treatment x 2 replicates of 5 short generations, a
// checkpoint after each.
fs::path write_small_plan(const fs::path& dir) {
  const fs::path plan = dir / "small.plan.yaml";
  std::ofstream(plan) << "name: small\nreplicates: 2\ntreatments:\n  - name: dmm\n    config: "
                      << (source_dir() / "configs" / "quickstart.yaml").string()
                      << "\n    set: [generations=5, ga.population=8, checkpoint_every=1, "
                         "scenario.duration=10]\n";
  return plan;
}

std::vector<std::string> study_args(const fs::path& plan, const fs::path& out) {
  return {sinew(), "experiment", plan.string(), "-o", out.string(), "--workers", "1", "--quiet"};
}

// Both runs of the small study (config, rows, champions, checkpoint) and
// its summary equal.
void expect_same_small_study(const fs::path& reference, const fs::path& out) {
  for (const char* seed : {"seed_1", "seed_2"}) {
    SCOPED_TRACE(seed);
    EXPECT_EQ(expect_same_outputs(reference / "dmm" / seed, out / "dmm" / seed), 2 + 6);
    EXPECT_EQ(read_file(reference / "dmm" / seed / "checkpoint.pb"),
              read_file(out / "dmm" / seed / "checkpoint.pb"));
  }
  EXPECT_EQ(read_file(reference / "summary.csv"), read_file(out / "summary.csv"));
}

// Any *.tmp under `dir`: a checkpoint (or champion, CSV) being written.
bool writing_something(const fs::path& dir) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->path().extension() == ".tmp")
      return true;
  }
  return false;
}

TEST(StudyResume, KilledAtRandomMomentsTheSameCommandFinishesIt) {
  const fs::path dir = scratch_dir("study-kill");
  const fs::path plan = write_small_plan(dir);
  const auto reference = run_program(study_args(plan, dir / "reference"));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  const fs::path out = dir / "killed";
  std::mt19937 rng(20261217);  // the moments are random, and the same every time
  std::uniform_int_distribution<int> delay_ms(0, 700);
  int kills = 0;
  bool caught_writing = false;
  for (int attempt = 0; attempt < 8; ++attempt) {
    Background study(study_args(plan, out), dir / ("attempt" + std::to_string(attempt) + ".log"));
    if (attempt == 3) {
      // Wait for a file being written (a checkpoint, most likely) and kill then.
      const auto end = std::chrono::steady_clock::now() + 10s;
      while (!writing_something(out) && std::chrono::steady_clock::now() < end)
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      caught_writing = writing_something(out);
    } else {
      // The first attempts start at 0 ms: before the first run, inside its generation 0.
      std::this_thread::sleep_for(
          std::chrono::milliseconds(attempt < 2 ? 30 * attempt : delay_ms(rng)));
    }
    study.signal(SIGKILL);
    const int code = study.wait(20s);
    kills += code == 128 + SIGKILL;
    if (code == 0)
      break;  // it finished before the kill
  }
  EXPECT_GE(kills, 3) << "the study finished too fast to be killed";
  // What a kill while writing the checkpoint leaves: the old one, and a
  // temporary file cut short.
  if (fs::exists(out / "dmm" / "seed_1" / "checkpoint.pb")) {
    std::ofstream(out / "dmm" / "seed_1" / "checkpoint.pb.tmp") << "\x08";
  }
  const auto finished = run_program(study_args(plan, out));
  ASSERT_EQ(finished.exit_code, 0) << finished.out << finished.err;
  expect_same_small_study(dir / "reference", out);
  RecordProperty("killed_while_writing", caught_writing ? "yes" : "no");
}

TEST(StudyResume, MoreGenerationsExtendAFinishedStudyAsIfStartedLonger) {
  const fs::path dir = scratch_dir("study-extend");
  const fs::path plan = write_small_plan(dir);  // 5 generations
  const auto reference = run_program(study_args(plan, dir / "reference"));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  const fs::path out = dir / "extended";
  auto shorter = study_args(plan, out);
  shorter.insert(shorter.end(), {"-g", "3"});
  ASSERT_EQ(run_program(shorter).exit_code, 0);
  ASSERT_EQ(csv_rows(out / "dmm" / "seed_1" / "generations.csv"), 3);

  const auto longer = run_program(study_args(plan, out));  // the plan's 5
  ASSERT_EQ(longer.exit_code, 0) << longer.out << longer.err;
  expect_same_small_study(dir / "reference", out);

  auto fewer = study_args(plan, out);
  fewer.insert(fewer.end(), {"-g", "4"});
  const auto refused = run_program(fewer);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_THAT(refused.err, HasSubstr("has 5 generations; --generations can only extend it"));
  EXPECT_EQ(csv_rows(out / "dmm" / "seed_1" / "generations.csv"), 5);
}

TEST(StudyResume, AnOutDirectoryOfOtherFilesIsRefused) {
  const fs::path dir = scratch_dir("study-out");
  const fs::path plan = write_small_plan(dir);
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "notes.txt") << "my notes\n";
  const auto r = run_program(study_args(plan, dir / "mine"), std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("mine: holds other files and no study (no plan.yaml)"));
  EXPECT_EQ(read_file(dir / "mine" / "notes.txt"), "my notes\n");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir / "mine"))
    left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"notes.txt"});

  // A study's own directory is one: it records its plan and runs again.
  const auto study = run_program(study_args(plan, dir / "study"));
  ASSERT_EQ(study.exit_code, 0) << study.err;
  EXPECT_THAT(read_file(dir / "study" / "plan.yaml"), HasSubstr("name: \"small\""));
  EXPECT_EQ(run_program(study_args(plan, dir / "study")).exit_code, 0);

  // Killed while writing its plan, a study leaves only a cut-short
  // plan.yaml.tmp: the same command begins it.
  fs::create_directories(dir / "cut");
  std::ofstream(dir / "cut" / "plan.yaml.tmp") << "name: \"sm";
  const auto cut = run_program(study_args(plan, dir / "cut"));
  ASSERT_EQ(cut.exit_code, 0) << cut.err;
  EXPECT_THAT(read_file(dir / "cut" / "plan.yaml"), HasSubstr("name: \"small\""));
  EXPECT_FALSE(fs::exists(dir / "cut" / "plan.yaml.tmp"));
  // Beside another file, it is still not a study.
  std::ofstream(dir / "mine" / "plan.yaml.tmp") << "name: \"sm";
  EXPECT_EQ(run_program(study_args(plan, dir / "mine"), std::chrono::seconds(30)).exit_code, 2);
}

// The chapter 5 GA (ring selection, single-point crossover) with the hopper,
// whose shape follows the genome: stopped after its second generation and
// resumed, it ends as a run never stopped, and as one with two workers.
TEST(ResumeHopper, RingSelectionResumesExactly) {
  const fs::path dir = scratch_dir("resume-hopper");
  auto args = [](const fs::path& out, int workers) {
    return std::vector<std::string>{
        sinew(),
        "run",
        (source_dir() / "configs" / "chapter5" / "hopper_evolved_tail.yaml").string(),
        "--generations",
        "8",
        "--set",
        "ga.population=12",
        "--set",
        "ga.ring_radius=2",
        "--set",
        "scenario.duration=0.3",
        "--set",
        "checkpoint_every=1",
        "--workers",
        std::to_string(workers),
        "--out",
        out.string(),
        "--quiet"};
  };
  const auto whole = run_program(args(dir / "whole", 1));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  Background master(args(dir / "cut", 1), dir / "cut.log");
  ASSERT_TRUE(wait_for_rows(dir / "cut" / "generations.csv", 2));
  master.signal(SIGINT);
  ASSERT_EQ(master.wait(60s), 130) << read_file(dir / "cut.log");
  ASSERT_LT(csv_rows(dir / "cut" / "generations.csv"), 8);
  const auto resumed = run_program({sinew(), "run", "--resume", (dir / "cut").string(), "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(expect_same_outputs(dir / "whole", dir / "cut"), 2 + 9);
  const auto two = run_program(args(dir / "two", 2));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(expect_same_outputs(dir / "whole", dir / "two"), 2 + 9);
}

// Chapter 4's treatment 3 with every individual recorded: stopped by SIGINT
// and resumed, individuals.csv ends byte-identical to a run never stopped,
// and to one with two workers; it holds a row per individual in order.
TEST(ResumeAmphibian, IndividualsCsvResumesExactly) {
  const fs::path dir = scratch_dir("resume-amphibian");
  auto args = [](const fs::path& out, int workers) {
    return std::vector<std::string>{sinew(),
                                    "run",
                                    (source_dir() / "configs" / "chapter4" / "both.yaml").string(),
                                    "--generations",
                                    "8",
                                    "--set",
                                    "ga.population=10",
                                    "--set",
                                    "scenario.duration=0.3",
                                    "--set",
                                    "checkpoint_every=1",
                                    "--workers",
                                    std::to_string(workers),
                                    "--out",
                                    out.string(),
                                    "--quiet"};
  };
  const auto whole = run_program(args(dir / "whole", 1));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const std::string rows = read_file(dir / "whole" / "individuals.csv");
  EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 1 + 8 * 10);
  EXPECT_THAT(rows, HasSubstr("generation,individual,outcome,fitness,fin_height,fin_width,"
                              "body_width,arm_width,fin_friction,land_frequency,land_high_deg,"
                              "land_low_deg,water_frequency,water_high_deg,water_low_deg,"
                              "land_distance,water_distance\n0,0,ok,"));
  EXPECT_THAT(rows, HasSubstr("\n7,9,"));
  Background master(args(dir / "cut", 1), dir / "cut.log");
  ASSERT_TRUE(wait_for_rows(dir / "cut" / "generations.csv", 2));
  master.signal(SIGINT);
  ASSERT_EQ(master.wait(60s), 130) << read_file(dir / "cut.log");
  ASSERT_LT(csv_rows(dir / "cut" / "generations.csv"), 8);
  const auto resumed = run_program({sinew(), "run", "--resume", (dir / "cut").string(), "--quiet"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(read_file(dir / "cut" / "individuals.csv"), rows);
  expect_same_outputs(dir / "whole", dir / "cut");
  const auto two = run_program(args(dir / "two", 2));
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(read_file(dir / "two" / "individuals.csv"), rows);
}

}  // namespace
}  // namespace sinew::test
