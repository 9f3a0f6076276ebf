// sinew_survey: evaluates many random genomes of the chapter 6 scenario (or
// of any experiment config, --config) and summarises what they do:
// distance, torso height, how many end upside down or blow up, and
// evaluations per second. Used to choose the robots' and the physics'
// defaults (docs/physics.md).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "sinew/worker/Simulation.hpp"

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
  return v[i];
}

void summary(const char* name, const std::vector<double>& v) {
  std::printf("%-18s min %.4f  p10 %.4f  p50 %.4f  p90 %.4f  max %.4f\n", name, percentile(v, 0),
              percentile(v, 0.1), percentile(v, 0.5), percentile(v, 0.9), percentile(v, 1));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Evaluates random genomes of the chapter 6 scenario and summarises them."};
  int count = 200;
  std::uint64_t first = 1;
  bool random_theta = false;
  bool physics_only = false;
  int show = 0;
  bool list = false;
  bool no_trace = false;
  std::uint64_t seed_offset = 0;
  std::vector<std::string> overrides;
  std::string config_file;
  app.add_option("-n,--count", count, "genomes to evaluate");
  app.add_option("--config", config_file,
                 "experiment config (YAML) whose scenario to survey (default: chapter 6)")
      ->check(CLI::ExistingFile);
  app.add_option("--first", first, "seed of the first genome (genome i uses first + i)");
  app.add_option("--set", overrides, "config override, e.g. --set scenario.timestep=0.01");
  app.add_flag("--random-theta", random_theta, "draw node angles at random too");
  app.add_flag("--physics-only", physics_only, "hold every joint at 0 rad");
  app.add_option("--show", show,
                 "print the torso's height and uprightness over time for this many");
  app.add_option("--seed-offset", seed_offset,
                 "evaluation seed = genome seed + this (to measure seed sensitivity)");
  app.add_flag("--no-trace", no_trace,
               "record no trace (for timing or instruction counts; fewer statistics)");
  app.add_flag("--list", list, "print each genome's outcome and distance");
  CLI11_PARSE(app, argc, argv);

  sinew::worker::init_physics();
  const auto scenario = config_file.empty()
                            ? sinew::bench::chapter6_scenario(overrides)
                            : sinew::bench::scenario_from_file(config_file, overrides);
  const auto compiled = sinew::worker::compile(scenario);
  std::vector<double> distance, height, final_z, min_up, joint_error, mean_gap, contacts;
  int unstable = 0, invalid = 0, flipped = 0, tipped = 0;
  // Joint stops per motor axis, to count how often an axis sits on a stop.
  std::vector<double> lo, hi;
  const sinew::v1::RobotDescription nominal = sinew::bench::nominal_robot(scenario);
  for (const auto& j : nominal.joints()) {
    if (j.type() == sinew::v1::Joint::FIXED)
      continue;  // no motor axis
    lo.push_back(j.lo1());
    hi.push_back(j.hi1());
    if (j.type() == sinew::v1::Joint::UNIVERSAL) {
      lo.push_back(j.lo2());
      hi.push_back(j.hi2());
    }
  }
  std::vector<double> at_stop, past_limit;
  const double stop_margin = 0.05;  // rad, kStopMargin in worker/src/sim/Model.hpp
  sinew::worker::EvaluationTrace trace;
  sinew::worker::EvaluationOptions options;
  options.physics_only = physics_only;
  options.trace = no_trace ? nullptr : &trace;
  double seconds = 0.0;
  for (int i = 0; i < count; ++i) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
    const auto genome = sinew::bench::random_genome(scenario, seed, random_theta);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = sinew::worker::evaluate(*compiled, genome, seed + seed_offset, options);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (i < show && !no_trace) {
      std::printf("genome %llu:", static_cast<unsigned long long>(seed));
      for (std::size_t k = 0; k < trace.time.size(); k += 50) {
        std::printf(" %.2fs z %.3f up %+.2f gap %.1fmm |", trace.time[k],
                    trace.torso_position[k][2], trace.torso_up[k], trace.joint_error[k] * 1e3);
      }
      std::printf("\n");
    }
    if (list) {
      std::printf("genome %llu %s %.6f\n", static_cast<unsigned long long>(seed),
                  sinew::v1::Outcome_Name(r.outcome()).c_str(), r.fitness());
    }
    if (r.outcome() == sinew::v1::OUTCOME_UNSTABLE) {
      ++unstable;
      std::printf("unstable: genome %llu: %s\n", static_cast<unsigned long long>(seed),
                  r.error().c_str());
      continue;
    }
    if (r.outcome() != sinew::v1::OUTCOME_OK) {
      ++invalid;
      std::printf("failed: genome %llu: %s\n", static_cast<unsigned long long>(seed),
                  r.error().c_str());
      continue;
    }
    distance.push_back(r.fitness());
    height.push_back(sinew::worker::metric(r, "mean_torso_height"));
    final_z.push_back(sinew::worker::metric(r, "final_torso_z"));
    if (no_trace)
      continue;
    const double up = *std::min_element(trace.torso_up.begin(), trace.torso_up.end());
    min_up.push_back(up);
    joint_error.push_back(*std::max_element(trace.joint_error.begin(), trace.joint_error.end()) *
                          1000.0);
    double gap_sum = 0.0;
    for (double g : trace.joint_error)
      gap_sum += g;
    mean_gap.push_back(gap_sum / static_cast<double>(trace.joint_error.size()) * 1000.0);
    std::size_t on_stop = 0;
    std::size_t past = 0;
    for (std::size_t k = 0; k < trace.angle.size(); ++k) {
      const std::size_t a = k % lo.size();
      if (trace.angle[k] <= lo[a] || trace.angle[k] >= hi[a])
        ++past;
      if (trace.angle[k] <= lo[a] - stop_margin || trace.angle[k] >= hi[a] + stop_margin) {
        ++on_stop;
      }
    }
    const auto samples = static_cast<double>(trace.angle.size());
    at_stop.push_back(100.0 * static_cast<double>(on_stop) / samples);
    past_limit.push_back(100.0 * static_cast<double>(past) / samples);
    double contact_sum = 0.0;
    for (int c : trace.contacts)
      contact_sum += c;
    contacts.push_back(contact_sum / static_cast<double>(trace.contacts.size()));
    if (trace.torso_up.back() < 0)
      ++flipped;
    if (trace.torso_up.back() < 0.5)
      ++tipped;
  }
  std::printf(
      "genomes %d  ok %zu  unstable %d  failed %d  at end: tipped over (up < 0.5) %d, upside "
      "down %d\n",
      count, distance.size(), unstable, invalid, tipped, flipped);
  summary("distance m", distance);
  summary("mean torso z m", height);
  summary("final torso z m", final_z);
  if (!no_trace) {
    summary("min torso up", min_up);
    summary("max joint gap mm", joint_error);
    summary("mean joint gap mm", mean_gap);
    summary("contacts per step", contacts);
    summary("% axis-steps past lo/hi", past_limit);
    summary("% axis-steps on stop", at_stop);
  }
  std::printf("evaluations/s %.1f%s\n", count / seconds, no_trace ? "" : " (with trace recording)");
  return 0;
}
