// CURVE encryption and the allowlist, with real processes on loopback.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <fstream>
#include <thread>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using namespace std::chrono_literals;

class Curve : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir(std::string("curve-") +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    for (const char* name : {"master", "good", "stranger"}) {
      const auto r = run_program({sinew(), "keygen", (dir_ / name).string()});
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    std::ofstream(dir_ / "allowed.txt") << "# workers allowed to join\n"
                                        << read_file(dir_ / "good.pub");
    endpoint_ = loopback_endpoint(41);
  }

  std::vector<std::string> master_args(const fs::path& out, int workers) const {
    return {sinew(),
            "run",
            (source_dir() / "configs" / "quickstart.yaml").string(),
            "--generations",
            "2",
            "--set",
            "ga.population=10",
            "--workers",
            std::to_string(workers),
            "--bind",
            endpoint_,
            "--curve-key",
            (dir_ / "master.key").string(),
            "--allow-workers",
            (dir_ / "allowed.txt").string(),
            "--out",
            out.string(),
            "--quiet"};
  }
  std::vector<std::string> worker_args(const std::string& key) const {
    return {worker(),
            "--connect",
            endpoint_,
            "--id",
            key,
            "--curve-key",
            (dir_ / (key + ".key")).string(),
            "--master-key",
            (dir_ / "master.pub").string()};
  }

  fs::path dir_;
  std::string endpoint_;
};

TEST_F(Curve, KeyFilesAreWrittenPrivately) {
  EXPECT_EQ(fs::status(dir_ / "master.key").permissions() & fs::perms::others_read,
            fs::perms::none);
  EXPECT_THAT(read_file(dir_ / "master.key"), HasSubstr("secret = "));
  EXPECT_EQ(read_file(dir_ / "master.pub").size(), 41u);  // 40 Z85 characters and a newline
}

TEST_F(Curve, AllowedWorkerWorksAndUnknownOrPlaintextWorkersGetNothing) {
  Background master(master_args(dir_ / "run", 0), dir_ / "master.log");
  Background stranger(worker_args("stranger"), dir_ / "stranger.log");
  Background plaintext({worker(), "--connect", endpoint_, "--id", "plain"}, dir_ / "plain.log");
  // The stranger is refused during its handshake (give slow machines time).
  std::string early;
  for (int i = 0; i < 200 && early.find("refused a worker") == std::string::npos; ++i) {
    std::this_thread::sleep_for(50ms);
    early = read_file(dir_ / "run" / "log.txt");
  }
  EXPECT_THAT(early, HasSubstr("refused a worker with an unknown CURVE key"));
  std::this_thread::sleep_for(500ms);
  // Neither has been welcomed, so the run has not started.
  EXPECT_FALSE(fs::exists(dir_ / "run" / "champions" / "gen_00000.json"));
  early = read_file(dir_ / "run" / "log.txt");
  EXPECT_THAT(early, Not(HasSubstr("joined")));

  Background good(worker_args("good"), dir_ / "good.log");
  ASSERT_EQ(master.wait(60s), 0) << read_file(dir_ / "master.log");
  const std::string log = read_file(dir_ / "run" / "log.txt");
  EXPECT_THAT(log, HasSubstr("worker good joined"));
  EXPECT_THAT(log, Not(HasSubstr("worker stranger joined")));
  EXPECT_THAT(log, Not(HasSubstr("worker plain joined")));
  EXPECT_THAT(log, HasSubstr("CURVE on"));
  EXPECT_THAT(read_file(dir_ / "stranger.log"), Not(HasSubstr("welcomed")));
  EXPECT_THAT(read_file(dir_ / "plain.log"), Not(HasSubstr("welcomed")));
}

TEST_F(Curve, RefusedWorkersSayWhyAndStop) {
  Background master(master_args(dir_ / "run", 0), dir_ / "master.log");
  Background stranger(worker_args("stranger"), dir_ / "stranger.log");
  Background plaintext({worker(), "--connect", endpoint_, "--id", "plain"}, dir_ / "plain.log");
  // Retrying cannot fix a key the master does not allow, or plaintext
  // against CURVE: each says so and exits 1 after a few refused handshakes.
  EXPECT_EQ(stranger.wait(60s), 1);
  EXPECT_EQ(plaintext.wait(60s), 1);
  EXPECT_THAT(read_file(dir_ / "stranger.log"),
              HasSubstr("the master refused this worker's CURVE key (ZAP status 400)"));
  EXPECT_THAT(read_file(dir_ / "stranger.log"), HasSubstr("giving up after 3 failed handshakes"));
  EXPECT_THAT(read_file(dir_ / "plain.log"),
              HasSubstr("the master speaks CURVE: give this worker --curve-key and --master-key"));
  master.signal(SIGTERM);
  EXPECT_EQ(master.wait(10s), 130);
}

