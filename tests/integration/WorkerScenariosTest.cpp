// A real sinew-worker against a scripted master: the master sends each
// scenario to a session once, with the first task of it, so the worker must
// keep every scenario of the session, however many a study's runs bring and
// however their tasks interleave (worker/src/WorkerLoop.cpp, ScenarioCache).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "sinew/common/Config.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// The quickstart's scenario as a master compiles it, with one key changed.
v1::ScenarioConfig scenario_with(const std::string& key, const std::string& value) {
  const auto config = load_experiment(quickstart(), {{key, value}});
  return compile_scenario(config.scenario());
}

double simulated_time(const v1::Result& r) {
  for (const auto& m : r.metrics()) {
    if (m.name() == "simulated_time")
      return m.value();
  }
  return -1.0;
}

// The master's side of one session with a worker process.
class ScriptedMaster {
 public:
  explicit ScriptedMaster(const std::string& endpoint) : socket_(ctx_, zmq::socket_type::router) {
    socket_.set(zmq::sockopt::linger, 0);
    socket_.set(zmq::sockopt::rcvtimeo, 60000);
    socket_.bind(endpoint);
  }

  // Waits for the worker's hello and welcomes it.
  void welcome() {
    const v1::Envelope hello = receive();
    ASSERT_TRUE(hello.has_hello());
    v1::Envelope w;
    w.mutable_welcome()->set_run_id("scripted");
    send(w);
  }

  // Trial `trial` of scenario `index`: carries the scenario only if
  // `with_scenario` (the first task of it this session gets).
  void send_task(const v1::ScenarioConfig& scenario, std::uint32_t index, std::uint32_t trial,
                 bool with_scenario) {
    v1::Envelope env;
    v1::Task* t = env.mutable_task();
    t->mutable_id()->set_individual(index);
    t->mutable_id()->set_trial(trial);
    t->set_scenario_hash(scenario_hash(scenario));
    if (with_scenario)
      *t->mutable_scenario() = scenario;
    for (const GeneSpec& g : gene_layout(scenario).genes)
      t->mutable_genome()->add_genes((g.lo + g.hi) / 2);
    t->set_seed(1000 + index);
    send(env);
  }

  // The next result; heartbeats are skipped.
  v1::Result next_result() {
    while (true) {
      v1::Envelope env = receive();
      if (env.has_result())
        return env.result();
      EXPECT_TRUE(env.has_heartbeat()) << env.ShortDebugString();
    }
  }

 private:
  v1::Envelope receive() {
    std::vector<zmq::message_t> frames;
    const auto got = zmq::recv_multipart(socket_, std::back_inserter(frames));
    if (!got || frames.size() != 3) {
      ADD_FAILURE() << "no message from the worker";
      return {};
    }
    identity_ = frames[0].to_string();
    v1::Envelope env;
    EXPECT_EQ(
        decode_envelope(frames[1].to_string_view(), frames[2].to_string_view(), 64u << 20, env),
        DecodeStatus::kOk);
    return env;
  }

  void send(const v1::Envelope& env) {
    const std::string body = encode_envelope(env);
    std::array<zmq::const_buffer, 3> frames = {zmq::buffer(identity_), zmq::buffer(kProtocolHeader),
                                               zmq::buffer(body)};
    zmq::send_multipart(socket_, frames);
  }

  zmq::context_t ctx_{1};
  zmq::socket_t socket_;
  std::string identity_;
};

TEST(WorkerScenarios, TasksOfTwentyScenariosInterleavedAreAllAnswered) {
  const fs::path dir = scratch_dir("worker-scenarios");
  const std::string endpoint = loopback_endpoint(41);
  ScriptedMaster master(endpoint);
  Background worker({sinew::test::worker(), "--connect", endpoint}, dir / "worker.log");
  master.welcome();
  // 20 scenarios (more than the 8 a worker once kept), told apart by their
  // duration: 1 to 20 steps of 5 ms. Three rounds, each task of every
  // scenario in turn; only the first round's tasks carry their scenario.
  constexpr std::uint32_t kScenarios = 20;
  std::vector<v1::ScenarioConfig> scenarios;
  for (std::uint32_t i = 0; i < kScenarios; ++i)
    scenarios.push_back(scenario_with("scenario.duration", std::to_string(0.005 * (i + 1))));
  for (std::uint32_t round = 0; round < 3; ++round) {
    for (std::uint32_t i = 0; i < kScenarios; ++i)
      master.send_task(scenarios[i], i, round, round == 0);
  }
  std::map<std::uint32_t, std::vector<double>> fitness;  // by scenario, one per round
  for (std::uint32_t n = 0; n < 3 * kScenarios; ++n) {
    const v1::Result r = master.next_result();
    const std::uint32_t i = r.id().individual();
    ASSERT_LT(i, kScenarios);
    ASSERT_EQ(r.outcome(), v1::OUTCOME_OK)
        << "scenario " << i << " round " << r.id().trial() << ": " << r.error();
    // Evaluated in its own scenario: i + 1 steps.
    EXPECT_NEAR(simulated_time(r), 0.005 * (i + 1), 1e-9) << "scenario " << i;
    fitness[i].push_back(r.fitness());
  }
  for (const auto& [i, f] : fitness) {
    ASSERT_EQ(f.size(), 3u);
    EXPECT_EQ(f[0], f[1]) << "scenario " << i;
    EXPECT_EQ(f[0], f[2]) << "scenario " << i;
  }
}

TEST(WorkerScenarios, PastItsLimitAWorkerRefusesANewScenarioAndSaysWhy) {
  const fs::path dir = scratch_dir("worker-scenario-limit");
  const std::string endpoint = loopback_endpoint(43);
  ScriptedMaster master(endpoint);
  Background worker({sinew::test::worker(), "--connect", endpoint}, dir / "worker.log");
  master.welcome();
  // kMaxWorkerScenarios (1024) + 1 scenarios of one step, told apart by a
  // switch that changes only their hash.
  constexpr std::uint32_t kLimit = 1024;
  auto one_step = load_experiment(quickstart(), {{"scenario.duration", "0.005"}});
  for (std::uint32_t i = 0; i <= kLimit; ++i) {
    v1::ScenarioConfig s = compile_scenario(one_step.scenario());
    s.mutable_fault_injection()->set_crash_gene_above(1e6 + i);
    master.send_task(s, i, 0, true);
    const v1::Result r = master.next_result();
    ASSERT_EQ(r.id().individual(), i);
    if (i < kLimit) {
      ASSERT_EQ(r.outcome(), v1::OUTCOME_OK) << "scenario " << i << ": " << r.error();
    } else {
      EXPECT_EQ(r.outcome(), v1::OUTCOME_INTERNAL_ERROR);
      EXPECT_THAT(r.error(), HasSubstr("already holds 1024 scenarios for this master session"));
    }
  }
  worker.signal(SIGTERM);
  EXPECT_EQ(worker.wait(10s), 0);
  EXPECT_THAT(read_file(dir / "worker.log"),
              HasSubstr("already holds 1024 scenarios for this master session (its limit)"));
}

}  // namespace
}  // namespace sinew::test
