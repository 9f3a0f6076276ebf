#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sinew::worker {

// CPU time an evaluation may use until the master's welcome says otherwise
// (dispatch.evaluation_cpu_limit_ms's default).
inline constexpr std::chrono::milliseconds kDefaultEvaluationCpuLimit{600000};

struct WorkerOptions {
  std::string endpoint;  // the master's, e.g. tcp://127.0.0.1:5555
  std::string id;        // shown in the master's log; defaults to host:pid
  // Used until the master's welcome says otherwise.
  std::chrono::milliseconds heartbeat_interval{1000};
  int liveness = 5;
  std::chrono::milliseconds evaluation_cpu_limit = kDefaultEvaluationCpuLimit;
  std::chrono::milliseconds backoff_initial{250};
  std::chrono::milliseconds backoff_max{8000};
  std::size_t max_message_bytes = 64u << 20;
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler
  // CURVE: the master's public key and this worker's pair, Z85. All empty
  // means plaintext.
  std::string curve_server_key;
  std::string curve_public_key;
  std::string curve_secret_key;
  // The evaluation process this one replaces (`sinew-worker --processes`),
  // told to the master in the hello: it ended while holding tasks.
  struct Predecessor {
    std::uint32_t pid = 0;
    std::string ended;  // "killed by signal 6", "exited with status 3"
  };
  std::optional<Predecessor> predecessor;
  // Test hooks: speak another protocol header or version than ours.
  std::string protocol_header;
  std::uint32_t protocol_version = 0;
  // TEST ONLY (tests/integration/CalibrationTest.cpp): flip the lowest
  // mantissa bit of every fitness this worker computes, as a worker built
  // otherwise might; and claim fingerprint fields ("compiler=gcc 1.0")
  // other than this build's.
  bool test_flip_fitness_bit = false;
  // TEST ONLY (tests/integration/VerifyTest.cpp): a plausible liar, which
  // after its first test_lie_after evaluations multiplies the fitness of
  // every test_lie_every-th by 1.3 (0: never).
  int test_lie_every = 0;
  int test_lie_after = 0;
  std::vector<std::string> test_fingerprint;
};

// The exit status of a worker process whose evaluation used more CPU time
// than its limit (a simulation that hangs): its supervisor starts another.
inline constexpr int kExitEvaluationHung = 3;

// Scenarios a worker keeps for one master session (docs/protocol.md). The
// master sends each scenario once per session, so the worker keeps them all:
// a study's concurrent runs each have their own. Past this many, a task of a
// new scenario is answered `internal error` and the refusal logged.
inline constexpr std::size_t kMaxWorkerScenarios = 1024;

// Failed security handshakes in a row after which a worker gives up.
inline constexpr int kMaxRefusedHandshakes = 3;

// The worker's life (docs/protocol.md): connect, hello, then evaluate tasks
// and return results (evaluated one at a time on a thread of their own,
// short ones sent in bursts), sending heartbeats every interval, busy or
// idle, that name the task being evaluated. A master silent past its
// liveness while the worker holds none of its tasks, or gone, means a fresh
// socket and hello again after an exponential backoff. An evaluation over
// its CPU limit ends the process (kExitEvaluationHung) after a goodbye that
// names its task. Returns 0 when stopped, 1 when the master
// rejects the worker for good, or when kMaxRefusedHandshakes handshakes in a
// row fail (a CURVE key not allowed, plaintext against CURVE, the wrong
// master key: retrying cannot fix them); the reason is logged.
int run_worker(const WorkerOptions& options);

}  // namespace sinew::worker
