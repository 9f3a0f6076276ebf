#pragma once

#include <string>

#include "sinew/common/Scenario.hpp"
#include "sinew/common/neat/Genome.hpp"
#include "sinew/v1/wire.pb.h"

namespace sinew {

// "21 inputs (1 sinusoid, 4 touch, 16 joint angles)" for a robot's network
// shape, for error messages.
std::string describe_inputs(const NetworkShape& shape);

// Decodes genome.neat for a network of `shape` (bias not counted in its
// inputs): false with a one-line `error` naming the problem if it is
// missing, invalid (neat::validate) or of another shape. `what` names the
// consumer in the message ("the sc controller", "the xor task").
bool decode_network(const v1::Genome& genome, const NetworkShape& shape, const std::string& what,
                    neat::Genome& out, std::string& error);

}  // namespace sinew
