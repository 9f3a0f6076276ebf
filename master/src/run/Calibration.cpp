#include "sinew/master/run/Calibration.hpp"

#include <google/protobuf/util/json_util.h>

#include <fstream>
#include <sstream>

#include "sinew/common/Error.hpp"
#include "sinew/common/Random.hpp"
#include "sinew/common/Scenario.hpp"
#include "sinew/common/Seeds.hpp"
#include "sinew/master/evolution/Evolver.hpp"
#include "sinew/master/run/RunRecorder.hpp"

namespace sinew::master {

namespace fs = std::filesystem;

v1::Task calibration_task(const v1::ExperimentConfig& config, std::uint64_t scenario_hash) {
  const v1::ScenarioConfig scenario = compile_scenario(config.scenario());
  const auto evolver = make_evolver(config, scenario);
  const std::uint64_t seed = calibration_seed(config.seed());
  Rng rng(seed);
  evolver->initialize(rng);
  v1::Task task;
  evolver->genome(0, *task.mutable_genome());
  task.set_seed(mix64(seed ^ 1));
  if (scenario_hash != 0)
    task.set_scenario_hash(scenario_hash);
  return task;
}

std::uint64_t calibration_task_hash(const v1::Task& task) {
  v1::Task t = task;
  t.clear_id();
  t.clear_scenario();
  return message_hash(t);
}

std::vector<v1::CalibrationReference> read_calibration(const fs::path& file,
                                                       const std::vector<v1::Task>& tasks) {
  std::vector<v1::CalibrationReference> out(tasks.size());
  for (std::size_t i = 0; i < tasks.size(); ++i)
    out[i].set_task_hash(calibration_task_hash(tasks[i]));
  std::error_code ec;
  if (!fs::exists(file, ec))
    return out;
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  v1::CalibrationRecord record;
  const auto status = google::protobuf::util::JsonStringToMessage(text.str(), &record);
  if (!in || !status.ok()) {
    throw Error(file.string() + ": is damaged (" + std::string(status.message()) +
                "); remove it and the next workers define the calibration bits again");
  }
  for (const v1::CalibrationReference& r : record.references()) {
    for (v1::CalibrationReference& mine : out) {
      if (mine.task_hash() == r.task_hash() && r.has_result())
        mine = r;
    }
  }
  return out;
}

void write_calibration(const fs::path& file,
                       const std::vector<v1::CalibrationReference>& references) {
  v1::CalibrationRecord record;
  for (const v1::CalibrationReference& r : references) {
    if (r.has_result())
      *record.add_references() = r;
  }
  std::string json;
  google::protobuf::util::JsonPrintOptions opts;
  opts.add_whitespace = true;
  opts.preserve_proto_field_names = true;
  const auto status = google::protobuf::util::MessageToJsonString(record, &json, opts);
  if (!status.ok())
    throw Error("cannot encode " + file.string() + ": " + status.ToString());
  write_file_atomically(file, json);
}

}  // namespace sinew::master
