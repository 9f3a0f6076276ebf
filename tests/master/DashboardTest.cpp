// The dashboard in process (docs/dashboard.md): its addresses, what it
// serves from what the run published, the token and the Host check. The
// integration test (tests/integration/DashboardTest.cpp) runs it inside
// `sinew run`, and tests/report/ in a browser.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "sinew/common/Error.hpp"
#include "sinew/master/dashboard/Dashboard.hpp"
#include "support/TestPaths.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Json = nlohmann::json;

TEST(DashboardAddress, PortAloneIsLoopbackAndOtherHostsAreNot) {
  const auto port = parse_dashboard_address("8080");
  EXPECT_EQ(port.host, "127.0.0.1");
  EXPECT_EQ(port.port, 8080);
  EXPECT_TRUE(port.loopback);
  EXPECT_TRUE(parse_dashboard_address("localhost:1").loopback);
  EXPECT_TRUE(parse_dashboard_address("127.8.9.10:0").loopback);
  const auto v6 = parse_dashboard_address("[::1]:9000");
  EXPECT_EQ(v6.host, "::1");
  EXPECT_TRUE(v6.loopback);
  const auto all = parse_dashboard_address("*:8080");
  EXPECT_EQ(all.host, "0.0.0.0");
  EXPECT_FALSE(all.loopback);
  EXPECT_FALSE(parse_dashboard_address("192.168.1.5:80").loopback);
  EXPECT_FALSE(parse_dashboard_address("[::]:80").loopback);
  // A name that only starts like loopback is not an address at all.
  for (const char* bad :
       {"", ":", "x", "127.0.0.1:", "127.0.0.1:-1", "127.0.0.1:65536", "127.0.0.1.evil.example:80",
        "host:80", "[::1]", "[::1]80", "1:2:3", "127.0.0.1:80x", "256.1.1.1:80"}) {
    EXPECT_THROW(parse_dashboard_address(bad), ConfigError) << bad;
  }
  try {
    parse_dashboard_address("nowhere:80");
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--dashboard nowhere:80"));
  }
}

TEST(DashboardAddress, GeneratedTokensAreLongAndDiffer) {
  const std::string a = generate_dashboard_token(), b = generate_dashboard_token();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_NE(a, b);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
}

const char* kGenerationsHeader =
    "generation,evaluations,best_fitness,mean_fitness,median_fitness,worst_fitness,"
    "best_individual,best_distance,best_mean_torso_height,mean_torso_height,unstable,invalid,"
    "failed,best_connections,best_hidden_nodes,species,solved\n";

struct Served {
  int status = 0;
  std::string body;
};

Served get(int port, const std::string& path, const httplib::Headers& headers = {}) {
  httplib::Client client("127.0.0.1", port);
  auto r = client.Get(path.c_str(), headers);
  if (!r)
    return {};
  return {r->status, r->body};
}

