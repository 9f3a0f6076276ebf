// A hostile network: random bytes, truncated and mutated valid messages,
// wrong versions, forged results, floods and oversized frames sent to a
// master's socket while a real run is going. The master keeps serving and the
// run's outputs are unchanged.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <fstream>
#include <random>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "sinew/common/Protocol.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

std::vector<std::string> run_args(const fs::path& out, int workers) {
  return {sinew(),
          "run",
          quickstart(),
          "--generations",
          "6",
          "--set",
          "ga.population=24",
          "--workers",
          std::to_string(workers),
          "--out",
          out.string(),
          "--quiet"};
}

struct FuzzStats {
  long messages = 0;
  long bytes = 0;
};

std::string valid_envelope(std::mt19937_64& rng) {
  v1::Envelope env;
  switch (rng() % 4) {
    case 0: {
      auto* h = env.mutable_hello();
      h->set_protocol_version(rng() % 2 ? kProtocolVersion : static_cast<std::uint32_t>(rng()));
      h->set_slots(static_cast<std::uint32_t>(rng() % 3));
      h->set_worker_id(std::string(rng() % 300, 'w'));
      break;
    }
    case 1: {
      auto* r = env.mutable_result();
      r->mutable_id()->set_generation(static_cast<std::uint32_t>(rng() % 8));
      r->mutable_id()->set_individual(static_cast<std::uint32_t>(rng() % 30));
      r->set_outcome(static_cast<v1::Outcome>(rng() % 6));
      r->set_fitness(rng() % 2 ? 1e9 : std::numeric_limits<double>::quiet_NaN());
      break;
    }
    case 2:
      env.mutable_heartbeat();
      break;
    default:
      env.mutable_goodbye()->set_reason("fuzz");
      break;
  }
  return env.SerializeAsString();
}

void fuzz(const std::string& endpoint, const std::atomic<bool>& stop, FuzzStats& stats) {
  zmq::context_t ctx(1);
  std::mt19937_64 rng(2026);
  std::vector<zmq::socket_t> sockets;
  auto fresh = [&] {
    zmq::socket_t s(ctx, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::sndhwm, 100000);
    s.connect(endpoint);
    return s;
  };
  for (int i = 0; i < 4; ++i)
    sockets.push_back(fresh());
  const auto end = std::chrono::steady_clock::now() + 20s;  // bounded whatever happens
  while (!stop && std::chrono::steady_clock::now() < end) {
    auto& s = sockets[rng() % sockets.size()];
    std::vector<std::string> frames;
    switch (rng() % 7) {
      case 0: {  // random bytes, 1 to 3 frames
        const int n = 1 + static_cast<int>(rng() % 3);
        for (int i = 0; i < n; ++i) {
          std::string f(rng() % 2048, '\0');
          for (auto& c : f)
            c = static_cast<char>(rng());
          frames.push_back(f);
        }
        break;
      }
      case 1: {  // a valid message, truncated
        std::string body = valid_envelope(rng);
        body.resize(body.empty() ? 0 : rng() % body.size());
        frames = {std::string(kProtocolHeader), body};
        break;
      }
      case 2: {  // a valid message with bits flipped
        std::string body = valid_envelope(rng);
        for (int i = 0; i < 3 && !body.empty(); ++i)
          body[rng() % body.size()] ^= static_cast<char>(1 << (rng() % 8));
        frames = {std::string(kProtocolHeader), body};
        break;
      }
      case 3:  // wrong version header
        frames = {"SINEW0" + std::to_string(2 + rng() % 7), valid_envelope(rng)};
        break;
      case 4:  // well-formed messages: hellos, forged results, goodbyes
        frames = {std::string(kProtocolHeader), valid_envelope(rng)};
        break;
      case 5: {  // a flood of heartbeats from a stranger
        v1::Envelope env;
        env.mutable_heartbeat();
        const std::string body = env.SerializeAsString();
        for (int i = 0; i < 2000; ++i) {
          std::array<zmq::const_buffer, 2> two = {
              zmq::buffer(kProtocolHeader.data(), kProtocolHeader.size()), zmq::buffer(body)};
          (void)zmq::send_multipart(s, two, zmq::send_flags::dontwait);
          ++stats.messages;
        }
        continue;
      }
      default: {  // now and then, oversized: over the 8 MiB limit; libzmq drops the peer
        if (rng() % 8 != 0) {
          frames = {std::string(kProtocolHeader), valid_envelope(rng)};
          break;
        }
        frames = {std::string(kProtocolHeader), std::string(9u << 20, 'x')};
        s = fresh();  // this socket will be disconnected
        break;
      }
    }
    std::vector<zmq::const_buffer> bufs;
    for (const auto& f : frames) {
      bufs.push_back(zmq::buffer(f));
      stats.bytes += static_cast<long>(f.size());
    }
    (void)zmq::send_multipart(s, bufs, zmq::send_flags::dontwait);
    ++stats.messages;
    if (rng() % 50 == 0)
      s = fresh();  // strangers come and go
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 500));
  }
}

