#pragma once

// Lightweight fake workers for the dispatch benchmark (docs/scaling.md):
// many DEALER sockets that speak the real protocol (docs/protocol.md) and
// answer every task at once with a valid result, so that all the time a
// benchmark measures is the master's.

#include <chrono>
#include <cstdint>
#include <string>

#include "sinew/v1/wire.pb.h"

namespace sinew::bench {

// The fitness a fake worker gives a task: a function of its id, so that a
// result matched to the wrong task, or to another generation's, is caught.
double null_fitness(const v1::TaskId& id);

// The result a fake worker sends for task `id`: the id echoed, OUTCOME_OK,
// null_fitness(id), and the six metrics a legged robot's evaluation reports
// (worker/src/sim/Simulation.cpp), so that it has the size of a real one.
v1::Result null_result(const v1::TaskId& id);

struct FakeWorkerOptions {
  std::string endpoint;  // the master's ROUTER
  int connections = 10;  // DEALER sockets, one session each
  int threads = 1;       // each multiplexes its share of the sockets with zmq_poll
  std::uint32_t slots = 1;
  std::chrono::milliseconds heartbeat_interval{1000};  // sent on a socket idle this long
  std::chrono::seconds give_up{600};                   // ends even without goodbyes
};

struct FakeWorkerCounts {
  std::uint64_t tasks = 0;      // answered
  std::uint64_t welcomes = 0;   // sessions the master opened
  std::uint64_t goodbyes = 0;   // sessions the master closed
  std::uint64_t rejects = 0;    // the master refused a session: a defect here
  std::uint64_t malformed = 0;  // messages that did not decode: a defect here
  bool timed_out = false;       // give_up passed before every goodbye
};

// Connects every socket, says hello on each, answers tasks and sends
// heartbeats until the master has said goodbye (or rejected) on every one,
// or give_up passes. Throws sinew::Error if a socket cannot be made.
FakeWorkerCounts run_fake_workers(const FakeWorkerOptions& options);

}  // namespace sinew::bench
