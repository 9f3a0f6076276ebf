#include <array>

#include "sinew/common/Error.hpp"
#include "sinew/common/robots/Robot.hpp"

namespace sinew {
namespace robots {

// Each module defines its row (common/src/robots/<Kind>.cpp).
extern const RobotKind kQuadruped;
extern const RobotKind kDescription;
extern const RobotKind kHexapod;
extern const RobotKind kWorm;
extern const RobotKind kFish;
extern const RobotKind kHopper;
extern const RobotKind kAmphibian;

}  // namespace robots

namespace {

// The table: one row per member of RobotConfig's kind oneof, in field
// order. A new robot: its module, and its row here.
constexpr std::array<const RobotKind*, 7> kRobotKinds{
    &robots::kQuadruped, &robots::kDescription, &robots::kHexapod,   &robots::kWorm,
    &robots::kFish,      &robots::kHopper,      &robots::kAmphibian,
};

}  // namespace

std::span<const RobotKind* const> robot_kinds() {
  return kRobotKinds;
}

const RobotKind* find_robot_kind(const v1::RobotConfig& robot) {
  if (robot.kind_case() == v1::RobotConfig::KIND_NOT_SET)
    return nullptr;
  for (const RobotKind* row : kRobotKinds) {
    if (row->kind == robot.kind_case())
      return row;
  }
  throw Error("robot kind " + std::to_string(robot.kind_case()) +
              " has no row in the robot table (common/src/robots/Registry.cpp)");
}

std::string robot_names(bool (*pick)(const RobotKind&), const char* conjunction) {
  std::vector<const RobotKind*> picked;
  for (const RobotKind* row : kRobotKinds) {
    if (pick(*row))
      picked.push_back(row);
  }
  std::string out;
  for (std::size_t i = 0; i < picked.size(); ++i) {
    if (i > 0)
      out += i + 1 == picked.size() ? std::string(" ") + conjunction + " " : std::string(", ");
    out += picked[i]->name;
  }
  return out;
}

std::string robot_keys(bool (*pick)(const RobotKind&)) {
  std::string out;
  for (const RobotKind* row : kRobotKinds) {
    if (pick(*row))
      out += (out.empty() ? "" : ", ") + std::string("scenario.robot.") + row->key;
  }
  return out;
}

std::vector<std::string> individual_metrics(const v1::ScenarioConfig& scenario) {
  const RobotKind* row = find_robot_kind(scenario.robot());
  if (row == nullptr || row->metrics.empty())
    return {"distance"};
  return {row->metrics.begin(), row->metrics.end()};
}

v1::Result invalid_genome(const std::string& error) {
  v1::Result result;
  result.set_outcome(v1::OUTCOME_INVALID_GENOME);
  result.set_fitness(0.0);
  result.set_error(error);
  return result;
}

}  // namespace sinew
