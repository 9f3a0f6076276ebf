#pragma once

// The chapter 4 amphibious robot (docs/physics.md, "The amphibian"): a box
// body with two arms near its front, each swept front to back by a servo,
// and under each arm a fin on a passive hinge that locks vertical on the
// power stroke and folds back on the recovery stroke. Its shape follows the
// genome (table 4.1), so the master leaves scenario.robot.amphibian as it
// is and the worker calls make_amphibian for every genome and medium.

#include <span>
#include <string>
#include <vector>

#include "sinew/common/Scenario.hpp"
#include "sinew/common/robots/Robot.hpp"  // SineDrive
#include "sinew/v1/config.pb.h"
#include "sinew/v1/robot.pb.h"

namespace sinew {

// Gene positions in table 4.1's order. Lengths in metres, limits in
// degrees (a positive arm angle moves the fin's lower edge backwards).
enum AmphibianGene : int {
  kFinHeight = 0,       // 0.01..0.05 m
  kFinWidth = 1,        // 0.01..0.03 m, at most the arm width
  kBodyWidth = 2,       // 0.045..0.075 m
  kArmWidth = 3,        // 0.01..0.05 m; body + 2 arms at most max_total_width
  kFinFriction = 4,     // 0.7..1.0
  kLandFrequency = 5,   // 0.25..1 Hz, then the land high and low limits
  kLandHigh = 6,        // -70..70 degrees
  kLandLow = 7,         // -70..70 degrees, below the high limit
  kWaterFrequency = 8,  // then the water high and low limits
  kWaterHigh = 9,
  kWaterLow = 10,
  kAmphibianGenes = 11,
  kAmphibianBodyGenes = 5,  // genes 0-4: the morphology; 5-10 the two controllers
};

// Table 4.1's bounds and names, and the constraints between its genes:
// fin width <= arm width, body width + 2 arm widths <= max_total_width,
// low limit < high limit for land and for water.
GeneLayout amphibian_gene_layout(const v1::AmphibianConfig& cfg);

// The narrowest body plus two of the narrowest arms (m): max_total_width
// must exceed it, or no genome is feasible.
double amphibian_least_total_width();

// A decoded genome: the morphology and one controller per medium.
struct AmphibianController {
  double frequency = 0.625;  // Hz
  double high_deg = 35.0;
  double low_deg = -35.0;
};
struct AmphibianGenes {
  double fin_height = 0.03;  // m
  double fin_width = 0.02;   // m
  double body_width = 0.06;  // m
  double arm_width = 0.03;   // m
  double fin_friction = 0.85;
  AmphibianController land;
  AmphibianController water;
};
// The middle of every range (feasible at the default max_total_width): the
// shape of describe() and of physics-only evaluations.
AmphibianGenes amphibian_nominal();

// Reads the genes; false with `error` naming the gene or constraint if the
// count is wrong, a gene is non-finite or outside table 4.1, or a
// constraint is broken.
bool decode_amphibian(const v1::AmphibianConfig& cfg, std::span<const double> genes,
                      AmphibianGenes& out, std::string& error);

enum class AmphibianMedium { kLand, kWater };

// The robot for one medium, at rest at t = 0: on land standing on the
// ground with its lowest point 1 mm up, in water with the body's centre at
// water_start_height. Bodies: body, left_arm, right_arm, left_fin,
// right_fin; joints: left_arm, right_arm (servos of +-70 degrees), left_fin,
// right_fin (passive, stops at 0 and fin_fold_deg). If `drives` is given it
// receives one SineDrive per joint: for the arms the medium's frequency over
// its low..high limits, nothing for the fins.
v1::RobotDescription make_amphibian(const v1::AmphibianConfig& cfg, const AmphibianGenes& genes,
                                    AmphibianMedium medium,
                                    std::vector<SineDrive>* drives = nullptr);

// Chapter 4's fitness in both media (eq. 4.1): [4 - (2 - aqua)(2 - terr)]^2
// with terr and aqua each clamped to [0, 1] (NaN counts as 0): 0 when the
// robot moves in neither, 4 for one reference reached alone, 9 for both.
double amphibious_fitness(double terr, double aqua);

}  // namespace sinew
