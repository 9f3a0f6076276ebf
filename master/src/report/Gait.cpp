// The champion's gait in the run report: joint angles, footfalls and the
// torso's path, from RUN/replay.json, the recording `sinew-eval --record`
// makes of the champion's re-simulation (the master has no physics), and a
// link to RUN/replay.html, its 3D replay (`sinew-eval --replay`).

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "report/Page.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/master/run/RunFiles.hpp"
#include "sinew/v1/replay.pb.h"

namespace sinew::master::report {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "sinew recording 1";

std::string make_command(const fs::path& dir) {
  return "sinew-eval --config " + RunFiles(dir).config().string() + " --champion " +
         RunFiles(dir).best().string() + " --replay " + RunFiles(dir).replay_page().string() +
         " --record " + RunFiles(dir).replay_record().string();
}

v1::Recording read_recording(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw Error(file.string() + ": cannot open file");
  std::stringstream text;
  text << in.rdbuf();
  v1::Recording r;
  const auto status = google::protobuf::util::JsonStringToMessage(text.str(), &r);
  if (!status.ok() || r.format() != kFormat)
    throw Error(file.string() + ": not a recording of sinew-eval --record");
  const std::size_t samples = r.time_size();
  const std::size_t bodies = r.bodies_size();
  if (r.torso() >= bodies || r.poses_size() != static_cast<int>(samples * bodies * 7) ||
      r.angles_size() != static_cast<int>(samples * r.axes_size()) ||
      r.ground_size() != static_cast<int>(samples * bodies)) {
    throw Error(file.string() + ": its samples do not match its bodies and axes");
  }
  return r;
}

// Why the recording is not of this champion, or empty if it is.
std::string mismatch(const v1::Recording& r, const v1::ChampionRecord& champion) {
  if (r.generation() == champion.generation() && r.individual() == champion.individual() &&
      std::bit_cast<std::uint64_t>(r.result().fitness()) ==
          std::bit_cast<std::uint64_t>(champion.fitness()) &&
      r.fitness_checked()) {
    return "";
  }
  return "replay.json records generation " + std::to_string(r.generation()) + ", individual " +
         std::to_string(r.individual()) + " (fitness " + format_number(r.result().fitness(), 8) +
         (r.fitness_checked() ? "" : ", not checked against a champion") +
         "), not champions/best.json's generation " + std::to_string(champion.generation()) +
         ", individual " + std::to_string(champion.individual()) + " (fitness " +
         format_number(champion.fitness(), 8) + ")";
}

Json angle_rows(const v1::Recording& r) {
  Json rows = Json::array();
  const int axes = r.axes_size();
  for (int k = 0; k < r.time_size(); ++k) {
    for (int a = 0; a < axes; ++a) {
      rows.push_back({{"time", r.time(k)},
                      {"axis", r.axes(a)},
                      {"angle", r.angles(k * axes + a) * 180 / std::numbers::pi}});
    }
  }
  return rows;
}

// The feet: the bodies with touch sensors, or without any, every body that
// touched the ground at some time.
std::vector<int> feet(const v1::Recording& r) {
  std::vector<int> out;
  const int bodies = r.bodies_size();
  for (int b = 0; b < bodies; ++b) {
    if (r.bodies(b).touch_sensor())
      out.push_back(b);
  }
  if (!out.empty())
    return out;
  for (int b = 0; b < bodies; ++b) {
    for (int k = 0; k < r.time_size(); ++k) {
      if (r.ground(k * bodies + b) != 0) {
        out.push_back(b);
        break;
      }
    }
  }
  return out;
}

// One bar per run of samples in contact: from the first such sample's time
// to one sample period after the last (the end at most).
Json footfall_rows(const v1::Recording& r, const std::vector<int>& feet) {
  Json rows = Json::array();
  const int bodies = r.bodies_size();
  const int samples = r.time_size();
  for (const int b : feet) {
    for (int k = 0; k < samples; ++k) {
      if (r.ground(k * bodies + b) == 0)
        continue;
      const int first = k;
      while (k + 1 < samples && r.ground((k + 1) * bodies + b) != 0)
        ++k;
      rows.push_back({{"body", r.bodies(b).name()},
                      {"start", r.time(first)},
                      {"end", std::min(r.time(k) + r.sample_period(), r.duration())}});
    }
  }
  return rows;
}

Json path_rows(const v1::Recording& r, double (&box)[4]) {
  Json rows = Json::array();
  const int bodies = r.bodies_size();
  box[0] = box[2] = INFINITY;
  box[1] = box[3] = -INFINITY;
  for (int k = 0; k < r.time_size(); ++k) {
    const int o = (k * bodies + static_cast<int>(r.torso())) * 7;
    const double x = r.poses(o), y = r.poses(o + 1);
    rows.push_back({{"time", r.time(k)}, {"x", x}, {"y", y}});
    box[0] = std::min(box[0], x);
    box[1] = std::max(box[1], x);
    box[2] = std::min(box[2], y);
    box[3] = std::max(box[3], y);
  }
  return rows;
}

// The same metres on both axes: a square around the path.
void square_axes(Json& spec, const double (&box)[4]) {
  const double half = std::max({0.05, (box[1] - box[0]) * 0.55, (box[3] - box[2]) * 0.55});
  const double cx = (box[0] + box[1]) / 2, cy = (box[2] + box[3]) / 2;
  Json& enc = spec["layer"][0]["encoding"];
  enc["x"]["scale"]["domain"] = {cx - half, cx + half};
  enc["y"]["scale"]["domain"] = {cy - half, cy + half};
}

}  // namespace

