#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include "sinew/common/Config.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Scenario.hpp"

namespace sinew {
namespace {

using google::protobuf::util::MessageDifferencer;

v1::Envelope round_trip(const v1::Envelope& in) {
  const std::string bytes = encode_envelope(in);
  v1::Envelope out;
  EXPECT_EQ(decode_envelope(kProtocolHeader, bytes, 1 << 20, out), DecodeStatus::kOk);
  EXPECT_TRUE(MessageDifferencer::Equals(in, out)) << in.DebugString();
  return out;
}

v1::Task sample_task() {
  v1::Task t;
  t.mutable_id()->set_generation(3);
  t.mutable_id()->set_individual(41);
  t.mutable_id()->set_trial(1);
  t.mutable_id()->set_attempt(2);
  t.set_seed(0xfeedbeefcafef00dULL);
  *t.mutable_scenario() = compile_scenario(parse_experiment("", "t").scenario());
  t.set_scenario_hash(scenario_hash(t.scenario()));
  t.mutable_genome()->set_id(77);
  for (int i = 0; i < 128; ++i)
    t.mutable_genome()->add_genes(0.001 * i - 0.05);
  return t;
}

TEST(Protocol, EveryMessageRoundTrips) {
  v1::Envelope hello;
  auto* h = hello.mutable_hello();
  h->set_protocol_version(kProtocolVersion);
  h->set_worker_id("w1");
  h->set_host("host");
  h->set_pid(1234);
  h->set_slots(2);
  h->add_capabilities("dmm");
  round_trip(hello);

  v1::Envelope welcome;
  welcome.mutable_welcome()->set_run_id("run");
  welcome.mutable_welcome()->set_heartbeat_interval_ms(500);
  welcome.mutable_welcome()->set_liveness(4);
  round_trip(welcome);

  v1::Envelope reject;
  reject.mutable_reject()->set_reason("wrong version");
  reject.mutable_reject()->set_retry(true);
  round_trip(reject);

  v1::Envelope task;
  *task.mutable_task() = sample_task();
  round_trip(task);

  v1::Envelope result;
  auto* r = result.mutable_result();
  *r->mutable_id() = sample_task().id();
  r->set_outcome(v1::OUTCOME_UNSTABLE);
  r->set_fitness(1.5);
  auto* m = r->add_metrics();
  m->set_name("distance");
  m->set_value(0.25);
  r->set_error("blew up");
  r->set_wall_seconds(0.02);
  round_trip(result);

  v1::Envelope heartbeat;
  heartbeat.mutable_heartbeat();
  round_trip(heartbeat);

  v1::Envelope goodbye;
  goodbye.mutable_goodbye()->set_reason("done");
  round_trip(goodbye);
}

TEST(Protocol, ChampionRecordAndConfigRoundTrip) {
  v1::ChampionRecord c;
  c.set_generation(5);
  c.set_individual(9);
  c.set_seed(123);
  c.set_fitness(0.75);
  *c.mutable_genome() = sample_task().genome();
  v1::ChampionRecord back;
  ASSERT_TRUE(back.ParseFromString(c.SerializeAsString()));
  EXPECT_TRUE(MessageDifferencer::Equals(c, back));

  const auto config = parse_experiment("seed: 9\n", "t");
  v1::ExperimentConfig config_back;
  ASSERT_TRUE(config_back.ParseFromString(config.SerializeAsString()));
  EXPECT_TRUE(MessageDifferencer::Equals(config, config_back));
}

TEST(Protocol, WrongHeaderIsRefusedBeforeParsing) {
  v1::Envelope env;
  env.mutable_heartbeat();
  v1::Envelope out;
  EXPECT_EQ(decode_envelope("SINEW02", encode_envelope(env), 1024, out), DecodeStatus::kBadHeader);
  EXPECT_EQ(decode_envelope("", encode_envelope(env), 1024, out), DecodeStatus::kBadHeader);
}

TEST(Protocol, OversizedBodyIsRefused) {
  v1::Envelope env;
  *env.mutable_task() = sample_task();
  const std::string bytes = encode_envelope(env);
  v1::Envelope out;
  EXPECT_EQ(decode_envelope(kProtocolHeader, bytes, bytes.size() - 1, out),
            DecodeStatus::kTooLarge);
  EXPECT_EQ(decode_envelope(kProtocolHeader, bytes, bytes.size(), out), DecodeStatus::kOk);
}

TEST(Protocol, TruncatedOrGarbageBodiesAreMalformed) {
  v1::Envelope env;
  *env.mutable_task() = sample_task();
  const std::string bytes = encode_envelope(env);
  v1::Envelope out;
  EXPECT_EQ(decode_envelope(kProtocolHeader, bytes.substr(0, bytes.size() / 2), 1 << 20, out),
            DecodeStatus::kMalformed);
  EXPECT_EQ(decode_envelope(kProtocolHeader, std::string("\xff\xff\xff\xff\xff", 5), 1 << 20, out),
            DecodeStatus::kMalformed);
  // Well-formed but empty: no message at all.
  EXPECT_EQ(decode_envelope(kProtocolHeader, "", 1 << 20, out), DecodeStatus::kMalformed);
}

TEST(Protocol, ScenarioHashIsStableAndSensitive) {
  const auto a = compile_scenario(parse_experiment("", "t").scenario());
  auto b = a;
  EXPECT_EQ(scenario_hash(a), scenario_hash(b));
  b.set_duration(a.duration() + 1e-9);
  EXPECT_NE(scenario_hash(a), scenario_hash(b));
}

}  // namespace
}  // namespace sinew

namespace sinew {
namespace {

TEST(Protocol, EndpointsAreCheckedBeforeZeroMqSeesThem) {
  for (const char* good :
       {"tcp://10.0.0.5:5555", "tcp://localhost:1", "tcp://[::1]:65535", "ipc:///tmp/sinew.sock"}) {
    EXPECT_EQ(endpoint_problem(good, false), "") << good;
    EXPECT_EQ(endpoint_problem(good, true), "") << good;
  }
  for (const char* bind_only : {"tcp://*:5555", "tcp://127.0.0.1:*", "tcp://0.0.0.0:0"}) {
    EXPECT_EQ(endpoint_problem(bind_only, true), "") << bind_only;
    EXPECT_NE(endpoint_problem(bind_only, false), "") << bind_only;
  }
  EXPECT_EQ(endpoint_problem("nonsense", false),
            "not a ZeroMQ endpoint; expected tcp://HOST:PORT (e.g. tcp://10.0.0.5:5555) or "
            "ipc://PATH");
  EXPECT_THAT(endpoint_problem("tcp://10.0.0.5", false), testing::StartsWith("no port;"));
  EXPECT_THAT(endpoint_problem("tcp://:5555", true), testing::StartsWith("no host;"));
  EXPECT_THAT(endpoint_problem("tcp://h:99999", false),
              testing::StartsWith("port '99999' is not a number from 1 to 65535;"));
  EXPECT_THAT(endpoint_problem("tcp://h:55a", true),
              testing::StartsWith("port '55a' is not a number from 0 to 65535;"));
  EXPECT_THAT(endpoint_problem("ipc://", false), testing::StartsWith("no path after ipc://;"));
}

}  // namespace
}  // namespace sinew
