// `sinew run --dashboard` (docs/dashboard.md) as a user starts it: the
// JSON endpoints read while the run goes, the token, the refusals, and a
// stranger sending garbage, which changes nothing in the run's outputs.

#include <arpa/inet.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "support/Process.hpp"
#include "support/TestPaths.hpp"

namespace sinew::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::json;
using namespace std::chrono_literals;

int test_port(int salt) {
  const std::string endpoint = loopback_endpoint(salt);
  return std::stoi(endpoint.substr(endpoint.rfind(':') + 1));
}

// GET path from the dashboard; the status and body, or nothing if it does not answer.
std::optional<httplib::Result> get(int port, const std::string& path,
                                   const httplib::Headers& headers = {}) {
  httplib::Client client("127.0.0.1", port);
  client.set_connection_timeout(2, 0);
  client.set_read_timeout(10, 0);
  auto result = client.Get(path.c_str(), headers);
  if (!result)
    return std::nullopt;
  return result;
}

std::optional<Json> get_json(int port, const std::string& path) {
  const auto r = get(port, path);
  if (!r || (*r)->status != 200)
    return std::nullopt;
  return Json::parse((*r)->body);
}

// Bytes sent raw to the port, as a stranger would; the connection closed after.
void send_raw(int port, const std::string& bytes, std::chrono::milliseconds hold = 0ms) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
    (void)!::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    std::this_thread::sleep_for(hold);
  }
  ::close(fd);
}

std::string garbage(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(n, '\0');
  for (auto& c : s)
    c = static_cast<char>(rng() & 0xff);
  return s;
}

// Waits until the run's dashboard says generation >= `generation`.
std::optional<Json> wait_for_generation(int port, int generation, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (auto run = get_json(port, "/api/run"); run && (*run)["generation"].get<int>() >= generation)
      return run;
    std::this_thread::sleep_for(50ms);
  }
  return std::nullopt;
}

