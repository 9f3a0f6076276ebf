#include "sinew/master/dashboard/Dashboard.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "report/Assets.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/report/Report.hpp"
#include "sinew/master/run/RunFiles.hpp"

namespace sinew::master {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr auto kDispatchInterval = std::chrono::milliseconds(250);
constexpr auto kRateWindow = std::chrono::seconds(10);

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool is_ip_loopback(const std::string& host) {
  in_addr v4{};
  if (::inet_pton(AF_INET, host.c_str(), &v4) == 1)
    return (ntohl(v4.s_addr) >> 24) == 127;
  in6_addr v6{};
  return ::inet_pton(AF_INET6, host.c_str(), &v6) == 1 && IN6_IS_ADDR_LOOPBACK(&v6);
}

bool is_ip_address(const std::string& host) {
  in_addr v4{};
  in6_addr v6{};
  return ::inet_pton(AF_INET, host.c_str(), &v4) == 1 ||
         ::inet_pton(AF_INET6, host.c_str(), &v6) == 1;
}

// Whether a request's Host header names this machine's loopback (with or
// without a port): a page of another site reaching the dashboard through a
// name it controls (DNS rebinding) sends that name instead.
bool host_header_is_loopback(std::string host) {
  if (host.starts_with("[")) {
    const auto close = host.find(']');
    if (close == std::string::npos)
      return false;
    return is_ip_loopback(host.substr(1, close - 1));
  }
  if (const auto colon = host.rfind(':'); colon != std::string::npos)
    host.resize(colon);
  return host == "localhost" || is_ip_loopback(host);
}

// Equal, in a time that does not depend on where they differ.
bool same_token(const std::string& given, const std::string& token) {
  unsigned char diff = given.size() == token.size() ? 0 : 1;
  for (std::size_t i = 0; i < given.size(); ++i)
    diff |= static_cast<unsigned char>(given[i] ^ token[i % token.size()]);
  return diff == 0;
}

Json json_of(const DispatcherStats& s) {
  return {{"tasks_sent", s.tasks_sent},
          {"results_accepted", s.results_accepted},
          {"results_duplicate", s.results_duplicate},
          {"results_invalid", s.results_invalid},
          {"messages_malformed", s.messages_malformed},
          {"workers_joined", s.workers_joined},
          {"workers_rejected", s.workers_rejected},
          {"workers_expired", s.workers_expired},
          {"workers_dropped", s.workers_dropped},
          {"tasks_requeued", s.tasks_requeued},
          {"tasks_failed", s.tasks_failed},
          {"deadlines_missed", s.deadlines_missed},
          {"worker_errors", s.worker_errors},
          {"backups_sent", s.backups_sent},
          {"results_verified", s.results_verified},
          {"verify_mismatches", s.verify_mismatches},
          {"verify_skipped", s.verify_skipped},
          {"results_redone", s.results_redone},
          {"scenarios_sent", s.scenarios_sent},
          {"calibrations_sent", s.calibrations_sent},
          {"workers_calibrated", s.workers_calibrated},
          {"workers_refused", s.workers_refused}};
}

Json json_of(const GenerationReport& g) {
  return {{"generation", g.generation},
          {"generations", g.generations},
          {"best", g.best},
          {"mean", g.mean},
          {"evaluations_per_second", g.evaluations_per_second},
          {"workers", g.workers},
          {"remaining_seconds", g.remaining_seconds},
          {"connections", g.connections},
          {"hidden_nodes", g.hidden_nodes},
          {"species", g.species}};
}

struct WorkerRow {
  WorkerView info;
  double rate = 0;  // valid results per second over the last 10 s
};

// The dispatcher at a moment, as published.
struct DispatchSnapshot {
  bool any = false;
  DispatcherStats stats;
  std::size_t queued = 0;
  double busy_seconds = 0;
  std::vector<WorkerRow> workers;
  Clock::time_point at{};
};

struct StudyRunRow {
  std::string treatment;
  std::uint64_t seed = 0;
  std::uint32_t generations = 0;
  std::optional<GenerationReport> last;
  std::string state = "waiting";
};

// The page the server last built, and for which version of the run.
struct BuiltPage {
  std::uint64_t version = ~std::uint64_t{0};
  ReportView view;
};

// A response body as it is: given with its length, so cpp-httplib does not
// compress it (brotli at its default quality takes seconds for the page's
// megabyte, on a thread the workers need).
void send(httplib::Response& res, std::string body, const char* type) {
  auto text = std::make_shared<const std::string>(std::move(body));
  res.set_content_provider(
      text->size(), type, [text](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
        return sink.write(text->data() + offset, std::min(length, text->size() - offset));
      });
}

// The dashboard's live part (web/dashboard/live.js), after the report's
// own script: it needs the page's views.
std::string live_script(std::uint64_t version) {
  std::string code(report::asset("dashboard/live"));
  if (code.find("</script") != std::string::npos)
    throw Error("web/dashboard/live.js holds \"</script\"");
  return "<script>window.sinewPageVersion = " + std::to_string(version) + ";\n" + code +
         "</script>\n";
}

}  // namespace

