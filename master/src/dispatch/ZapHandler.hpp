#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <zmq.hpp>

namespace sinew::master {

// The ZeroMQ authentication (ZAP, RFC 27) handler for CURVE: a thread
// answering libzmq's requests on inproc://zeromq.zap.01. A key not in the
// allowlist gets 400, as does any request it does not understand, so the
// master fails closed. Started before the ROUTER binds.
class ZapHandler {
 public:
  ZapHandler(zmq::context_t& ctx, std::set<std::string> allowed);
  ~ZapHandler();
  std::uint64_t refused() const { return refused_; }
  // Refuses a key at every later handshake: a worker dropped for its
  // results cannot come back on a new socket with the same key.
  void refuse(const std::string& z85) {
    const std::lock_guard lock(mutex_);
    if (refused_keys_.size() < 65536)
      refused_keys_.insert(z85);
  }

 private:
  void serve();
  bool is_refused(const std::string& z85);

  zmq::socket_t socket_;
  std::set<std::string> allowed_;
  std::mutex mutex_;
  std::set<std::string> refused_keys_;  // guarded by mutex_
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> refused_{0};
  std::thread thread_;
};

}  // namespace sinew::master
