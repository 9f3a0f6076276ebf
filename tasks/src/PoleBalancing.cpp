#include "sinew/tasks/PoleBalancing.hpp"

#include <cmath>

#include "sinew/common/Error.hpp"

namespace sinew::tasks {
namespace {

void check_shape(const neat::Network& network, std::size_t inputs, std::size_t outputs,
                 const char* task) {
  if (network.input_count() != inputs || network.output_count() < outputs) {
    throw Error(std::string(task) + " needs a network with " + std::to_string(inputs) +
                " inputs and " + std::to_string(outputs) + " outputs, not " +
                std::to_string(network.input_count()) + " and " +
                std::to_string(network.output_count()));
  }
}

// NEAT 1.2.1's single pole constants.
constexpr double kGravity = 9.8;
constexpr double kCartMass = 1.0;
constexpr double kPoleMass = 0.1;
constexpr double kTotalMass = kCartMass + kPoleMass;
constexpr double kHalfLength = 0.5;
constexpr double kPoleMassLength = kPoleMass * kHalfLength;
constexpr double kForce = 10.0;
constexpr double kTau = 0.02;
constexpr double kTwelveDegrees = 0.2094384;

// The double pole's constants (NEAT 1.2.1 CartPole).
constexpr double kDpGravity = -9.8;
constexpr double kDpCartMass = 1.0;
constexpr double kDpMass1 = 0.1;
constexpr double kDpMass2 = 0.01;
constexpr double kDpLength1 = 0.5;  // half-lengths
constexpr double kDpLength2 = 0.05;
constexpr double kDpForce = 10.0;
constexpr double kDpFriction = 0.000002;

}  // namespace

void SinglePole::step(bool push_right) {
  const double force = push_right ? kForce : -kForce;
  const double cos_theta = std::cos(theta);
  const double sin_theta = std::sin(theta);
  const double temp = (force + kPoleMassLength * theta_dot * theta_dot * sin_theta) / kTotalMass;
  const double theta_acc =
      (kGravity * sin_theta - cos_theta * temp) /
      (kHalfLength * (4.0 / 3.0 - kPoleMass * cos_theta * cos_theta / kTotalMass));
  const double x_acc = temp - kPoleMassLength * theta_acc * cos_theta / kTotalMass;
  x += kTau * x_dot;
  x_dot += kTau * x_acc;
  theta += kTau * theta_dot;
  theta_dot += kTau * theta_acc;
}

bool SinglePole::failed() const {
  return x < -2.4 || x > 2.4 || theta < -kTwelveDegrees || theta > kTwelveDegrees;
}

SinglePole random_single_pole(Rng& rng) {
  SinglePole p;
  p.x = static_cast<double>(rng.below(4800)) / 1000.0 - 2.4;
  p.x_dot = static_cast<double>(rng.below(2000)) / 1000.0 - 1.0;
  p.theta = static_cast<double>(rng.below(400)) / 1000.0 - 0.2;
  p.theta_dot = static_cast<double>(rng.below(3000)) / 1000.0 - 1.5;
  return p;
}

std::uint32_t balance_single_pole(neat::Network& network, SinglePole pole,
                                  std::uint32_t max_steps) {
  check_shape(network, 4, 2, "single pole balancing");
  std::uint32_t steps = 0;
  while (steps < max_steps) {
    const double in[4] = {(pole.x + 2.4) / 4.8, (pole.x_dot + 0.75) / 1.5,
                          (pole.theta + kTwelveDegrees) / 0.41, (pole.theta_dot + 1.0) / 2.0};
    network.activate(in);
    const auto out = network.outputs();
    pole.step(!(out[0] > out[1]));
    if (pole.failed())
      break;
    ++steps;
  }
  return steps;
}

DoublePole::State DoublePole::derivatives(double output, const State& s) {
  const double force = (output - 0.5) * kDpForce * 2.0;
  const double cos1 = std::cos(s[2]);
  const double sin1 = std::sin(s[2]);
  const double gsin1 = kDpGravity * sin1;
  const double cos2 = std::cos(s[4]);
  const double sin2 = std::sin(s[4]);
  const double gsin2 = kDpGravity * sin2;
  const double ml1 = kDpLength1 * kDpMass1;
  const double ml2 = kDpLength2 * kDpMass2;
  const double temp1 = kDpFriction * s[3] / ml1;
  const double temp2 = kDpFriction * s[5] / ml2;
  const double fi1 = (ml1 * s[3] * s[3] * sin1) + (0.75 * kDpMass1 * cos1 * (temp1 + gsin1));
  const double fi2 = (ml2 * s[5] * s[5] * sin2) + (0.75 * kDpMass2 * cos2 * (temp2 + gsin2));
  const double mi1 = kDpMass1 * (1.0 - (0.75 * cos1 * cos1));
  const double mi2 = kDpMass2 * (1.0 - (0.75 * cos2 * cos2));
  State d{};
  d[0] = s[1];
  d[1] = (force + fi1 + fi2) / (mi1 + mi2 + kDpCartMass);
  d[2] = s[3];
  d[3] = -0.75 * (d[1] * cos1 + gsin1 + temp1) / kDpLength1;
  d[4] = s[5];
  d[5] = -0.75 * (d[1] * cos2 + gsin2 + temp2) / kDpLength2;
  return d;
}

void DoublePole::act(double output) {
  // NEAT 1.2.1's rk4(), step for step, twice.
  constexpr double hh = kTimestep * 0.5;
  constexpr double h6 = kTimestep / 6.0;
  for (int i = 0; i < 2; ++i) {
    const State dydx = derivatives(output, s_);
    State yt{};
    for (int k = 0; k < 6; ++k)
      yt[k] = s_[k] + hh * dydx[k];
    State dyt = derivatives(output, yt);
    for (int k = 0; k < 6; ++k)
      yt[k] = s_[k] + hh * dyt[k];
    State dym = derivatives(output, yt);
    for (int k = 0; k < 6; ++k) {
      yt[k] = s_[k] + kTimestep * dym[k];
      dym[k] += dyt[k];
    }
    dyt = derivatives(output, yt);
    for (int k = 0; k < 6; ++k)
      s_[k] = s_[k] + h6 * (dydx[k] + dyt[k] + 2.0 * dym[k]);
  }
}

bool DoublePole::failed() const {
  return s_[0] < -kTrackLimit || s_[0] > kTrackLimit || s_[2] < -kAngleLimit ||
         s_[2] > kAngleLimit || s_[4] < -kAngleLimit || s_[4] > kAngleLimit;
}

std::uint32_t balance_double_pole(neat::Network& network, DoublePole::State start,
                                  std::uint32_t max_steps) {
  check_shape(network, 6, 1, "double pole balancing");
  DoublePole pole(start);
  std::uint32_t steps = 0;
  while (steps < max_steps) {
    const auto& s = pole.state();
    const double in[6] = {s[0] / 4.8, s[1] / 2.0, s[2] / 0.52, s[3] / 2.0, s[4] / 0.52, s[5] / 2.0};
    network.activate(in);
    pole.act(network.outputs()[0]);
    if (pole.failed())
      break;
    ++steps;
  }
  return steps;
}

NonMarkovRun balance_double_pole_no_velocities(neat::Network& network, DoublePole::State start,
                                               std::uint32_t max_steps) {
  check_shape(network, 3, 1, "double pole balancing without velocities");
  DoublePole pole(start);
  NonMarkovRun run;
  double last[100] = {};
  while (run.steps < max_steps) {
    const auto& s = pole.state();
    const double in[3] = {s[0] / 4.8, s[2] / 0.52, s[4] / 0.52};
    network.activate(in);
    pole.act(network.outputs()[0]);
    if (pole.failed())
      break;
    const auto& t = pole.state();
    last[run.steps % 100] = std::fabs(t[0]) + std::fabs(t[1]) + std::fabs(t[2]) + std::fabs(t[3]);
    ++run.steps;
  }
  for (double v : last)
    run.jiggle += v;
  return run;
}

double gruau_fitness(neat::Network& network) {
  network.reset();
  const NonMarkovRun run =
      balance_double_pole_no_velocities(network, DoublePole::standard_start(), 1000);
  const double f1 = static_cast<double>(run.steps) / 1000.0;
  const double f2 = run.steps < 100 ? 0.0 : 0.75 / run.jiggle;
  return 0.1 * f1 + 0.9 * f2;
}

std::uint32_t generalization_score(neat::Network& network) {
  static constexpr double kLevels[5] = {0.05, 0.25, 0.5, 0.75, 0.95};
  std::uint32_t survived = 0;
  for (double a : kLevels) {
    for (double b : kLevels) {
      for (double c : kLevels) {
        for (double d : kLevels) {
          const DoublePole::State start = {
              a * 4.32 - 2.16, b * 2.70 - 1.35, c * 0.12566 - 0.06283, d * 0.30 - 0.15, 0.0, 0.0};
          network.reset();
          if (balance_double_pole_no_velocities(network, start, 1000).steps == 1000)
            ++survived;
        }
      }
    }
  }
  return survived;
}

}  // namespace sinew::tasks
