#include "dispatch/ZapHandler.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <vector>
#include <zmq_addon.hpp>

namespace sinew::master {

ZapHandler::ZapHandler(zmq::context_t& ctx, std::set<std::string> allowed)
    : socket_(ctx, zmq::socket_type::rep), allowed_(std::move(allowed)) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");
  thread_ = std::thread([this] { serve(); });
}

ZapHandler::~ZapHandler() {
  stop_ = true;
  thread_.join();
}

void ZapHandler::serve() {
  while (!stop_) {
    std::vector<zmq::pollitem_t> items = {{socket_.handle(), 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items, std::chrono::milliseconds(50));
      std::vector<zmq::message_t> req;
      if (!zmq::recv_multipart(socket_, std::back_inserter(req), zmq::recv_flags::dontwait)) {
        continue;
      }
      const std::string version = req.size() > 0 ? req[0].to_string() : "";
      const std::string id = req.size() > 1 ? req[1].to_string() : "";
      bool ok = false;
      std::string key;
      if (req.size() >= 7 && version == "1.0" && req[5].to_string() == "CURVE" &&
          req[6].size() == 32) {
        char z85[41] = {};
        zmq_z85_encode(z85, static_cast<const std::uint8_t*>(req[6].data()), 32);
        key = z85;
        const bool dropped = is_refused(key);
        ok = allowed_.contains(key) && !dropped;
        if (!ok) {
          ++refused_;
          if (dropped)
            spdlog::warn("refused a worker with CURVE key {}: dropped earlier in this run", key);
          else
            spdlog::warn("refused a worker with an unknown CURVE key {}", key);
        }
      }
      // The user id (the key) comes with every message of the connection.
      const std::string user_id = ok ? key : std::string();
      std::array<zmq::const_buffer, 6> reply = {
          zmq::buffer(std::string_view("1.0")),
          zmq::buffer(id),
          zmq::buffer(std::string_view(ok ? "200" : "400")),
          zmq::buffer(std::string_view(ok ? "OK" : "key not allowed")),
          zmq::buffer(user_id),
          zmq::buffer(std::string_view(""))};
      (void)zmq::send_multipart(socket_, reply);
    } catch (const zmq::error_t& e) {
      if (e.num() == ETERM)
        return;
    }
  }
}

bool ZapHandler::is_refused(const std::string& z85) {
  const std::lock_guard lock(mutex_);
  return refused_keys_.contains(z85);
}

}  // namespace sinew::master
