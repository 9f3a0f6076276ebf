#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sinew::worker {

struct WorkerOptions {
  std::string endpoint;  // the master's, e.g. tcp://127.0.0.1:5555
  std::string id;        // shown in the master's log; defaults to host:pid
  // Used until the master's welcome says otherwise.
  std::chrono::milliseconds heartbeat_interval{1000};
  int liveness = 5;
  std::chrono::milliseconds backoff_initial{250};
  std::chrono::milliseconds backoff_max{8000};
  std::size_t max_message_bytes = 64u << 20;
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler
  // CURVE: the master's public key and this worker's pair, Z85. All empty
  // means plaintext.
  std::string curve_server_key;
  std::string curve_public_key;
  std::string curve_secret_key;
  // Test hooks: speak another protocol header or version than ours.
  std::string protocol_header;
  std::uint32_t protocol_version = 0;
  // TEST ONLY (tests/integration/CalibrationTest.cpp): flip the lowest
  // mantissa bit of every fitness this worker computes, as a worker built
  // otherwise might; and claim fingerprint fields ("compiler=gcc 1.0")
  // other than this build's.
  bool test_flip_fitness_bit = false;
  std::vector<std::string> test_fingerprint;
};

// The exit status of a worker process whose evaluation ran past the master's
// liveness window (a simulation that hangs): its supervisor starts another.
inline constexpr int kExitEvaluationHung = 3;

// Scenarios a worker keeps for one master session (docs/protocol.md). The
// master sends each scenario once per session, so the worker keeps them all:
// a study's concurrent runs each have their own. Past this many, a task of a
// new scenario is answered `internal error` and the refusal logged.
inline constexpr std::size_t kMaxWorkerScenarios = 1024;

// Failed security handshakes in a row after which a worker gives up.
inline constexpr int kMaxRefusedHandshakes = 3;

// The worker's life (docs/protocol.md): connect, hello, then evaluate tasks
// and return results (evaluated one at a time, short ones sent in bursts;
// docs/protocol.md), sending heartbeats while idle. A master
// silent past its liveness, or gone, means a fresh socket and hello again
// after an exponential backoff. Returns 0 when stopped, 1 when the master
// rejects the worker for good, or when kMaxRefusedHandshakes handshakes in a
// row fail (a CURVE key not allowed, plaintext against CURVE, the wrong
// master key: retrying cannot fix them); the reason is logged.
int run_worker(const WorkerOptions& options);

}  // namespace sinew::worker
