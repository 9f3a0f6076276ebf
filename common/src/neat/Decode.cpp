#include "sinew/common/neat/Decode.hpp"

#include <exception>

namespace sinew {

// "21 inputs (1 sinusoid, 4 touch, 16 joint angles)" for a robot's shape.
std::string describe_inputs(const NetworkShape& shape) {
  std::string s = std::to_string(shape.inputs) + " inputs";
  if (shape.previous_output_inputs + shape.position_inputs + shape.station_inputs > 0) {
    std::string parts;
    auto part = [&](int n, const char* what) {
      if (n > 0)
        parts += (parts.empty() ? "" : ", ") + std::to_string(n) + " " + what;
    };
    part(shape.sinusoid_inputs, "sinusoid");
    part(shape.touch_inputs, "touch");
    part(shape.angle_inputs, "joint angles");
    part(shape.previous_output_inputs, "previous outputs");
    part(shape.position_inputs, "position");
    part(shape.station_inputs, "station offset");
    return s + " (" + parts + ")";
  }
  if (shape.sinusoid_inputs + shape.touch_inputs + shape.angle_inputs == shape.inputs &&
      shape.inputs > 0 && (shape.touch_inputs > 0 || shape.angle_inputs > 0)) {
    s += " (" + std::to_string(shape.sinusoid_inputs) + " sinusoid, " +
         std::to_string(shape.touch_inputs) + " touch, " + std::to_string(shape.angle_inputs) +
         " joint angles)";
  }
  return s;
}

bool decode_network(const v1::Genome& genome, const NetworkShape& shape, const std::string& what,
                    neat::Genome& out, std::string& error) {
  if (!genome.has_neat()) {
    error = "the genome has no NEAT network (genome.neat), which " + what + " needs";
    return false;
  }
  try {
    out = neat::from_proto(genome.neat());
  } catch (const std::exception& e) {
    error = "the NEAT genome is not valid: " + std::string(e.what());
    return false;
  }
  if (out.inputs != static_cast<std::uint32_t>(shape.inputs) ||
      out.outputs != static_cast<std::uint32_t>(shape.outputs)) {
    error = "the NEAT genome has " + std::to_string(out.inputs) + " inputs and " +
            std::to_string(out.outputs) + " outputs; " + what + " needs " + describe_inputs(shape) +
            " and " + std::to_string(shape.outputs) + " outputs (the bias not counted)";
    return false;
  }
  return true;
}

}  // namespace sinew