struct Dashboard::State {
  DashboardOptions options;
  Clock::time_point started = Clock::now();
  httplib::Server server;
  std::thread thread;
  std::atomic<bool> listening_over{false};  // listen_after_bind() returned
  int port = 0;
  fs::path summary_dir;  // a study's summaries for its page, made here

  std::mutex mutex;  // guards what the run publishes, below
  std::uint64_t page_version = 0;
  std::string state = "starting";
  std::optional<GenerationReport> last;
  std::vector<StudyRunRow> runs;
  std::optional<StudyProgress> progress;
  DispatchSnapshot dispatch;

  std::mutex page_mutex;  // guards the page built (held while building it)
  BuiltPage page;

  // Rate windows of each session, touched by the publishing thread only.
  std::map<std::uint64_t, std::deque<std::pair<Clock::time_point, std::uint64_t>>> windows;

  bool authorised(const httplib::Request& req) const;
  void routes();
  Json run_json();
  Json workers_json();
  const ReportView& current_page(std::uint64_t& version);
  ReportView build_page();
};

bool Dashboard::State::authorised(const httplib::Request& req) const {
  if (options.token.empty())
    return host_header_is_loopback(req.get_header_value("Host"));
  if (req.has_param("token"))
    return same_token(req.get_param_value("token"), options.token);
  const std::string auth = req.get_header_value("Authorization");
  return auth.starts_with("Bearer ") && same_token(auth.substr(7), options.token);
}

Json Dashboard::State::run_json() {
  std::unique_lock lock(mutex);
  Json j = {{"kind", options.runs.empty() ? "run" : "study"},
            {"name", options.name},
            {"dir", options.dir.string()},
            {"state", state},
            {"page_version", page_version},
            {"uptime_seconds", seconds_between(started, Clock::now())}};
  if (options.runs.empty()) {
    j["generation"] = last ? static_cast<std::int64_t>(last->generation) : -1;
    if (last)
      j["last"] = json_of(*last);
    return j;
  }
  Json rows = Json::array();
  for (const auto& r : runs) {
    Json row = {{"treatment", r.treatment},
                {"seed", r.seed},
                {"generations", r.generations},
                {"state", r.state},
                {"generation", r.last ? static_cast<std::int64_t>(r.last->generation) : -1}};
    if (r.last)
      row["best"] = r.last->best;
    rows.push_back(std::move(row));
  }
  j["runs"] = std::move(rows);
  if (progress) {
    j["progress"] = {{"runs", progress->runs},
                     {"done", progress->done},
                     {"running", progress->running},
                     {"evaluations_per_second", progress->evaluations_per_second},
                     {"workers", progress->workers},
                     {"utilisation", progress->utilisation},
                     {"remaining_seconds", progress->remaining_seconds}};
  }
  return j;
}

Json Dashboard::State::workers_json() {
  DispatchSnapshot d;
  {
    std::unique_lock lock(mutex);
    d = dispatch;
  }
  Json workers = Json::array();
  for (const auto& w : d.workers) {
    workers.push_back({{"session", w.info.session},
                       {"id", w.info.worker_id},
                       {"host", w.info.host},
                       {"slots", w.info.slots},
                       {"evaluations", w.info.results},
                       {"rate", w.rate},
                       {"held", w.info.held},
                       {"last_seen_seconds", w.info.silent_seconds},
                       {"calibrating", w.info.calibrating}});
  }
  Json j = {{"workers", std::move(workers)}};
  if (d.any) {
    j["dispatch"] = json_of(d.stats);
    j["dispatch"]["queued"] = d.queued;
    j["dispatch"]["busy_seconds"] = d.busy_seconds;
    j["snapshot_age_seconds"] = seconds_between(d.at, Clock::now());
  }
  return j;
}

