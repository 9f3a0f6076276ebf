#pragma once

// The chapter 5 hopper: a kangaroo rat whose shape depends on its genome
// (centre of mass, joint power, and in treatment 5 the tail). The master
// leaves scenario.robot.hopper as it is; the worker calls make_hopper for
// every genome and compiles the description like any other robot.

#include <array>
#include <span>
#include <string>
#include <vector>

#include "sinew/common/Scenario.hpp"
#include "sinew/common/robots/Robot.hpp"  // SineDrive
#include "sinew/v1/config.pb.h"
#include "sinew/v1/robot.pb.h"

namespace sinew {

// Gene positions in table 5.1's order. Genes 12-13 exist from treatment 3 on,
// 14-15 in treatment 5 only.
enum HopperGene : int {
  kLegFrequency = 0,  // Hz
  kHipPhase = 1,      // degrees, then knee, ankle, toe, shoulder, elbow (1..6)
  kCentreOfMass = 7,  // body lengths from the torso's centre, along x
  kHipPower = 8,      // 0 (passive) .. 1, then knee, ankle, toe power (8..11)
  kTailFrequency = 12,
  kTailPhase = 13,
  kTailLength = 14,  // body lengths
  kTailMass = 15,    // body masses
};

// 12, 14 or 16 (table 5.1).
int hopper_gene_count(const v1::HopperConfig& cfg);

// Bounds in table 5.1's order: frequencies 0..max, phases a full circle
// [0, 360) degrees (circular), centre of mass +-0.25 body lengths, powers
// 0..1, tail length 0.07..2.2 body lengths, tail mass 3.25e-4..0.6 body masses.
GeneLayout hopper_gene_layout(const v1::HopperConfig& cfg,
                              const v1::SinusoidControllerConfig& controller);

// A decoded genome. The morphology of a physics-only evaluation is
// hopper_nominal's: the centre of mass in the middle, every power 1, the
// configured tail.
struct HopperGenes {
  double leg_frequency = 0.0;               // Hz
  std::array<double, 6> phase_deg{};        // hip, knee, ankle, toe, shoulder, elbow
  double centre_of_mass = 0.0;              // body lengths
  std::array<double, 4> power{1, 1, 1, 1};  // hip, knee, ankle, toe
  double tail_frequency = 0.0;              // Hz
  double tail_phase_deg = 0.0;
  double tail_length = 1.4;  // body lengths
  double tail_mass = 0.06;   // body masses
};
HopperGenes hopper_nominal(const v1::HopperConfig& cfg);

// Reads the genes; false with `error` naming the gene if the count is wrong
// or a gene is non-finite or outside its bounds (phases may be any finite
// value: they wrap).
bool decode_hopper(const v1::HopperConfig& cfg, const v1::SinusoidControllerConfig& controller,
                   std::span<const double> genes, HopperGenes& out, std::string& error);

// The hopper as a description (docs/physics.md, "The hopper"), standing at
// t = 0 with its toes and fore paws 1 mm above the ground. Bodies: torso,
// then per side (left, right) thigh, shank, foot, toe, then per side upper
// arm and forearm, then the tail. Joints: per side hip, knee, ankle, toe,
// then per side shoulder and elbow, then the tail's (a hinge, or fixed in
// treatment 2). If `drives` is given it receives one SineDrive per joint.
v1::RobotDescription make_hopper(const v1::HopperConfig& cfg, const HopperGenes& genes,
                                 std::vector<SineDrive>* drives = nullptr);

// The torque unit of the strengths: body_mass x 9.81 x body_length (N m).
double hopper_torque_unit(const v1::HopperConfig& cfg);

}  // namespace sinew
