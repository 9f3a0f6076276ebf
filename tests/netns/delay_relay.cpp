// sinew-delay-relay: a TCP relay that delays what it forwards, for the network
// namespace test and bench/latency.sh. This kernel has no netem, so a slow
// wide-area link is made here: every chunk read from one side is written to
// the other after a one-way delay of `--delay-ms` plus a uniform jitter of up
// to `--jitter-ms`, and never before the chunk read ahead of it (a TCP stream
// keeps its order, so jitter may bunch chunks but not reorder them).
//
//   sinew-delay-relay --listen 10.77.0.1:6001 --to 10.77.0.1:5555 --delay-ms 20 --jitter-ms 20
//
// Each accepted connection gets its own connection to `--to`. When one side
// closes or fails, that end is passed on after the chunks read before it, and
// then both sockets are closed. It runs until killed; refused upstream
// connections are logged to standard error.

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Delay {
  std::chrono::microseconds base{0};
  std::chrono::microseconds jitter{0};
};

// host:port to a socket address (IPv4 or IPv6, numeric or a name).
addrinfo* resolve(const std::string& endpoint, bool passive) {
  const auto colon = endpoint.rfind(':');
  if (colon == std::string::npos)
    throw std::runtime_error(endpoint + ": want HOST:PORT");
  std::string host = endpoint.substr(0, colon);
  if (host.size() > 1 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = passive ? AI_PASSIVE : 0;
  addrinfo* out = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), endpoint.substr(colon + 1).c_str(), &hints, &out);
  if (rc != 0)
    throw std::runtime_error(endpoint + ": " + ::gai_strerror(rc));
  return out;
}

void no_delay(int fd) {
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

// One direction of a connection: a reader thread stamps each chunk with its
// release time and a writer thread sends it then. An empty chunk is the end.
class Pipe {
 public:
  Pipe(int from, int to, Delay delay, std::uint64_t seed)
      : from_(from), to_(to), delay_(delay), rng_(seed) {}

  void read_loop() {
    std::vector<char> buffer(64 * 1024);
    while (true) {
      const ssize_t n = ::read(from_, buffer.data(), buffer.size());
      if (n < 0 && errno == EINTR)
        continue;
      push(n > 0 ? std::string(buffer.data(), static_cast<std::size_t>(n)) : std::string());
      if (n <= 0)
        return;
    }
  }

  // Until the end is read or the far side takes no more.
  void write_loop() {
    while (true) {
      auto [release, chunk] = pop();
      std::this_thread::sleep_until(release);
      if (chunk.empty() || !write_all(chunk))
        break;
    }
    // Wake both readers: this side is done, so the connection is.
    ::shutdown(to_, SHUT_RDWR);
    ::shutdown(from_, SHUT_RDWR);
  }

 private:
  void push(std::string chunk) {
    std::lock_guard lock(mutex_);
    std::uniform_int_distribution<std::int64_t> jitter(0, delay_.jitter.count());
    auto release = Clock::now() + delay_.base + std::chrono::microseconds(jitter(rng_));
    if (release < last_release_)
      release = last_release_;  // a chunk never overtakes the one before it
    last_release_ = release;
    queue_.emplace_back(release, std::move(chunk));
    ready_.notify_one();
  }

  std::pair<Clock::time_point, std::string> pop() {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return !queue_.empty(); });
    auto front = std::move(queue_.front());
    queue_.pop_front();
    return front;
  }

  bool write_all(const std::string& chunk) const {
    std::size_t done = 0;
    while (done < chunk.size()) {
      const ssize_t n = ::send(to_, chunk.data() + done, chunk.size() - done, MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR)
        continue;
      if (n <= 0)
        return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }

  int from_;
  int to_;
  Delay delay_;
  std::mt19937_64 rng_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::pair<Clock::time_point, std::string>> queue_;
  Clock::time_point last_release_{};
};

int connect_to(const std::string& endpoint) {
  addrinfo* target = resolve(endpoint, false);
  int fd = ::socket(target->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd >= 0 && ::connect(fd, target->ai_addr, target->ai_addrlen) != 0) {
    ::close(fd);
    fd = -1;
  }
  ::freeaddrinfo(target);
  return fd;
}

// Relays one accepted connection until either side ends; owns both sockets.
void relay(int client, const std::string& to, Delay delay, std::uint64_t seed) {
  const int upstream = connect_to(to);
  if (upstream < 0) {
    std::fprintf(stderr, "delay-relay: %s refused a connection; closing the client's\n",
                 to.c_str());
    ::close(client);
    return;
  }
  no_delay(client);
  no_delay(upstream);
  Pipe out(client, upstream, delay, seed);
  Pipe back(upstream, client, delay, seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<std::thread> threads;
  threads.emplace_back([&] { out.read_loop(); });
  threads.emplace_back([&] { out.write_loop(); });
  threads.emplace_back([&] { back.read_loop(); });
  threads.emplace_back([&] { back.write_loop(); });
  for (auto& t : threads)
    t.join();
  ::close(client);
  ::close(upstream);
}

int listen_on(const std::string& endpoint) {
  addrinfo* local = resolve(endpoint, true);
  const int fd = ::socket(local->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (fd < 0 || ::bind(fd, local->ai_addr, local->ai_addrlen) != 0 || ::listen(fd, 64) != 0) {
    ::freeaddrinfo(local);
    throw std::runtime_error("cannot listen on " + endpoint + ": " + std::strerror(errno));
  }
  ::freeaddrinfo(local);
  return fd;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"sinew-delay-relay: a TCP relay that delays each direction (a slow link)"};
  std::string listen;
  std::string to;
  double delay_ms = 0;
  double jitter_ms = 0;
  std::uint64_t seed = 1;
  app.add_option("--listen", listen, "HOST:PORT to accept connections on")->required();
  app.add_option("--to", to, "HOST:PORT to relay each connection to")->required();
  app.add_option("--delay-ms", delay_ms, "one-way delay added in each direction (ms)")
      ->check(CLI::Range(0.0, 60000.0))
      ->capture_default_str();
  app.add_option("--jitter-ms", jitter_ms, "up to this much more, uniformly at random (ms)")
      ->check(CLI::Range(0.0, 60000.0))
      ->capture_default_str();
  app.add_option("--seed", seed, "seed of the jitter")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help is 0; a usage error 2, as every Sinew program
  }
  ::signal(SIGPIPE, SIG_IGN);
  const Delay delay{std::chrono::microseconds(static_cast<std::int64_t>(delay_ms * 1000)),
                    std::chrono::microseconds(static_cast<std::int64_t>(jitter_ms * 1000))};
  try {
    const int server = listen_on(listen);
    std::fprintf(stderr, "delay-relay: %s -> %s, %.1f ms + up to %.1f ms each way\n",
                 listen.c_str(), to.c_str(), delay_ms, jitter_ms);
    for (std::uint64_t n = 0;; ++n) {
      const int client = ::accept4(server, nullptr, nullptr, SOCK_CLOEXEC);
      if (client < 0) {
        if (errno == EINTR || errno == ECONNABORTED)
          continue;
        throw std::runtime_error(std::string("accept: ") + std::strerror(errno));
      }
      std::thread(relay, client, to, delay, seed + n).detach();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "delay-relay: %s\n", e.what());
    return 1;
  }
}