// The report's page of the run (or of the study's finished runs) as the
// files are now. Runs on a server thread: the run goes on meanwhile.
ReportView Dashboard::State::build_page() {
  if (options.runs.empty()) {
    if (!fs::exists(RunFiles(options.dir).generations())) {
      return report_notice("Run " + options.name,
                           "No generation recorded yet: the charts appear with generation 0.");
    }
    return report_view(options.dir);
  }
  write_study_summary(summary_dir, options.runs);
  try {
    return report_view(summary_dir, options.dir);
  } catch (const Error&) {
    return report_notice("Study " + options.name,
                         "No run of the study has finished yet: the study's charts (of its "
                         "finished runs) appear when one has. The table above follows every "
                         "run.");
  }
}

const ReportView& Dashboard::State::current_page(std::uint64_t& version) {
  {
    std::unique_lock lock(mutex);
    version = page_version;
  }
  if (page.version != version) {
    try {
      page.view = build_page();
      page.version = version;
    } catch (const std::exception& e) {
      // A file caught while being written: the page as it was, tried again
      // at the next request.
      spdlog::debug("dashboard: page not rebuilt: {}", e.what());
      if (page.view.html.empty())
        page.view = report_notice("Run " + options.name, e.what());
    }
  }
  version = page.version == ~std::uint64_t{0} ? 0 : page.version;
  return page.view;
}

void Dashboard::State::routes() {
  server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("X-Frame-Options", "DENY");
    if (authorised(req))
      return httplib::Server::HandlerResponse::Unhandled;
    res.status = 403;
    res.set_content(options.token.empty()
                        ? "403: this dashboard answers only requests to a loopback host name\n"
                        : "403: give the dashboard's token: ?token=TOKEN or "
                          "\"Authorization: Bearer TOKEN\"\n",
                    "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  server.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    std::unique_lock lock(page_mutex);
    std::uint64_t version = 0;
    std::string html = current_page(version).html;
    const auto body_end = html.rfind("</body>");
    html.insert(body_end == std::string::npos ? html.size() : body_end, live_script(version));
    res.set_header("Content-Security-Policy",
                   "default-src 'none'; script-src 'unsafe-inline' 'unsafe-eval'; style-src "
                   "'unsafe-inline'; img-src data:; connect-src 'self'; frame-ancestors 'none'");
    send(res, std::move(html), "text/html; charset=utf-8");
  });
  // Browsers ask for one; the page has none.
  server.Get("/favicon.ico",
             [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  server.Get("/api/page", [this](const httplib::Request&, httplib::Response& res) {
    std::unique_lock lock(page_mutex);
    std::uint64_t version = 0;
    const ReportView& view = current_page(version);
    send(res,
         "{\"version\":" + std::to_string(version) + ",\"kind\":\"" + view.kind +
             "\",\"page\":" + view.data + "}",
         "application/json");
  });
  server.Get("/api/run", [this](const httplib::Request&, httplib::Response& res) {
    send(res, run_json().dump(-1, ' ', false, Json::error_handler_t::replace), "application/json");
  });
  server.Get("/api/workers", [this](const httplib::Request&, httplib::Response& res) {
    send(res, workers_json().dump(-1, ' ', false, Json::error_handler_t::replace),
         "application/json");
  });
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
        std::string what = "internal error";
        try {
          std::rethrow_exception(ep);
        } catch (const std::exception& e) {
          what = e.what();
        } catch (...) {
        }
        res.status = 500;
        res.set_content("500: " + what + "\n", "text/plain");
      });
}

DashboardAddress parse_dashboard_address(const std::string& text) {
  const auto bad = [&](const std::string& why) {
    return ConfigError("--dashboard " + text + ": " + why +
                       " (give PORT, HOST:PORT or [IPv6]:PORT, e.g. 8080 or 127.0.0.1:8080)");
  };
  std::string host = "127.0.0.1";
  std::string port = text;
  if (text.starts_with("[")) {
    const auto close = text.find("]:");
    if (close == std::string::npos)
      throw bad("an IPv6 address needs a port after it");
    host = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else if (const auto colon = text.rfind(':'); colon != std::string::npos) {
    host = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  int value = -1;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || value < 0 ||
      value > 65535)
    throw bad("the port is not a number from 0 to 65535");
  if (host == "*")
    host = "0.0.0.0";
  if (host == "localhost")
    host = "127.0.0.1";
  if (!is_ip_address(host))
    throw bad("the host is not an IP address, localhost or *");
  return {host, value, is_ip_loopback(host)};
}

std::string generate_dashboard_token() {
  std::random_device device;  // the kernel's random source
  std::string token;
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 32; ++i)
    token += hex[device() % 16];
  return token;
}