TEST(Dashboard, ServesWhatTheRunPublished) {
  const fs::path dir = test::scratch_dir("dashboard-unit");
  std::ofstream(dir / "config.yaml") << "name: t\ngenerations: 5\n";
  DashboardOptions o;
  o.address = parse_dashboard_address("127.0.0.1:0");
  o.dir = dir;
  o.name = "t";
  Dashboard dashboard(o);
  ASSERT_GT(dashboard.port(), 0);
  EXPECT_EQ(dashboard.url(), "http://127.0.0.1:" + std::to_string(dashboard.port()) + "/");

  // Before generation 0: a notice, and no generation.
  Json run = Json::parse(get(dashboard.port(), "/api/run").body);
  EXPECT_EQ(run["generation"], -1);
  EXPECT_EQ(run["state"], "starting");
  Json page = Json::parse(get(dashboard.port(), "/api/page").body);
  EXPECT_EQ(page["kind"], "notice");
  EXPECT_THAT(get(dashboard.port(), "/").body, HasSubstr("window.sinewLive"));

  std::ofstream(dir / "generations.csv", std::ios::binary)
      << kGenerationsHeader << "0,10,1.5,0.5,0.4,0,3,1.5,0.2,0.18,1,0,0,0,0,0,0\n";
  GenerationReport g;
  g.generation = 0;
  g.generations = 5;
  g.best = 1.5;
  dashboard.publish_generation(g);
  run = Json::parse(get(dashboard.port(), "/api/run").body);
  EXPECT_EQ(run["generation"], 0);
  EXPECT_EQ(run["state"], "running");
  EXPECT_EQ(run["last"]["best"], 1.5);
  page = Json::parse(get(dashboard.port(), "/api/page").body);
  EXPECT_EQ(page["kind"], "run");
  EXPECT_EQ(page["version"], run["page_version"]);
  EXPECT_EQ(page["page"]["datasets"]["generations"].size(), 1u);

  // The next generation, and the page follows the files.
  std::ofstream(dir / "generations.csv", std::ios::binary | std::ios::app)
      << "1,20,2.5,0.9,0.8,0,1,2.5,0.21,0.19,0,0,0,0,0,0,0\n";
  g.generation = 1;
  dashboard.publish_generation(g);
  page = Json::parse(get(dashboard.port(), "/api/page").body);
  EXPECT_EQ(page["page"]["datasets"]["generations"].size(), 2u);
  dashboard.finish("finished");
  EXPECT_EQ(Json::parse(get(dashboard.port(), "/api/run").body)["state"], "finished");
  // No dispatcher published yet: an empty workers table.
  EXPECT_EQ(Json::parse(get(dashboard.port(), "/api/workers").body)["workers"].size(), 0u);
  // Only GET is served; a page of another host name is refused.
  EXPECT_EQ(get(dashboard.port(), "/api/run", {{"Host", "attacker.example"}}).status, 403);
  httplib::Client client("127.0.0.1", dashboard.port());
  const auto post = client.Post("/api/run", "x", "text/plain");
  ASSERT_TRUE(post);
  EXPECT_NE(post->status, 200);
}

TEST(Dashboard, WithATokenEveryRequestNeedsIt) {
  const fs::path dir = test::scratch_dir("dashboard-unit-token");
  DashboardOptions o;
  o.address = parse_dashboard_address("127.0.0.1:0");
  o.dir = dir;
  o.token = "0123456789abcdef";
  Dashboard dashboard(o);
  const int port = dashboard.port();
  EXPECT_EQ(get(port, "/api/run").status, 403);
  EXPECT_EQ(get(port, "/api/run?token=0123456789abcdeF").status, 403);
  EXPECT_EQ(get(port, "/api/run?token=0123456789abcde").status, 403);
  EXPECT_EQ(get(port, "/?token=").status, 403);
  EXPECT_EQ(get(port, "/api/run", {{"Authorization", "Bearer 0123456789abcdeff"}}).status, 403);
  EXPECT_EQ(get(port, "/api/run?token=0123456789abcdef").status, 200);
  EXPECT_EQ(get(port, "/api/workers", {{"Authorization", "Bearer 0123456789abcdef"}}).status, 200);
  // With a token the host name does not matter (the token is the check).
  EXPECT_EQ(get(port, "/api/run?token=0123456789abcdef", {{"Host", "dash.example"}}).status, 200);
}

TEST(Dashboard, APortInUseIsAClearError) {
  DashboardOptions o;
  o.address = parse_dashboard_address("127.0.0.1:0");
  o.dir = test::scratch_dir("dashboard-unit-busy");
  Dashboard first(o);
  o.address.port = first.port();
  try {
    Dashboard second(o);
    ADD_FAILURE() << "bound a port in use";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--dashboard 127.0.0.1:" + std::to_string(first.port()) +
                                    ": cannot listen there"));
  }
}

}  // namespace
}  // namespace sinew::master