TEST_F(Curve, AWrongMasterKeyIsNamedAndTheWorkerStops) {
  Background master(master_args(dir_ / "run", 0), dir_ / "master.log");
  auto args = worker_args("good");
  args.back() = (dir_ / "stranger.pub").string();  // not the master's public key
  Background w(args, dir_ / "good.log");
  EXPECT_EQ(w.wait(60s), 1);
  EXPECT_THAT(read_file(dir_ / "good.log"),
              HasSubstr("--master-key is not its public key (the security handshake failed"));
  EXPECT_THAT(read_file(dir_ / "good.log"), HasSubstr("giving up after 3 failed handshakes"));
  master.signal(SIGTERM);
  EXPECT_EQ(master.wait(10s), 130);
}

TEST_F(Curve, AWorkerBehindARelayWaitsForItsMasterToComeUp) {
  // An ssh tunnel, a port forward or a proxy accepts the worker's connection
  // and closes it while the master is down (not started yet, restarting):
  // the handshake fails, but nothing is wrong with the keys, so the worker
  // must wait for the master as it does when nothing listens.
  const std::string relay_port = loopback_endpoint(43).substr(std::string("tcp://").size());
  Background relay({delay_relay(), "--listen", relay_port, "--to",
                    endpoint_.substr(std::string("tcp://").size())},
                   dir_ / "relay.log");
  auto args = worker_args("good");
  args[2] = "tcp://" + relay_port;
  args.insert(args.end(), {"--heartbeat-ms", "100"});
  Background w(args, dir_ / "good.log");
  std::this_thread::sleep_for(3s);  // dozens of closed connections
  ASSERT_EQ(w.wait(0ms), -1) << read_file(dir_ / "good.log");
  EXPECT_THAT(read_file(dir_ / "good.log"), Not(HasSubstr("CURVE")));
  Background master(master_args(dir_ / "run", 0), dir_ / "master.log");
  ASSERT_EQ(master.wait(60s), 0) << read_file(dir_ / "master.log");
  EXPECT_THAT(read_file(dir_ / "run" / "log.txt"), HasSubstr("worker good joined"));
  EXPECT_THAT(read_file(dir_ / "good.log"),
              HasSubstr("closed the connection before the master answered"));
}

TEST_F(Curve, AMasterBeyondLoopbackWithoutCurveRefusesToStart) {
  for (const std::string command : {"run", "experiment"}) {
    const std::string config =
        command == "run" ? (source_dir() / "configs" / "quickstart.yaml").string()
                         : (source_dir() / "configs" / "chapter6" / "study.plan.yaml").string();
    const auto r = run_program({sinew(), command, config, "--workers", "0", "--bind",
                                "tcp://0.0.0.0:5", "--out", (dir_ / command).string()});
    EXPECT_EQ(r.exit_code, 2) << command;
    EXPECT_THAT(r.err, HasSubstr("--bind tcp://0.0.0.0:5 reaches beyond loopback without "
                                 "encryption"));
    EXPECT_THAT(r.err, HasSubstr("--curve-key KEY --allow-workers FILE"));
    EXPECT_THAT(r.err, HasSubstr("--insecure"));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / command)) << command;
  }
}

TEST_F(Curve, AStudyRunsEncrypted) {
  std::ofstream(dir_ / "plan.yaml")
      << "name: curve-study\nreplicates: 1\ntreatments:\n"
      << "  - name: q\n    config: " << (source_dir() / "configs" / "quickstart.yaml").string()
      << "\n";
  auto args = master_args(dir_ / "unused", 1);
  args[1] = "experiment";
  args[2] = (dir_ / "plan.yaml").string();
  args[std::find(args.begin(), args.end(), "--out") - args.begin() + 1] = (dir_ / "study").string();
  const auto r = run_program(args);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  // The study's master says so in the study's log; its run has a log of its own.
  EXPECT_THAT(read_file(dir_ / "study" / "log.txt"), HasSubstr("CURVE on"));
  EXPECT_THAT(read_file(dir_ / "study" / "q" / "seed_1" / "log.txt"), HasSubstr("gen 1 (2/2)"));
}

TEST_F(Curve, LocalWorkersGetKeysOfTheirOwnAndResultsMatchPlaintext) {
  const auto encrypted = run_program(master_args(dir_ / "encrypted", 2));
  ASSERT_EQ(encrypted.exit_code, 0) << encrypted.err;
  const auto plain =
      run_program({sinew(), "run", (source_dir() / "configs" / "quickstart.yaml").string(),
                   "--generations", "2", "--set", "ga.population=10", "--workers", "1", "--out",
                   (dir_ / "plain").string(), "--quiet"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  expect_same_outputs(dir_ / "encrypted", dir_ / "plain");
  EXPECT_FALSE(fs::exists(dir_ / "encrypted" / "workers" / "master.key"));
}

TEST_F(Curve, MalformedKeyFilesAreNamed) {
  std::ofstream(dir_ / "bad.key") << "public = short\n";
  auto args = master_args(dir_ / "bad", 0);
  args[std::find(args.begin(), args.end(), "--curve-key") - args.begin() + 1] =
      (dir_ / "bad.key").string();
  const auto r = run_program(args);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.key: line 1"));
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

}  // namespace
}  // namespace sinew::test
