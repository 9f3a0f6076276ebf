#include "sinew/common/Scenario.hpp"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <set>

#include "sinew/common/Dmm.hpp"
#include "sinew/common/Error.hpp"
#include "sinew/common/robots/Hexapod.hpp"
#include "sinew/common/robots/Quadruped.hpp"
#include "sinew/common/robots/Worm.hpp"

namespace sinew {

void check_scenario(const ScenarioConfig& scenario, const std::string& where) {
  if (!scenario.robot().has_description())
    return;
  const auto& robot = scenario.robot().description();
  const std::string base = (where.empty() ? "" : where + ": ") + "scenario.robot.description.";
  std::set<std::string> names;
  for (int i = 0; i < robot.bodies_size(); ++i) {
    const auto& b = robot.bodies(i);
    const std::string p = base + "bodies[" + std::to_string(i) + "]";
    if (b.name().empty())
      throw ConfigError(p + ".name: every body needs a name");
    if (!names.insert(b.name()).second) {
      throw ConfigError(p + ".name: '" + b.name() + "' is used twice");
    }
    const auto& s = b.size();
    const bool ok = b.shape() == v1::Body::BOX       ? s.x() > 0 && s.y() > 0 && s.z() > 0
                    : b.shape() == v1::Body::CAPSULE ? s.x() > 0 && s.z() >= 0
                                                     : s.x() > 0;
    if (!ok)
      throw ConfigError(p + ".size: dimensions must be positive for its shape");
  }
  if (robot.bodies_size() == 0)
    throw ConfigError(base + "bodies: a robot needs at least one body");
  if (!names.contains(robot.torso())) {
    throw ConfigError(base + "torso: '" + robot.torso() + "' is not one of the bodies");
  }
  for (int i = 0; i < robot.joints_size(); ++i) {
    const auto& j = robot.joints(i);
    const std::string p = base + "joints[" + std::to_string(i) + "]";
    for (const auto* end : {&j.parent(), &j.child()}) {
      if (!names.contains(*end)) {
        throw ConfigError(p + ": body '" + *end + "' is not one of the bodies");
      }
    }
    if (j.parent() == j.child())
      throw ConfigError(p + ": parent and child are the same body");
    if (!(j.lo1() < j.hi1()) || !(j.lo2() < j.hi2())) {
      throw ConfigError(p + ": each lower limit must be below its upper limit");
    }
  }
}

ScenarioConfig compile_scenario(const ScenarioConfig& scenario) {
  ScenarioConfig out = scenario;
  if (scenario.robot().has_quadruped()) {
    *out.mutable_robot()->mutable_description() = make_quadruped(scenario.robot().quadruped());
  } else if (scenario.robot().has_hexapod()) {
    *out.mutable_robot()->mutable_description() = make_hexapod(scenario.robot().hexapod());
  } else if (scenario.robot().has_worm()) {
    *out.mutable_robot()->mutable_description() = make_worm(scenario.robot().worm());
  }
  return out;
}

std::uint64_t scenario_hash(const ScenarioConfig& scenario) {
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    scenario.SerializeToCodedStream(&coded);
  }
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

GeneLayout gene_layout(const ScenarioConfig& compiled) {
  if (!compiled.robot().has_description()) {
    throw Error("gene_layout needs a compiled scenario (robot description)");
  }
  const auto& robot = compiled.robot().description();
  if (compiled.controller().has_dmm()) {
    int groups = 0;
    for (const auto& j : robot.joints()) {
      if (j.type() == v1::Joint::UNIVERSAL)
        ++groups;
    }
    if (groups == 0) {
      throw ConfigError("scenario.controller.dmm: the robot has no 2-DOF joint to drive");
    }
    return dmm_gene_layout(compiled.controller().dmm(), groups);
  }
  throw ConfigError("scenario.controller: this controller has no real-valued genome");
}

}  // namespace sinew
