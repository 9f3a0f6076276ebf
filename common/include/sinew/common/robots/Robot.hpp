#pragma once

// One module per robot kind. Each member of RobotConfig's `kind` oneof
// (proto/sinew/v1/config.proto) has a module, common/src/robots/<Kind>.cpp,
// that writes its row of one table (robot_kinds(), common/src/robots/
// Registry.cpp): how its description is made, its genome, its own rules.
// Compiling a scenario (compile_scenario, check_scenario, gene_layout here;
// the worker's compile and evaluate) asks the row instead of branching on
// the kind, so a new robot is its module and one row.

#include <functional>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "sinew/common/Scenario.hpp"
#include "sinew/v1/config.pb.h"
#include "sinew/v1/robot.pb.h"
#include "sinew/v1/wire.pb.h"

namespace sinew {

// The sinusoid of one joint, in joint order: target = middle of its range
// + half its range x sin(2 pi frequency t + phase).
// The amphibian gives the wave its own range inside the joint's (its evolved
// low and high limits inside the servo's).
struct SineDrive {
  double frequency = 0.0;                                  // Hz
  double phase = 0.0;                                      // rad
  double low = std::numeric_limits<double>::quiet_NaN();   // rad; NaN: the joint's lo
  double high = std::numeric_limits<double>::quiet_NaN();  // rad; NaN: the joint's hi
};

// One simulation of a robot whose shape follows its genome: the body this
// genome gives, the sinusoid of each of its joints, and the water it runs in.
struct RobotPass {
  enum class Medium {
    kAsCompiled,  // what the worker compiled scenario.medium to, for the nominal body
    kLand,        // no water
    kWater,       // scenario.water, compiled for this pass's bodies
  };
  v1::RobotDescription robot;
  std::vector<SineDrive> drives;  // one per joint, or none (the nominal body)
  Medium medium = Medium::kAsCompiled;
  // Turn each driven hinge to the controller's first target before the
  // first step (else every joint starts at 0).
  bool start_posed = false;
};

// Runs one pass in the scenario's world (the worker's step loop) with the
// genome being evaluated, and returns its result.
using RunPass = std::function<v1::Result(const RobotPass&)>;

// A robot whose shape follows its genome (the hopper, the amphibian): the
// master sends scenario.robot as configured, and the worker asks these.
struct GenomeShape {
  // The nominal body in the first medium it runs in, without drives: what
  // the worker compiles once, checks and reports (describe()). Throws
  // ConfigError naming the key of a value it cannot use.
  RobotPass (*nominal)(const v1::ScenarioConfig& scenario);
  // One evaluation of `genes` (the nominal shape if physics_only): runs its
  // passes with run_pass and makes the result of theirs. A genome that does
  // not fit gives OUTCOME_INVALID_GENOME, its error saying why.
  v1::Result (*evaluate)(const v1::ScenarioConfig& scenario, std::span<const double> genes,
                         bool physics_only, const RunPass& run_pass);
};

// A row of the table: one robot kind.
struct RobotKind {
  v1::RobotConfig::KindCase kind = v1::RobotConfig::KIND_NOT_SET;
  const char* key = "";   // the oneof member: scenario.robot.<key>
  const char* name = "";  // in messages: "the amphibian"
  // A robot made from parameters: its description, which compile_scenario
  // writes (on the master) in place of the parameters. nullptr for an
  // explicit description and for a robot shaped by its genome.
  v1::RobotDescription (*describe)(const v1::RobotConfig& robot) = nullptr;
  // Set for a robot shaped by its genome; nullptr: the worker builds the
  // (compiled) description once.
  const GenomeShape* genome_shape = nullptr;
  // Its real-valued genome; nullptr: the controller's (the DMM's, one
  // muscle group per universal joint of the description).
  GeneLayout (*gene_layout)(const v1::ScenarioConfig& scenario) = nullptr;
  // Its own rules, checked by check_scenario after the shared ones. Throws
  // ConfigError whose message starts with `prefix` ("" or "FILE: ").
  void (*check)(const v1::ScenarioConfig& scenario, const std::string& prefix) = nullptr;
  bool sinusoid = false;    // driven by the sinusoid controller, which drives only these
  bool both_media = false;  // may run with scenario.medium both: its genome has a controller each
  int body_genes = 0;       // its leading genes make its body (sinew-eval --body-from swaps them)
  // The metrics of each individual that a run records (individuals.csv,
  // record_individuals); empty: distance.
  std::span<const char* const> metrics = {};
};

// Every row, in the oneof's field order.
std::span<const RobotKind* const> robot_kinds();

// The row of a robot's kind; nullptr if the oneof is not set.
const RobotKind* find_robot_kind(const v1::RobotConfig& robot);

// The rows `pick` selects, for messages: their names joined by `conjunction`
// ("the hopper and the amphibian"), and their keys ("scenario.robot.hopper,
// scenario.robot.amphibian").
std::string robot_names(bool (*pick)(const RobotKind&), const char* conjunction);
std::string robot_keys(bool (*pick)(const RobotKind&));

// The metrics individuals.csv records for each individual of a scenario:
// its robot's row's, or distance (no robot, or a row without its own).
std::vector<std::string> individual_metrics(const v1::ScenarioConfig& scenario);

// A result of OUTCOME_INVALID_GENOME, fitness 0, with `error`.
v1::Result invalid_genome(const std::string& error);

}  // namespace sinew
