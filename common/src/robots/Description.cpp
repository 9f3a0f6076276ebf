// The robot written out body by body (scenario.robot.description), which is
// also what compile_scenario makes of every robot built from parameters:
// its rules are the names and references of any description.

#include <set>
#include <string>

#include "sinew/common/Error.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew::robots {
namespace {

void check(const v1::ScenarioConfig& scenario, const std::string& prefix) {
  const auto& robot = scenario.robot().description();
  const std::string base = prefix + "scenario.robot.description.";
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
    if (j.drive() == v1::Joint::VELOCITY && j.type() != v1::Joint::HINGE)
      throw ConfigError(p + ".drive: velocity drive is for hinges only");
    if (!(j.lo1() < j.hi1()) || !(j.lo2() < j.hi2())) {
      throw ConfigError(p + ": each lower limit must be below its upper limit");
    }
  }
}

}  // namespace

extern constinit const RobotKind kDescription{
    .kind = v1::RobotConfig::kDescription,
    .key = "description",
    .name = "the described robot",
    .check = check,
};

}  // namespace sinew::robots
