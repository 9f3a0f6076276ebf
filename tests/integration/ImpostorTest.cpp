// Impostors: scripted peers that speak the real protocol, join a real run
// beside its honest local workers, and try to change it in plaintext: by
// answering with results no honest worker sends, by answering for a session
// that ended, and by holding tasks they never answer; and, with CURVE, by
// coming back with a key that was dropped. The run's outputs are those of an
// undisturbed run.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <thread>
#include <zmq.hpp>
#include <zmq_addon.hpp>

#include "sinew/common/Curve.hpp"
#include "sinew/common/Protocol.hpp"
#include "support/Forged.hpp"
#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::vector<std::string> run_args(const fs::path& out, int generations,
                                  std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {sinew(),
                                "run",
                                quickstart(),
                                "--generations",
                                std::to_string(generations),
                                "--set",
                                "ga.population=24",
                                "--set",
                                "dispatch.heartbeat_interval_ms=100",
                                "--workers",
                                "2",
                                "--out",
                                out.string(),
                                "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The keys of a scripted peer that speaks CURVE.
struct PeerKeys {
  std::string master_public;
  CurveKeyPair own;
};

// One scripted peer's connection: a DEALER that says hello and heartbeats.
class Connection {
 public:
  Connection(zmq::context_t& ctx, const std::string& endpoint, const std::string& id,
             const std::atomic<bool>& stop, const PeerKeys* keys = nullptr)
      : socket_(ctx, zmq::socket_type::dealer), id_(id), stop_(stop) {
    socket_.set(zmq::sockopt::linger, 0);
    if (keys) {
      socket_.set(zmq::sockopt::curve_serverkey, keys->master_public);
      socket_.set(zmq::sockopt::curve_publickey, keys->own.public_key);
      socket_.set(zmq::sockopt::curve_secretkey, keys->own.secret_key);
    }
    socket_.connect(endpoint);
    hello();
  }
  void hello() {
    v1::Envelope env;
    env.mutable_hello()->set_protocol_version(kProtocolVersion);
    env.mutable_hello()->set_worker_id(id_);
    env.mutable_hello()->set_slots(1);
    send(env);
  }
  void send(const v1::Envelope& env) {
    const std::string body = encode_envelope(env);
    std::array<zmq::const_buffer, 2> frames = {
        zmq::buffer(kProtocolHeader.data(), kProtocolHeader.size()), zmq::buffer(body)};
    (void)zmq::send_multipart(socket_, frames, zmq::send_flags::dontwait);
  }
  bool stopped() const { return stop_; }
  // The next message from the master (heartbeating meanwhile), or nullopt.
  std::optional<v1::Envelope> next(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (Clock::now() < end && !stop_) {  // nothing more once the run is over
      std::vector<zmq::message_t> frames;
      if (zmq::recv_multipart(socket_, std::back_inserter(frames), zmq::recv_flags::dontwait)) {
        v1::Envelope env;
        if (frames.size() == 2 &&
            decode_envelope(frames[0].to_string_view(), frames[1].to_string_view(), 1 << 23, env) ==
                DecodeStatus::kOk) {
          return env;
        }
        continue;
      }
      if (Clock::now() - last_beat_ > 50ms) {
        v1::Envelope beat;
        beat.mutable_heartbeat();
        send(beat);
        last_beat_ = Clock::now();
      }
      std::this_thread::sleep_for(1ms);
    }
    return std::nullopt;
  }

 private:
  zmq::socket_t socket_;
  std::string id_;
  const std::atomic<bool>& stop_;
  Clock::time_point last_beat_ = Clock::now();
};

// Runs `script` with fresh connections until the master's run ends (or a
// bound is reached); it gets each connection and returns false to stop.
void impostor(const std::string& endpoint, const std::atomic<bool>& stop,
              const std::function<bool(Connection&)>& script, const PeerKeys* keys) {
  zmq::context_t ctx(1);
  const auto end = Clock::now() + 120s;
  while (!stop && Clock::now() < end) {
    Connection c(ctx, endpoint, "impostor", stop, keys);
    if (!script(c))
      return;
  }
}

// A run with an impostor beside two local workers gives the outputs of one
// without it.
void expect_unchanged(const fs::path& dir, int generations,
                      const std::function<bool(Connection&)>& script,
                      std::vector<std::string> extra = {}, const PeerKeys* keys = nullptr) {
  const auto reference = run_program(run_args(dir / "reference", generations, extra));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  const std::string endpoint = loopback_endpoint(53);
  auto args = run_args(dir / "attacked", generations, extra);
  args.insert(args.end(), {"--bind", endpoint});
  Background master(args, dir / "master.log");
  std::atomic<bool> stop{false};
  std::thread peer([&] { impostor(endpoint, stop, script, keys); });
  const int code = master.wait(180s);
  stop = true;
  peer.join();
  ASSERT_EQ(code, 0) << read_file(dir / "master.log");
  expect_same_outputs(dir / "reference", dir / "attacked");
  EXPECT_FALSE(fs::exists(dir / "attacked" / "failures.csv") &&
               csv_rows(dir / "attacked" / "failures.csv") > 0)
      << read_file(dir / "attacked" / "failures.csv");
}

TEST(Impostor, InvalidResultsChangeNothingAndTheLiarIsDropped) {
  std::atomic<int> lies{0};
  std::atomic<int> refused{0};
  // Answers every task it is sent with a NaN, +inf or -inf fitness, a NaN
  // metric or an internal error; when refused, tries the same socket again,
  // then a new one.
  expect_unchanged(scratch_dir("impostor-invalid"), 4,
                   [&](Connection& c) {
                     bool rejected = false;
                     for (int i = 0; i < 2000; ++i) {
                       auto env = c.next(100ms);
                       if (!env)
                         continue;
                       if (env->has_task()) {
                         v1::Envelope answer;
                         *answer.mutable_result() = forged(env->task(), lies++ % 5);
                         c.send(answer);
                       } else if (env->has_reject()) {
                         ++refused;
                         if (rejected)
                           return true;  // refused on this socket: a new one
                         rejected = true;
                         c.hello();
                       } else if (env->has_goodbye()) {
                         return false;
                       }
                     }
                     return true;
                   },
                   {"--set", "dispatch.max_attempts=1"});
  EXPECT_GE(lies.load(), 3);
  EXPECT_GE(refused.load(), 2);
}

TEST(Impostor, ADroppedCurveKeyIsRefusedOnEveryNewSocket) {
  const fs::path dir = scratch_dir("impostor-curve");
  for (const char* name : {"master", "liar"}) {
    const auto r = run_program({sinew(), "keygen", (dir / name).string()});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  std::ofstream(dir / "allowed.txt") << read_file(dir / "liar.pub");
  const PeerKeys keys{read_curve_secret(dir / "master.key").public_key,
                      read_curve_secret(dir / "liar.key")};
  std::atomic<int> sockets{0};
  std::atomic<int> welcomed{0};
  std::atomic<int> dropped{0};
  // An allowed key on a host gone bad: it answers with NaNs until dropped,
  // then comes back on new sockets with the same key.
  expect_unchanged(
      dir, 4,
      [&](Connection& c) {
        ++sockets;
        const bool after_drop = dropped > 0;  // then it waits 2 s for a welcome
        const auto until = Clock::now() + (after_drop ? 2s : 60s);
        while (Clock::now() < until && !c.stopped()) {
          auto env = c.next(100ms);
          if (!env)
            continue;
          if (env->has_goodbye())
            return false;
          if (env->has_welcome() && ++welcomed > 1)
            return false;
          if (env->has_reject()) {
            ++dropped;
            return true;
          }
          if (env->has_task()) {
            v1::Envelope answer;
            *answer.mutable_result() = forged(env->task(), 0);
            c.send(answer);
          }
        }
        return after_drop && sockets < 4;  // three new sockets after the drop
      },
      {"--curve-key", (dir / "master.key").string(), "--allow-workers",
       (dir / "allowed.txt").string()},
      &keys);
  EXPECT_EQ(dropped.load(), 1);
  EXPECT_EQ(welcomed.load(), 1) << "the dropped key was welcomed again";
  EXPECT_GE(sockets.load(), 2);  // it came back at least once
  const std::string log = read_file(dir / "attacked" / "log.txt");
  EXPECT_THAT(log, HasSubstr("refused for the rest of the run"));
  EXPECT_THAT(log, HasSubstr("dropped earlier in this run"));
}

TEST(Impostor, ForgedResultsFromAnEndedSessionAreDropped) {
  std::atomic<int> forgeries{0};
  // Takes a task and, without answering it, says hello again on the same
  // socket: the old session ends and the task goes to an honest worker
  // (it waits for a proven one, so never to this new session). Then it
  // answers the old session's task with a plausible 1e6, again and again.
  expect_unchanged(scratch_dir("impostor-session"), 4, [&](Connection& c) {
    for (int i = 0; i < 200; ++i) {
      auto env = c.next(100ms);
      if (!env)
        continue;
      if (env->has_goodbye())
        return false;
      if (!env->has_task())
        continue;
      const v1::Task task = env->task();
      const auto until = Clock::now() + 300ms;  // the honest workers have proven themselves
      while (Clock::now() < until) {
        c.next(10ms);
      }
      c.hello();
      v1::Envelope answer;
      *answer.mutable_result() = forged(task, 5);
      for (int k = 0; k < 20; ++k) {
        c.send(answer);
        ++forgeries;
        std::this_thread::sleep_for(2ms);
      }
    }
    return true;
  });
  EXPECT_GE(forgeries.load(), 20);
}

TEST(Impostor, VerificationOutvotesAPlausibleLiar) {
  std::atomic<int> lies{0};
  const fs::path dir = scratch_dir("impostor-plausible");
  // Finite fitness, metrics and all: only a second evaluation shows the lie.
  expect_unchanged(dir, 3,
                   [&](Connection& c) {
                     for (int i = 0; i < 2000; ++i) {
                       auto env = c.next(100ms);
                       if (!env)
                         continue;
                       if (env->has_goodbye())
                         return false;
                       if (env->has_reject())
                         return true;  // caught: come back as a new worker
                       if (env->has_task()) {
                         v1::Envelope answer;
                         *answer.mutable_result() = forged(env->task(), 5);
                         c.send(answer);
                         ++lies;
                       }
                     }
                     return true;
                   },
                   // A liar that passed calibration (with the right bits)
                   // and lies from then on: calibration would refuse this one.
                   {"--set", "dispatch.verify_fraction=1", "--set", "dispatch.calibrate=false"});
  EXPECT_GE(lies.load(), 1);
  EXPECT_THAT(read_file(dir / "attacked" / "log.txt"),
              HasSubstr("that two other workers contradict"));
}

TEST(Impostor, AWorkerThatHoldsTasksAndNeverAnswersDoesNotDelayTheRun) {
  // Without backup tasks each generation would wait for the deadline (20 s).
  const std::vector<std::string> long_deadline = {"--set", "dispatch.min_task_deadline_ms=20000"};
  const auto start = Clock::now();
  expect_unchanged(
      scratch_dir("impostor-hoarder"), 3,
      [](Connection& c) {
        while (auto env = c.next(60s)) {  // heartbeats, never answers
          if (env->has_goodbye())
            return false;
        }
        return false;
      },
      long_deadline);
  const auto took = std::chrono::duration_cast<std::chrono::seconds>(Clock::now() - start);
  EXPECT_LT(took.count(), 40) << "the run waited for the hoarded tasks' deadlines";
  std::cout << "[ impostor ] reference and hoarded runs together took " << took.count() << " s\n";
}

}  // namespace
}  // namespace sinew::test
