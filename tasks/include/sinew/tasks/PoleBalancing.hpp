#pragma once

#include <array>
#include <cstdint>

#include "sinew/common/Random.hpp"
#include "sinew/common/neat/Network.hpp"

namespace sinew::tasks {

// --- Single pole (NEAT 1.2.1's go_cart, after Barto, Sutton and Anderson) --

// Cart 1 kg, pole 0.1 kg with half-length 0.5 m, g 9.8 m/s^2, bang-bang
// force of +-10 N, Euler steps of 0.02 s. Fails beyond |x| 2.4 m or
// |theta| 12 degrees.
struct SinglePole {
  double x = 0.0;          // m
  double x_dot = 0.0;      // m/s
  double theta = 0.0;      // rad from upright
  double theta_dot = 0.0;  // rad/s

  void step(bool push_right);
  bool failed() const;
};

// Network: 4 inputs (x, x_dot, theta, theta_dot scaled to about [0, 1] as
// in NEAT 1.2.1) plus the bias, 2 outputs; it pushes right unless output 0
// exceeds output 1. Starts at `start`; returns the steps balanced, at most
// max_steps.
std::uint32_t balance_single_pole(neat::Network& network, SinglePole start,
                                  std::uint32_t max_steps);
// NEAT 1.2.1's random start: x in [-2.4, 2.4), x_dot in [-1, 1), theta in
// [-0.2, 0.2), theta_dot in [-1.5, 1.5), on its 1/1000 grids.
SinglePole random_single_pole(Rng& rng);

// --- Double pole (NEAT 1.2.1's CartPole, after Wieland; Gomez's ESP code) --

// Cart 1 kg; poles 0.1 kg / 0.5 m and 0.01 kg / 0.05 m half-lengths; pole
// hinge friction 2e-6; g 9.8 m/s^2. The force is (output - 0.5) x 20 N;
// each action is two fourth-order Runge-Kutta steps of 0.01 s. Fails beyond
// |x| 2.4 m or either |theta| 36 degrees.
class DoublePole {
 public:
  // x, x_dot, theta1, theta1_dot, theta2, theta2_dot (m, m/s, rad, rad/s).
  using State = std::array<double, 6>;

  static constexpr double kTimestep = 0.01;  // s, per Runge-Kutta step
  static constexpr double kTrackLimit = 2.4;
  static constexpr double kAngleLimit = 0.628329;  // rad, 36 degrees as in NEAT 1.2.1

  // NEAT's start: the long pole at 0.07 rad, everything else 0.
  static State standard_start() { return {0.0, 0.0, 0.07, 0.0, 0.0, 0.0}; }

  explicit DoublePole(const State& start = standard_start()) : s_(start) {}

  // The state's time derivatives under network output `output` (so force
  // (output - 0.5) x 20 N).
  static State derivatives(double output, const State& s);
  // One action: two RK4 steps.
  void act(double output);
  bool failed() const;
  const State& state() const { return s_; }

 private:
  State s_;
};

// With velocities (Markov): inputs x/4.8, x_dot/2, theta1/0.52,
// theta1_dot/2, theta2/0.52, theta2_dot/2; the network's bias should be
// 0.5 as in NEAT 1.2.1. Returns the actions survived from `start`, at most
// max_steps (NEAT's success: 100,000).
std::uint32_t balance_double_pole(neat::Network& network, DoublePole::State start,
                                  std::uint32_t max_steps);

// Without velocities (non-Markov): inputs x/4.8, theta1/0.52, theta2/0.52
// (bias 0.5). Runs from `start` for at most max_steps.
struct NonMarkovRun {
  std::uint32_t steps = 0;  // actions survived
  // Sum over the last 100 actions of |x| + |x_dot| + |theta1| + |theta1_dot|.
  double jiggle = 0.0;
};
NonMarkovRun balance_double_pole_no_velocities(neat::Network& network, DoublePole::State start,
                                               std::uint32_t max_steps);

// Gruau, Whitley and Pyeatt's fitness for the non-Markov task: one run of
// 1000 steps from the standard start, f = 0.1 t/1000 + 0.9 x 0.75 / jiggle,
// the second term 0 if t < 100.
double gruau_fitness(neat::Network& network);

// The generalisation test: the 625 starts with x, x_dot, theta1,
// theta1_dot each at 0.05, 0.25, 0.5, 0.75, 0.95 of the ranges +-2.16 m,
// +-1.35 m/s, +-0.0628 rad, +-0.15 rad/s (theta2 and its velocity 0); the
// count of starts the network survives for 1000 steps, reset before each.
// NEAT counts the task solved at >= 200.
std::uint32_t generalization_score(neat::Network& network);

}  // namespace sinew::tasks
