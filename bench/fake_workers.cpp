#include "fake_workers.hpp"

#include <unistd.h>

#include <algorithm>
#include <string_view>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "sinew/common/Error.hpp"
#include "sinew/common/Protocol.hpp"
#include "sinew/common/Results.hpp"

namespace sinew::bench {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxMessageBytes = 64u << 20;  // scenarios are far smaller

// One thread's share of the sockets.
class FakeWorkers {
 public:
  FakeWorkers(zmq::context_t& ctx, const FakeWorkerOptions& options, int first, int count)
      : options_(options) {
    last_sent_.assign(static_cast<std::size_t>(count), Clock::now());
    open_.assign(static_cast<std::size_t>(count), 1);
    for (int i = 0; i < count; ++i) {
      sockets_.emplace_back(ctx, zmq::socket_type::dealer);
      sockets_.back().set(zmq::sockopt::linger, 0);
      sockets_.back().connect(options.endpoint);
    }
    for (auto& s : sockets_)
      items_.push_back({s.handle(), 0, ZMQ_POLLIN, 0});
    for (int i = 0; i < count; ++i)
      say_hello(static_cast<std::size_t>(i), first + i);
    reply_.mutable_result()->CopyFrom(null_result(v1::TaskId{}));
  }

  FakeWorkerCounts run() {
    const auto deadline = Clock::now() + options_.give_up;
    std::size_t open = sockets_.size();
    while (open > 0) {
      if (Clock::now() > deadline) {
        counts_.timed_out = true;
        break;
      }
      zmq::poll(items_, std::chrono::milliseconds(50));
      for (std::size_t i = 0; i < sockets_.size(); ++i) {
        if ((items_[i].revents & ZMQ_POLLIN) != 0 && !drain(i))
          --open;
      }
      heartbeat_idle();
    }
    return counts_;
  }

 private:
  void say_hello(std::size_t i, int number) {
    v1::Envelope env;
    auto* h = env.mutable_hello();
    h->set_protocol_version(kProtocolVersion);
    h->set_worker_id("fake-" + std::to_string(number));
    h->set_host(host_name());
    h->set_pid(static_cast<std::uint32_t>(::getpid()));
    h->set_slots(options_.slots);
    h->add_capabilities("ga-real");
    h->add_capabilities("dmm");
    send(i, env);
  }

  void send(std::size_t i, const v1::Envelope& env) {
    env.SerializeToString(&body_);
    sockets_[i].send(zmq::buffer(kProtocolHeader),
                     zmq::send_flags::sndmore | zmq::send_flags::dontwait);
    sockets_[i].send(zmq::buffer(body_), zmq::send_flags::dontwait);
    last_sent_[i] = Clock::now();
  }

  // Reads every message waiting on socket i; false once its session is over.
  bool drain(std::size_t i) {
    while (open_[i] != 0) {
      if (!sockets_[i].recv(header_, zmq::recv_flags::dontwait))
        return true;
      if (!header_.more() || !sockets_[i].recv(body_msg_, zmq::recv_flags::dontwait) ||
          body_msg_.more()) {
        ++counts_.malformed;
        continue;
      }
      handle(i);
    }
    return false;
  }

  void handle(std::size_t i) {
    if (decode_envelope(header_.to_string_view(), body_msg_.to_string_view(), kMaxMessageBytes,
                        in_) != DecodeStatus::kOk) {
      ++counts_.malformed;
      return;
    }
    switch (in_.body_case()) {
      case v1::Envelope::kTask: {
        v1::Result* r = reply_.mutable_result();
        *r->mutable_id() = in_.task().id();
        r->set_fitness(null_fitness(in_.task().id()));
        send(i, reply_);
        ++counts_.tasks;
        return;
      }
      case v1::Envelope::kWelcome:
        ++counts_.welcomes;
        return;
      case v1::Envelope::kGoodbye:
        ++counts_.goodbyes;
        open_[i] = 0;
        return;
      case v1::Envelope::kReject:
        ++counts_.rejects;
        open_[i] = 0;
        return;
      default:
        return;  // heartbeats
    }
  }

  void heartbeat_idle() {
    const auto now = Clock::now();
    if (now - last_check_ < std::chrono::milliseconds(50))
      return;
    last_check_ = now;
    v1::Envelope beat;
    beat.mutable_heartbeat();
    for (std::size_t i = 0; i < sockets_.size(); ++i) {
      if (open_[i] != 0 && now - last_sent_[i] >= options_.heartbeat_interval)
        send(i, beat);
    }
  }

  const FakeWorkerOptions& options_;
  std::vector<zmq::socket_t> sockets_;
  std::vector<zmq::pollitem_t> items_;
  std::vector<Clock::time_point> last_sent_;
  std::vector<char> open_;
  Clock::time_point last_check_{};
  zmq::message_t header_;
  zmq::message_t body_msg_;
  v1::Envelope in_;
  v1::Envelope reply_;
  std::string body_;
  FakeWorkerCounts counts_;
};

void add(FakeWorkerCounts& total, const FakeWorkerCounts& c) {
  total.tasks += c.tasks;
  total.welcomes += c.welcomes;
  total.goodbyes += c.goodbyes;
  total.rejects += c.rejects;
  total.malformed += c.malformed;
  total.timed_out = total.timed_out || c.timed_out;
}

}  // namespace

double null_fitness(const v1::TaskId& id) {
  return static_cast<double>(id.generation()) * 1e6 + static_cast<double>(id.individual()) +
         static_cast<double>(id.trial()) * 1e-3;
}

v1::Result null_result(const v1::TaskId& id) {
  v1::Result r;
  *r.mutable_id() = id;
  r.set_outcome(v1::OUTCOME_OK);
  r.set_fitness(null_fitness(id));
  // Typical values of a chapter 6 quadruped's evaluation: a double costs
  // its 8 bytes whatever the value.
  add_metric(r, "distance", 1.2345);
  add_metric(r, "mean_torso_height", 0.1543);
  add_metric(r, "final_torso_x", 1.1021);
  add_metric(r, "final_torso_y", -0.5562);
  add_metric(r, "final_torso_z", 0.1498);
  add_metric(r, "simulated_time", 5.0);
  r.set_wall_seconds(0.0187);
  return r;
}

FakeWorkerCounts run_fake_workers(const FakeWorkerOptions& options) {
  zmq::context_t ctx(1);
  ctx.set(zmq::ctxopt::max_sockets, options.connections + 16);
  const int threads = std::clamp(options.threads, 1, std::max(1, options.connections));
  std::vector<FakeWorkerCounts> counts(static_cast<std::size_t>(threads));
  std::vector<std::thread> pool;
  std::vector<std::string> errors(static_cast<std::size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    const int first = options.connections * t / threads;
    const int count = options.connections * (t + 1) / threads - first;
    pool.emplace_back([&, t, first, count] {
      try {
        FakeWorkers workers(ctx, options, first, count);
        counts[static_cast<std::size_t>(t)] = workers.run();
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(t)] = e.what();
      }
    });
  }
  for (auto& th : pool)
    th.join();
  for (const auto& e : errors) {
    if (!e.empty())
      throw Error("fake workers: " + e);
  }
  FakeWorkerCounts total;
  for (const auto& c : counts)
    add(total, c);
  return total;
}

}  // namespace sinew::bench
