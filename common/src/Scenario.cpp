#include "sinew/common/Scenario.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <algorithm>
#include <cmath>

#include "sinew/common/Dmm.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew {

const char* xor_only_key_set(const v1::BenchmarkTaskConfig& task) {
  if (task.kind() == v1::BenchmarkTaskConfig::XOR)
    return nullptr;
  if (task.activations() != 0)
    return "activations";
  if (task.solve_fitness() != 0.0)
    return "solve_fitness";
  return nullptr;
}

bool champion_tested(v1::BenchmarkTaskConfig::Kind kind) {
  return kind == v1::BenchmarkTaskConfig::DOUBLE_POLE_NO_VELOCITIES;
}

StationSchedule station_schedule(const ScenarioConfig& scenario) {
  const auto& sk = scenario.station_keeping();
  const double dt = scenario.timestep();
  const double steps = std::max(1.0, std::round(scenario.duration() / dt));
  const double transient = std::round(sk.transient() / dt);
  const double every = std::max(1.0, std::round(sk.sample_period() / dt));
  const double samples = std::floor((steps - transient) / every);
  if (!(samples >= 1) || steps > 1e9) {
    throw ConfigError(
        "scenario.station_keeping.transient: must end at least one sample_period before "
        "scenario.duration (no fitness sample otherwise)");
  }
  return {static_cast<int>(transient + every), static_cast<int>(every), static_cast<int>(samples)};
}

namespace {

bool sinusoid_driven(const RobotKind& kind) {
  return kind.sinusoid;
}

bool runs_in_both_media(const RobotKind& kind) {
  return kind.both_media;
}

}  // namespace

// The rules every robot shares, then its own (its row's check: for an
// explicit description its names and references).
void check_scenario(const ScenarioConfig& scenario, const std::string& where) {
  if (scenario.objective() == v1::ScenarioConfig::STATION_KEEPING) {
    try {
      station_schedule(scenario);
    } catch (const ConfigError& e) {
      throw ConfigError((where.empty() ? "" : where + ": ") + e.what());
    }
  }
  const RobotKind* kind = find_robot_kind(scenario.robot());
  // The sinusoid controller's genes are the robot's own (the hopper's table
  // 5.1, the amphibian's table 4.1): one without the other has no genome.
  const bool sine_robot = kind != nullptr && kind->sinusoid;
  const std::string prefix = where.empty() ? "" : where + ": ";
  if (sine_robot != scenario.controller().has_sinusoid()) {
    const auto driven = std::count_if(robot_kinds().begin(), robot_kinds().end(),
                                      [](const RobotKind* k) { return k->sinusoid; });
    throw ConfigError(prefix +
                      (sine_robot ? "scenario.controller: " + robot_names(sinusoid_driven, "and") +
                                        (driven > 1 ? " are" : " is") +
                                        " driven by the sinusoid controller "
                                        "(scenario.controller.sinusoid)"
                                  : "scenario.controller.sinusoid: drives " +
                                        robot_names(sinusoid_driven, "or") + " only (" +
                                        robot_keys(sinusoid_driven) + ")"));
  }
  // Medium both runs a genome in each medium with a controller for each.
  if (scenario.medium() == v1::ScenarioConfig::BOTH && !(kind != nullptr && kind->both_media)) {
    throw ConfigError(
        prefix + "scenario.medium: both needs " + robot_names(runs_in_both_media, "or") + " (" +
        robot_keys(runs_in_both_media) + "), whose genome has a controller for each medium");
  }
  if (kind != nullptr && kind->check != nullptr)
    kind->check(scenario, prefix);
}

ScenarioConfig compile_scenario(const ScenarioConfig& scenario) {
  ScenarioConfig out = scenario;
  if (scenario.has_task())
    return out;
  // A robot made from parameters becomes its description.
  const RobotKind* kind = find_robot_kind(scenario.robot());
  if (kind != nullptr && kind->describe != nullptr)
    *out.mutable_robot()->mutable_description() = kind->describe(scenario.robot());
  return out;
}

std::uint64_t message_hash(const google::protobuf::MessageLite& message) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    message.SerializeToCodedStream(&coded);
  }
  return fnv1a(bytes);
}

std::uint64_t scenario_hash(const ScenarioConfig& scenario) {
  return message_hash(scenario);
}

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

namespace {

int universal_joints(const v1::RobotDescription& robot) {
  int groups = 0;
  for (const auto& j : robot.joints()) {
    if (j.type() == v1::Joint::UNIVERSAL)
      ++groups;
  }
  return groups;
}

}  // namespace