TEST(Dashboard, ServesTheRunAsItGoesAndStrangersChangeNothing) {
  const fs::path dir = scratch_dir("dashboard-live");
  const int port = test_port(41);
  const int generations = 12;
  // Evaluations four times the quick run's (about 12 s on an idle 2-core
  // machine, where the quick run's 3 s ended before the checks below did).
  const std::vector<std::string> slower = {"--set", "scenario.duration=20"};
  auto live = slower;
  live.insert(live.end(), {"--dashboard", "127.0.0.1:" + std::to_string(port)});
  Background run(quick_run(dir / "live", generations, 2, live), dir / "live.log");

  const auto first = wait_for_generation(port, 1, 120s);
  ASSERT_TRUE(first) << read_file(dir / "live.log");
  EXPECT_EQ((*first)["kind"], "run");
  EXPECT_EQ((*first)["state"], "running");
  EXPECT_EQ((*first)["last"]["generations"], generations);
  const int seen = (*first)["generation"];

  // A stranger: random bytes, a request line of garbage, a header far
  // too long, a body far too large, a connection left half open.
  for (unsigned i = 0; i < 20; ++i)
    send_raw(port, garbage(1 + i * 97, i));
  send_raw(port, "GARBAGE / HTTP/9.9\r\n\r\n");
  send_raw(port, "GET /" + std::string(100000, 'a') + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  send_raw(port,
           "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX: " + std::string(200000, 'b') + "\r\n\r\n");
  send_raw(port, "POST /api/run HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 100000000\r\n\r\n" +
                     garbage(100000, 7));
  send_raw(port, "GET /api/run HTTP/1.1\r\nHost: 127.0.0.1\r\n", 300ms);
  // Another site's page reaching the port through a name of its own.
  const auto rebound = get(port, "/api/run", {{"Host", "evil.example:" + std::to_string(port)}});
  ASSERT_TRUE(rebound);
  EXPECT_EQ((*rebound)->status, 403);
  const auto missing = get(port, "/no/such/page");
  ASSERT_TRUE(missing);
  EXPECT_EQ((*missing)->status, 404);

  // The generations grow, and the page's data follows them.
  const auto later = wait_for_generation(port, seen + 2, 120s);
  ASSERT_TRUE(later) << read_file(dir / "live.log");
  const auto page = get_json(port, "/api/page");
  ASSERT_TRUE(page);
  EXPECT_EQ((*page)["kind"], "run");
  EXPECT_GE((*page)["page"]["datasets"]["generations"].size(), static_cast<std::size_t>(seen + 2));
  const auto html = get(port, "/");
  ASSERT_TRUE(html);
  EXPECT_EQ((*html)->status, 200);
  EXPECT_THAT((*html)->body, HasSubstr("<meta name=\"generator\" content=\"sinew report\">"));
  EXPECT_THAT((*html)->body, HasSubstr("window.sinewLive"));
  EXPECT_THAT((*html)->get_header_value("Content-Security-Policy"),
              HasSubstr("connect-src 'self'"));

  // The workers table holds the two real local workers, with their work.
  std::optional<Json> workers;
  for (int i = 0; i < 100; ++i) {
    workers = get_json(port, "/api/workers");
    if (workers && (*workers)["workers"].size() == 2 &&
        (*workers)["workers"][0]["evaluations"].get<int>() > 0 &&
        (*workers)["workers"][1]["evaluations"].get<int>() > 0)
      break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(workers);
  ASSERT_EQ((*workers)["workers"].size(), 2u) << workers->dump();
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  for (const auto& w : (*workers)["workers"]) {
    EXPECT_EQ(w["host"].get<std::string>(), std::string(host));
    EXPECT_GE(w["slots"].get<int>(), 1);
    EXPECT_GT(w["evaluations"].get<int>(), 0);
    EXPECT_LT(w["last_seen_seconds"].get<double>(), 5.0);
    EXPECT_FALSE(w["id"].get<std::string>().empty());
  }
  EXPECT_GE((*workers)["dispatch"]["results_accepted"].get<int>(), 24 * (seen + 1));
  EXPECT_EQ((*workers)["dispatch"]["workers_joined"], 2);
  // The garbage reached the HTTP server only, never the dispatcher.
  EXPECT_EQ((*workers)["dispatch"]["messages_malformed"], 0);

  ASSERT_EQ(run.wait(180s), 0) << read_file(dir / "live.log");
  const auto plain = run_program(quick_run(dir / "plain", generations, 2, slower));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(read_file(dir / "live" / "generations.csv"),
            read_file(dir / "plain" / "generations.csv"));
  EXPECT_GE(expect_same_outputs(dir / "live", dir / "plain"), generations);
  // The dashboard is gone with the run.
  EXPECT_FALSE(get(port, "/api/run"));
}

TEST(Dashboard, ATokenIsRequiredOfEveryRequest) {
  const fs::path dir = scratch_dir("dashboard-token");
  const int port = test_port(43);
  const std::string token = "correct-horse-battery-staple";
  Background run(quick_run(dir / "run", 200, 1,
                           {"--dashboard", std::to_string(port), "--dashboard-token", token}),
                 dir / "run.log");
  std::optional<httplib::Result> with;
  for (int i = 0; i < 200 && !with; ++i) {
    with = get(port, "/api/run?token=" + token);
    if (!with)
      std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(with) << read_file(dir / "run.log");
  EXPECT_EQ((*with)->status, 200);
  const std::vector<std::string> refused = {"/",
                                            "/api/run",
                                            "/api/workers",
                                            "/api/page",
                                            "/api/run?token=wrong",
                                            "/api/run?token=" + token + "x",
                                            "/api/run?token="};
  for (const std::string& path : refused) {
    const auto r = get(port, path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ((*r)->status, 403) << path;
    EXPECT_THAT((*r)->body, ::testing::Not(HasSubstr("generation"))) << path;
  }
  const auto bearer = get(port, "/api/workers", {{"Authorization", "Bearer " + token}});
  ASSERT_TRUE(bearer);
  EXPECT_EQ((*bearer)->status, 200);
  const auto wrong_bearer = get(port, "/api/workers", {{"Authorization", "Bearer nope"}});
  ASSERT_TRUE(wrong_bearer);
  EXPECT_EQ((*wrong_bearer)->status, 403);
  const auto page = get(port, "/?token=" + token);
  ASSERT_TRUE(page);
  EXPECT_EQ((*page)->status, 200);
  run.signal(SIGINT);
  EXPECT_EQ(run.wait(60s), 130) << read_file(dir / "run.log");
}

TEST(Dashboard, RefusesBadAddressesBeforeWritingAnything) {
  const fs::path dir = scratch_dir("dashboard-refusals");
  const int port = test_port(45);
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"--dashboard", "0.0.0.0:" + std::to_string(port)}, "--dashboard-token"},
      {{"--dashboard", "*:" + std::to_string(port)}, "reaches beyond loopback"},
      {{"--dashboard", "localhost:http"}, "--dashboard localhost:http: the port"},
      {{"--dashboard", "127.0.0.1:70000"}, "from 0 to 65535"},
      {{"--dashboard", "example.org:8080"}, "not an IP address"},
      {{"--dashboard", "[::1]8080"}, "needs a port"},
      {{"--dashboard", std::to_string(port), "--dashboard-token", "short"}, "16 or more"},
  };
  for (const auto& c : cases) {
    auto args = quick_run(dir / "run", 2, 1, c.args);
    const auto r = run_program(args);
    EXPECT_EQ(r.exit_code, 2) << c.args[1] << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(c.says)) << c.args[1];
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;  // one line
    EXPECT_FALSE(fs::exists(dir / "run")) << c.args[1];
  }
  // A port in use.
  httplib::Server squatter;
  ASSERT_TRUE(squatter.bind_to_port("127.0.0.1", port));
  const auto busy = run_program(
      quick_run(dir / "run", 2, 1, {"--dashboard", "127.0.0.1:" + std::to_string(port)}));
  EXPECT_EQ(busy.exit_code, 2) << busy.err;
  EXPECT_THAT(busy.err,
              HasSubstr("--dashboard 127.0.0.1:" + std::to_string(port) + ": cannot listen there"));
  EXPECT_FALSE(fs::exists(dir / "run"));
  // A token without a dashboard is a usage error too.
  const auto lone = run_program(quick_run(dir / "run", 2, 1, {"--dashboard-token", "generate"}));
  EXPECT_EQ(lone.exit_code, 2) << lone.err;
}