TEST(Fuzz, MasterKeepsServingAndOutputsAreUnchanged) {
  const fs::path dir = scratch_dir("fuzz");
  const auto reference = run_program(run_args(dir / "reference", 2));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  const std::string endpoint = loopback_endpoint(13);
  auto args = run_args(dir / "fuzzed", 2);
  args.insert(args.end(), {"--bind", endpoint});
  Background master(args, dir / "master.log");
  std::atomic<bool> stop{false};
  FuzzStats stats;
  std::thread fuzzer([&] { fuzz(endpoint, stop, stats); });
  const int code = master.wait(120s);
  stop = true;
  fuzzer.join();
  ASSERT_EQ(code, 0) << read_file(dir / "master.log");
  expect_same_outputs(dir / "reference", dir / "fuzzed");
  const std::string log = read_file(dir / "fuzzed" / "log.txt");
  EXPECT_THAT(log, HasSubstr("malformed"));
  EXPECT_GT(stats.messages, 1000);
  const auto summary = log.find("dispatch: ");
  if (summary != std::string::npos) {
    std::cout << "[ fuzz ] master: " << log.substr(summary, log.find('\n', summary) - summary)
              << "\n";
  }
  std::cout << "[ fuzz ] " << stats.messages << " hostile messages (" << stats.bytes / 1024
            << " KiB) sent during the run; outputs identical\n";
}

long resident_kib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0)
      return std::stol(line.substr(6));
  }
  return -1;
}

TEST(Fuzz, MemoryStaysBoundedAsWorkersComeAndGo) {
  const fs::path dir = scratch_dir("churn");
  const std::string endpoint = loopback_endpoint(29);
  auto args = run_args(dir / "run", 0);
  args[4] = "100000";  // generations: the run outlives the test
  args.insert(args.end(), {"--bind", endpoint});
  Background master(args, dir / "master.log");
  zmq::context_t ctx(1);
  v1::Envelope hello;
  hello.mutable_hello()->set_protocol_version(kProtocolVersion);
  hello.mutable_hello()->set_slots(1);
  hello.mutable_hello()->set_worker_id("churn");
  const std::string body = hello.SerializeAsString();
  long after_warmup = 0;
  int welcomed = 0;
  for (int cycle = 1; cycle <= 1000; ++cycle) {
    zmq::socket_t s(ctx, zmq::socket_type::dealer);
    s.set(zmq::sockopt::linger, 0);
    s.set(zmq::sockopt::rcvtimeo, 2000);
    s.connect(endpoint);
    std::array<zmq::const_buffer, 2> two = {
        zmq::buffer(kProtocolHeader.data(), kProtocolHeader.size()), zmq::buffer(body)};
    (void)zmq::send_multipart(s, two);
    std::vector<zmq::message_t> reply;
    if (zmq::recv_multipart(s, std::back_inserter(reply)))
      ++welcomed;
    if (cycle == 100)
      after_warmup = resident_kib(master.pid());
  }
  std::this_thread::sleep_for(1500ms);  // expired sessions are swept each heartbeat
  const long after = resident_kib(master.pid());
  EXPECT_GE(welcomed, 990);
  ASSERT_GT(after_warmup, 0);
  EXPECT_LT(after - after_warmup, 4096)
      << "resident memory grew from " << after_warmup << " KiB to " << after << " KiB";
  std::cout << "[ churn ] 1000 connect/hello/disconnect cycles: master RSS " << after_warmup
            << " KiB after 100, " << after << " KiB after 1000\n";
  master.signal(SIGTERM);
  EXPECT_EQ(master.wait(10s), 130);
}

}  // namespace
}  // namespace sinew::test