const GeneConstraint* broken_constraint(const GeneLayout& layout, std::span<const double> genes) {
  for (const GeneConstraint& c : layout.constraints) {
    double sum = 0.0;
    for (const auto& [gene, coefficient] : c.terms)
      sum += coefficient * genes[static_cast<std::size_t>(gene)];
    if (!(c.strict ? sum < c.bound : sum <= c.bound))
      return &c;
  }
  return nullptr;
}

GeneLayout gene_layout(const ScenarioConfig& compiled) {
  if (compiled.has_task())
    return {};
  // A robot with a genome of its own (the hopper's, the amphibian's).
  if (const RobotKind* kind = find_robot_kind(compiled.robot());
      kind != nullptr && kind->gene_layout != nullptr)
    return kind->gene_layout(compiled);
  if (!compiled.robot().has_description()) {
    throw Error("gene_layout needs a compiled scenario (robot description)");
  }
  const auto& robot = compiled.robot().description();
  const auto& controller = compiled.controller();
  if (controller.has_network() &&
      controller.network().mapping() == v1::NetworkControllerConfig::ANN)
    return {};
  if (controller.has_dmm() || controller.has_network()) {
    const int groups = universal_joints(robot);
    if (groups == 0) {
      throw ConfigError(std::string("scenario.controller.") +
                        (controller.has_dmm() ? "dmm" : "network.mapping") +
                        ": the robot has no 2-DOF joint for a muscle group");
    }
    return dmm_gene_layout(controller.has_dmm() ? controller.dmm() : controller.network().dmm(),
                           groups);
  }
  throw ConfigError("scenario.controller: no controller is configured");
}

NetworkShape network_shape(const ScenarioConfig& compiled) {
  NetworkShape shape;
  if (compiled.has_task()) {
    switch (compiled.task().kind()) {
      case v1::BenchmarkTaskConfig::XOR:
        shape.inputs = 2, shape.outputs = 1;
        break;
      case v1::BenchmarkTaskConfig::SINGLE_POLE:
        shape.inputs = 4, shape.outputs = 2;
        break;
      case v1::BenchmarkTaskConfig::DOUBLE_POLE:
        shape.inputs = 6, shape.outputs = 1;
        break;
      case v1::BenchmarkTaskConfig::DOUBLE_POLE_NO_VELOCITIES:
        shape.inputs = 3, shape.outputs = 1;
        break;
    }
    return shape;
  }
  if (!compiled.controller().has_network())
    throw ConfigError("scenario.controller: this controller has no network");
  if (!compiled.robot().has_description()) {
    throw Error("network_shape needs a compiled scenario (robot description)");
  }
  const auto& robot = compiled.robot().description();
  const auto& net = compiled.controller().network();
  int axes = 0;
  for (const auto& j : robot.joints())
    axes += j.type() == v1::Joint::UNIVERSAL ? 2 : j.type() == v1::Joint::HINGE ? 1 : 0;
  int touch = 0;
  for (const auto& b : robot.bodies())
    touch += b.touch_sensor() ? 1 : 0;
  shape.sinusoid_inputs = net.sensors().sinusoid() ? 1 : 0;
  shape.touch_inputs = net.sensors().touch() ? touch : 0;
  shape.angle_inputs = net.sensors().joint_angles() ? axes : 0;
  const int groups = universal_joints(robot);
  switch (net.mapping()) {
    case v1::NetworkControllerConfig::ANN:
      shape.outputs = axes;
      break;
    case v1::NetworkControllerConfig::SC:
      shape.outputs = groups;
      break;
    case v1::NetworkControllerConfig::IC:
      shape.outputs = groups * net.dmm().nodes_per_group();
      break;
  }
  if (shape.outputs == 0) {
    throw ConfigError(
        "scenario.controller.network.mapping: the robot has no joint for the network to drive");
  }
  shape.previous_output_inputs = net.sensors().previous_outputs() ? shape.outputs : 0;
  shape.position_inputs = net.sensors().position() ? 3 : 0;
  shape.station_inputs = net.sensors().station_offset() ? 3 : 0;
  shape.inputs = shape.sinusoid_inputs + shape.touch_inputs + shape.angle_inputs +
                 shape.previous_output_inputs + shape.position_inputs + shape.station_inputs;
  return shape;
}

}  // namespace sinew