Dashboard::Dashboard(DashboardOptions options) : state_(std::make_shared<State>()) {
  State& s = *state_;
  s.options = std::move(options);
  for (const auto& r : s.options.runs) {
    StudyRunRow row;
    row.treatment = r.treatment;
    row.seed = r.config.seed();
    row.generations = static_cast<std::uint32_t>(r.config.generations());
    s.runs.push_back(std::move(row));
  }
  if (!s.options.runs.empty()) {
    char templ[] = "/tmp/sinew-dashboard-XXXXXX";
    if (::mkdtemp(templ) == nullptr)
      throw Error(std::string("dashboard: cannot make a directory in /tmp: ") +
                  std::strerror(errno));
    s.summary_dir = templ;
  }
  // Few, short-lived connections: a stranger holding sockets open costs a
  // thread of this pool at most for the read timeout.
  s.server.new_task_queue = [] { return new httplib::ThreadPool(4); };
  s.server.set_read_timeout(5, 0);
  s.server.set_write_timeout(5, 0);
  s.server.set_keep_alive_timeout(5);
  s.server.set_keep_alive_max_count(100);
  s.server.set_payload_max_length(64 * 1024);
  // cpp-httplib's default sets SO_REUSEPORT, with which a second master
  // would share the port with the first (the kernel spreading requests over
  // both): only SO_REUSEADDR, so a port in use is an error.
  s.server.set_socket_options([](int sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  s.routes();
  const DashboardAddress& a = s.options.address;
  errno = 0;
  s.port = a.port == 0 ? s.server.bind_to_any_port(a.host)
                       : (s.server.bind_to_port(a.host, a.port) ? a.port : -1);
  if (s.port < 0) {
    const int err = errno;
    if (!s.summary_dir.empty())
      fs::remove_all(s.summary_dir);
    throw ConfigError("--dashboard " + a.host + ":" + std::to_string(a.port) +
                      ": cannot listen there (" +
                      (err != 0 ? std::string(std::strerror(err)) : "is the port in use?") +
                      "): give another port");
  }
  s.thread = std::thread([state = state_] {
    state->server.listen_after_bind();
    state->listening_over = true;
  });
}

Dashboard::~Dashboard() {
  // stop() does nothing before the server runs: wait until it does.
  while (!state_->server.is_running() && !state_->listening_over)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  state_->server.stop();
  if (state_->thread.joinable())
    state_->thread.join();
  if (!state_->summary_dir.empty()) {
    std::error_code ec;
    fs::remove_all(state_->summary_dir, ec);
  }
}

std::string Dashboard::url() const {
  const std::string& host = state_->options.address.host;
  const bool v6 = host.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(state_->port) + "/";
}

int Dashboard::port() const {
  return state_->port;
}

void Dashboard::publish_generation(const GenerationReport& report) {
  std::unique_lock lock(state_->mutex);
  state_->last = report;
  state_->state = "running";
  ++state_->page_version;
}

void Dashboard::publish_run_generation(std::size_t run, const GenerationReport& report) {
  std::unique_lock lock(state_->mutex);
  state_->state = "running";
  if (run < state_->runs.size()) {
    state_->runs[run].last = report;
    state_->runs[run].state = "running";
  }
}

void Dashboard::publish_run_done(std::size_t run, bool failed) {
  std::unique_lock lock(state_->mutex);
  if (run < state_->runs.size())
    state_->runs[run].state = failed ? "failed" : "done";
  ++state_->page_version;
}

void Dashboard::publish_progress(const StudyProgress& progress) {
  std::unique_lock lock(state_->mutex);
  state_->progress = progress;
}

void Dashboard::publish_pool(const PoolSnapshot& pool) {
  const auto now = Clock::now();
  if (now - last_dispatch_ < kDispatchInterval)
    return;
  last_dispatch_ = now;
  DispatchSnapshot snap{true, pool.counters, pool.queued, pool.busy_seconds, {}, now};
  std::map<std::uint64_t, std::deque<std::pair<Clock::time_point, std::uint64_t>>> windows;
  for (const WorkerView& info : pool.workers) {
    auto& w = windows[info.session] = std::move(state_->windows[info.session]);
    w.emplace_back(now, info.results);
    while (w.size() > 2 && now - w[1].first >= kRateWindow)
      w.pop_front();
    const double span = seconds_between(w.front().first, now);
    const double rate =
        span >= 1.0 ? static_cast<double>(info.results - w.front().second) / span : 0.0;
    snap.workers.push_back({info, rate});
  }
  state_->windows = std::move(windows);  // sessions gone are forgotten
  std::unique_lock lock(state_->mutex);
  state_->dispatch = std::move(snap);
}

void Dashboard::finish(const std::string& state) {
  std::unique_lock lock(state_->mutex);
  state_->state = state;
  ++state_->page_version;
}

}  // namespace sinew::master