Section gait_section(const fs::path& dir, const v1::ChampionRecord& champion, Json& datasets) {
  Section s{"gait", "The champion's gait and replay", "", "", {}};
  const fs::path file = RunFiles(dir).replay_record();
  if (!fs::exists(file)) {
    s.text =
        "No recording of the champion in this directory. Make its 3D replay and the "
        "recording these plots are drawn from with: " +
        make_command(dir) + " and run sinew report again.";
    return s;
  }
  const v1::Recording r = read_recording(file);
  if (const std::string why = mismatch(r, champion); !why.empty()) {
    s.text = why + ": no gait plots. Make it again with: " + make_command(dir);
    return s;
  }
  s.text = "From replay.json: the champion re-simulated by sinew-eval (fitness " +
           format_number(r.result().fitness(), 8) + ", the recorded one bit for bit), " +
           std::to_string(r.time_size()) + " samples at " +
           format_number(1.0 / r.sample_period(), 4) + " Hz over " +
           format_number(r.duration(), 4) + " s.";
  datasets["gait_angles"] = angle_rows(r);
  const std::vector<int> foot = feet(r);
  datasets["gait_footfall"] = footfall_rows(r, foot);
  double box[4];
  datasets["gait_path"] = path_rows(r, box);
  s.charts.push_back(chart("gait_angles", "run_gait_angles", "Joint angles",
                           "Each motor axis' angle (JOINT.1 and JOINT.2 are a universal "
                           "joint's two axes). Click a legend entry to pick one."));
  Chart footfall = chart("gait_footfall", "run_gait_footfall", "Footfalls",
                         "When each foot touched the ground (touch-sensor bodies, or every body "
                         "that touched it), sampled as the replay.");
  Json names = Json::array();
  for (const int b : foot)
    names.push_back(r.bodies(b).name());
  footfall.spec["encoding"]["y"]["scale"]["domain"] = names;
  s.charts.push_back(std::move(footfall));
  Chart path = chart("gait_path", "run_gait_path", "The torso's path from above",
                     "Its centre of mass in x and y, the same scale on both axes; the dot "
                     "is the start.");
  square_axes(path.spec, box);
  s.charts.push_back(std::move(path));
  return s;
}

void link_replay(Page& page, const fs::path& dir, const fs::path& report_file) {
  const fs::path replay = RunFiles(dir).replay_page();
  std::error_code ec;
  if (!fs::exists(replay, ec))
    return;
  for (Section& s : page.sections) {
    if (s.id != "gait")
      continue;
    const fs::path from = fs::absolute(report_file, ec).parent_path();
    fs::path href = fs::relative(fs::absolute(replay, ec), from, ec);
    if (ec || href.empty())
      href = fs::absolute(replay, ec);
    s.html = "<p><a id=\"replay-link\" href=\"" + escape_html(href.generic_string()) +
             "\">Watch the champion in 3D</a> (" + escape_html(replay.string()) +
             ", made by sinew-eval --replay; it opens offline).</p>" + s.html;
  }
}

}  // namespace sinew::master::report