TEST(Dashboard, AGeneratedTokenIsPrintedOnceAndNotLogged) {
  const fs::path dir = scratch_dir("dashboard-generated");
  const int port = test_port(47);
  const auto r = run_program(quick_run(
      dir / "run", 2, 1, {"--dashboard", std::to_string(port), "--dashboard-token", "generate"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string prefix = "dashboard: http://127.0.0.1:" + std::to_string(port) + "/?token=";
  const auto at = r.out.find(prefix);
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string token = r.out.substr(at + prefix.size(), 32);
  EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos) << token;
  EXPECT_EQ(r.out.find(token, at + prefix.size() + 1), std::string::npos);  // once
  EXPECT_THAT(read_file(dir / "run" / "log.txt"), ::testing::Not(HasSubstr(token)));
}

TEST(Dashboard, ServesAStudyWithItsRuns) {
  const fs::path dir = scratch_dir("dashboard-study");
  const int port = test_port(49);
  Background study({sinew(), "experiment", (source_dir() / "tests/report/sweep.plan.yaml").string(),
                    "--workers", "2", "--out", (dir / "study").string(), "-q", "--generations", "3",
                    "--dashboard", std::to_string(port)},
                   dir / "study.log");
  std::optional<Json> run;
  bool saw_runs = false;
  for (int i = 0; i < 1200; ++i) {
    run = get_json(port, "/api/run");
    if (run && (*run)["kind"] == "study") {
      saw_runs = true;
      EXPECT_EQ((*run)["runs"].size(), 8u);
      int done = 0;
      for (const auto& r : (*run)["runs"])
        done += r["state"].get<std::string>() == "done" ? 1 : 0;
      if (done >= 1)
        break;
    }
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_TRUE(saw_runs) << read_file(dir / "study.log");
  const auto page = get_json(port, "/api/page");
  ASSERT_TRUE(page);
  EXPECT_EQ((*page)["kind"], "study");
  EXPECT_GE((*page)["page"]["datasets"]["replicates"].size(), 1u);
  // The page names the study's directory, not where the dashboard made its summaries.
  EXPECT_THAT((*page)["page"].dump(), ::testing::Not(HasSubstr("sinew-dashboard-")));
  ASSERT_EQ(study.wait(240s), 0) << read_file(dir / "study.log");
}

}  // namespace
}  // namespace sinew::test
